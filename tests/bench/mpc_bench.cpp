// SPDX-License-Identifier: MIT
// MPC solve benchmarks (DESIGN.md §6 names): warm solves replaying a recorded receding-horizon walk in order (each
// warm-started from the previous one, as in closed loop) and cold solves of the same snapshots. Library defaults,
// i.e. the real-time options (wall budget, CPU limit, late threshold).
#include <benchmark/benchmark.h>

#include <vector>

#include "control/mpc/mpc_solver.hpp"
#include "tests/control/mpc/mpc_test_support.hpp"
#include "tests/control/mpc/srbd_plant.hpp"

namespace {

using namespace strider;
using namespace strider::mpc;

// Snapshots of a closed-loop 10-step walk with the paper's two pushes (solves every 50 ms), recorded once.
const std::vector<MpcInput>& Recording() {
  static const std::vector<MpcInput> inputs = [] {
    const MpcConfig cfg = test::DeterministicConfig();
    MpcSolver solver;
    (void)solver.Init(cfg);
    const core::ContactPlan plan = test::MakeWalkPlan(10);
    test::ClosedLoopOptions opt;
    opt.pushes = {test::Push{0.25}, test::Push{0.85}};
    return test::RunClosedLoop(solver, plan, test::StandingState(plan, cfg), opt, false, true).inputs;
  }();
  return inputs;
}

void BM_MpcSolveWarm(benchmark::State& state) {
  const std::vector<MpcInput>& in = Recording();
  MpcSolver solver;
  if (solver.Init(MpcConfig{}) != core::Status::kOk) state.SkipWithError("init");
  core::MpcPlan plan;
  std::size_t i = 0;
  double iterations = 0.0, failures = 0.0;
  for (auto _ : state) {
    if (i == 0) {  // start of the replay: an untimed cold solve
      state.PauseTiming();
      solver.Reset();
      (void)solver.Solve(in[0], &plan);
      i = 1;
      state.ResumeTiming();
    }
    const core::Status st = solver.Solve(in[i], &plan);
    benchmark::DoNotOptimize(plan.node[1].r);
    iterations += solver.stats().last_iterations;
    failures += (st == core::Status::kOk || st == core::Status::kIterationLimit) ? 0.0 : 1.0;
    i = (i + 1) % in.size();
  }
  state.counters["iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
  state.counters["failures"] = benchmark::Counter(failures, benchmark::Counter::kAvgIterations);
  state.counters["kkt_dim"] = solver.stats().last_kkt_dimension;
}
BENCHMARK(BM_MpcSolveWarm)->Unit(benchmark::kMillisecond)->MinTime(3.0);

void BM_MpcSolveCold(benchmark::State& state) {
  const std::vector<MpcInput>& in = Recording();
  MpcSolver solver;
  if (solver.Init(MpcConfig{}) != core::Status::kOk) state.SkipWithError("init");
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
