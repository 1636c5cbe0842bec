// SPDX-License-Identifier: MIT
// MPC solve benchmarks (DESIGN.md §6 names): warm solves replaying a recorded receding-horizon walk in order (each
// warm-started from the previous one, as in closed loop), the same replay with the previous solver options (the
// side-by-side reference), a pushed walk replayed warm with its per-solve distribution, and cold solves. Library
// defaults, i.e. the real-time options (wall budget, CPU limit, late threshold). Every recording is made before any
// timed loop.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <vector>

#include "control/mpc/mpc_solver.hpp"
#include "tests/control/mpc/mpc_test_support.hpp"
#include "tests/control/mpc/srbd_plant.hpp"

namespace {

using namespace strider;
using namespace strider::mpc;

// The SRBD closed loop of srbd_walk_sim_test (deterministic solver, the plant's foothold reach), its inputs kept.
std::vector<MpcInput> Record(const std::vector<test::Push>& pushes) {
  MpcConfig cfg = test::DeterministicConfig();
  test::UsePlantReach(&cfg);
  MpcSolver solver;
  (void)solver.Init(cfg);
  const core::ContactPlan plan = test::MakeWalkPlan(10);
  test::ClosedLoopOptions opt;
  opt.pushes = pushes;
  return test::RunClosedLoop(solver, plan, test::StandingState(plan, cfg), opt, false, true).inputs;
}

// Snapshots of a closed-loop 10-step walk with the paper's two pushes (solves every 50 ms), recorded once.
const std::vector<MpcInput>& Recording() {
  static const std::vector<MpcInput> inputs = Record({test::Push{0.25}, test::Push{0.85}});
  return inputs;
}

// Snapshots of the same walk pushed five times in four directions (test::PushSet).
const std::vector<MpcInput>& PushRecording() {
  static const std::vector<MpcInput> inputs = Record(test::PushSet());
  return inputs;
}

// Outcome and work counters accumulated over a benchmark's solves.
struct Tally {
  double solves = 0, iterations = 0, factorizations = 0, failures = 0, capped = 0, optimal = 0, acceptable = 0;
  void Add(const MpcSolver& solver) {
    const MpcSolverStats& st = solver.stats();
    solves += 1;
    iterations += st.last_iterations;
    factorizations += st.last_work.factorizations;
    failures += st.last_outcome == core::MpcOutcome::kFailed ? 1 : 0;
    capped += st.last_outcome == core::MpcOutcome::kCapped ? 1 : 0;
    optimal += st.last_outcome == core::MpcOutcome::kOptimal ? 1 : 0;
    acceptable += st.last_outcome == core::MpcOutcome::kAcceptable ? 1 : 0;
  }
  void Report(benchmark::State& state) const {
    state.counters["iterations"] = benchmark::Counter(iterations / std::max(1.0, solves));
    state.counters["factorizations"] = benchmark::Counter(factorizations / std::max(1.0, solves));
    state.counters["solves"] = solves;
    state.counters["failures"] = failures;
    state.counters["capped"] = capped;
    state.counters["optimal"] = optimal;
    state.counters["acceptable"] = acceptable;
  }
};

// One timed solve per benchmark iteration, in recording order; the cold start of each pass is not timed.
void ReplayWarm(benchmark::State& state, const std::vector<MpcInput>& in, const MpcConfig& cfg) {
  MpcSolver solver;
  if (solver.Init(cfg) != core::Status::kOk) state.SkipWithError("init");
  core::MpcPlan plan;
  std::size_t i = 0;
  Tally tally;
  for (auto _ : state) {
    if (i == 0) {
      state.PauseTiming();
      solver.Reset();
      (void)solver.Solve(in[0], &plan);
      i = 1;
      state.ResumeTiming();
    }
    (void)solver.Solve(in[i], &plan);
    benchmark::DoNotOptimize(plan.node[1].r);
    tally.Add(solver);
    i = (i + 1) % in.size();
  }
  tally.Report(state);
  state.counters["kkt_dim"] = solver.stats().last_kkt_dimension;
}

// The replayed solves use the recording's foothold reach: the same problems as in the closed loop.
MpcConfig ReplayConfig() {
  MpcConfig cfg;
  test::UsePlantReach(&cfg);
  return cfg;
}

void BM_MpcSolveWarm(benchmark::State& state) { ReplayWarm(state, Recording(), ReplayConfig()); }
BENCHMARK(BM_MpcSolveWarm)->Unit(benchmark::kMillisecond)->MinTime(3.0);

// The same replay with the solver options before the timing change set: the side-by-side reference.
void BM_MpcSolveWarmPreviousOptions(benchmark::State& state) {
  MpcConfig cfg = ReplayConfig();
  test::UsePreviousSolverOptions(&cfg);
  ReplayWarm(state, Recording(), cfg);
}
BENCHMARK(BM_MpcSolveWarmPreviousOptions)->Unit(benchmark::kMillisecond)->MinTime(3.0);

double ThreadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

// One benchmark iteration = the whole pushed walk replayed warm (after an untimed cold start); the per-solve wall
// and thread CPU times of all passes give p50 / p99 / max counters [ms].
void BM_MpcSolvePushReplay(benchmark::State& state) {
  const std::vector<MpcInput>& in = PushRecording();
  MpcSolver solver;
  if (solver.Init(ReplayConfig()) != core::Status::kOk) state.SkipWithError("init");
  core::MpcPlan plan;
  std::vector<double> wall, cpu;
  wall.reserve(in.size() * 64);
  cpu.reserve(in.size() * 64);
  Tally tally;
  for (auto _ : state) {
    state.PauseTiming();
    solver.Reset();
    (void)solver.Solve(in[0], &plan);
    state.ResumeTiming();
    for (std::size_t i = 1; i < in.size(); ++i) {
      const double c0 = ThreadCpuMs();
      const auto t0 = std::chrono::steady_clock::now();
      (void)solver.Solve(in[i], &plan);
      wall.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      cpu.push_back(ThreadCpuMs() - c0);
      benchmark::DoNotOptimize(plan.node[1].r);
      tally.Add(solver);
    }
  }
  tally.Report(state);
  state.counters["wall_p50_ms"] = test::Percentile(wall, 50);
  state.counters["wall_p99_ms"] = test::Percentile(wall, 99);
  state.counters["wall_max_ms"] = test::Percentile(wall, 100);
  state.counters["cpu_p50_ms"] = test::Percentile(cpu, 50);
  state.counters["cpu_p99_ms"] = test::Percentile(cpu, 99);
  state.counters["cpu_max_ms"] = test::Percentile(cpu, 100);
}
BENCHMARK(BM_MpcSolvePushReplay)->Unit(benchmark::kMillisecond)->MinTime(5.0);

void BM_MpcSolveCold(benchmark::State& state) {
  const std::vector<MpcInput>& in = Recording();
  MpcSolver solver;
  if (solver.Init(ReplayConfig()) != core::Status::kOk) state.SkipWithError("init");
  core::MpcPlan plan;
  std::size_t i = 0;
  double iterations = 0.0;
  for (auto _ : state) {
    solver.Reset();
    (void)solver.Solve(in[i], &plan);
    benchmark::DoNotOptimize(plan.node[1].r);
    iterations += solver.stats().last_iterations;
    i = (i + 17) % in.size();
  }
  state.counters["iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_MpcSolveCold)->Unit(benchmark::kMillisecond)->MinTime(3.0);

}  // namespace
