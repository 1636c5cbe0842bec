// SPDX-License-Identifier: MIT
// Contact-space planner benchmarks: BM_FootstepPlan (cold, from the nominal), BM_FootstepPlanWarm (re-solve after
// the obstacle moved 2 cm), BM_FootstepPlanCeres (the same problem, residuals and stopping rule in Ceres).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <vector>

#include "control/footstep/footstep_optimiser.hpp"
#include "tests/control/footstep/footstep_test_scenes.hpp"
#ifdef STRIDER_FOOTSTEP_BENCH_CERES
#include "tests/control/footstep/ceres_reference.hpp"
#endif

namespace strider::footstep {
namespace {

using Optimiser = FootstepOptimiser<16, 8>;

// Scene of range(0) contacts (initial stance + range(0) - 2 footsteps of 0.2 m) and range(1) obstacles: a 0.3 m
// sphere resting on the path half way along the walk; then a cylinder that blocks the way back to the path
// (x = 2.5) and six obstacles of all three shapes beside the path (1.2-1.7 m off it).
struct Scene {
  core::ContactPlan plan;
  core::ObstacleSet obs;
};

Scene MakeScene(int contacts, int obstacles) {
  Scene s;
  s.plan = testing::PaperWalk(contacts - 2);
  const core::ObstacleState others[7] = {
      testing::Cylinder(7, 2.5, 0.3, 0.15, 1.2), testing::Cylinder(1, 0.6, -1.3, 0.15, 1.2),
      testing::Box(2, 1.0, -1.5, 0.15, 0.2, 0.4), testing::Sphere(3, 2.0, -1.2, 0.2),
      testing::Cylinder(4, 2.4, 1.7, 0.15, 1.2),  testing::Box(5, 2.9, -1.4, 0.15, 0.2, 0.4),
      testing::Sphere(6, 0.3, 1.5, 0.2)};
  s.obs.obstacle[0] = testing::Sphere(0, 0.1 * (contacts - 2), 0.0, 0.3);
  for (int i = 1; i < obstacles && i < 8; ++i) s.obs.obstacle[static_cast<std::size_t>(i)] = others[i - 1];
  s.obs.count = obstacles;
  return s;
}

// Per-solve wall times, for medians (Google Benchmark reports means).
class SolveTimes {
 public:
  SolveTimes() { t_.reserve(1 << 20); }
  void Start() { t0_ = std::chrono::steady_clock::now(); }
  void Stop() {
    if (t_.size() < t_.capacity())
      t_.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0_).count());
  }
  void Report(benchmark::State& state) {
    if (t_.empty()) return;
    std::sort(t_.begin(), t_.end());
    state.counters["p50_us"] = t_[t_.size() / 2];
    state.counters["p99_us"] = t_[t_.size() * 99 / 100];
  }

 private:
  std::vector<double> t_;
  std::chrono::steady_clock::time_point t0_;
};

void Report(benchmark::State& state, const FootstepResult& r) {
  state.counters["iterations"] = r.iterations;
  state.counters["inner"] = r.inner_iterations;
  state.counters["cost"] = r.final_cost;
  state.counters["clearance_m"] = r.min_clearance_m;
  state.counters["safe"] = r.safe ? 1.0 : 0.0;
}

// Cold: no warm start, no remembered side, from the nominal sequence (side choice included).
void BM_FootstepPlan(benchmark::State& state) {
  const Scene s = MakeScene(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  auto opt = std::make_unique<Optimiser>();
  if (opt->Init(FootstepConfig{}) != core::Status::kOk) state.SkipWithError("init");
  core::ContactPlan out;
  FootstepResult r;
  SolveTimes times;
  for (auto _ : state) {
    opt->Reset();
    times.Start();
    r = opt->Solve(s.plan, 0.0, s.obs, &out);
    times.Stop();
    benchmark::DoNotOptimize(out);
  }
  Report(state, r);
  times.Report(state);
}
BENCHMARK(BM_FootstepPlan)->Args({10, 1})->Args({16, 8})->Unit(benchmark::kMicrosecond);

// Warm: every solve follows one where the (stopped) obstacle was 2 cm away (it alternates between two positions).
void BM_FootstepPlanWarm(benchmark::State& state) {
  Scene s = MakeScene(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  auto opt = std::make_unique<Optimiser>();
  if (opt->Init(FootstepConfig{}) != core::Status::kOk) state.SkipWithError("init");
  core::ContactPlan out;
  FootstepResult r = opt->Solve(s.plan, 0.0, s.obs, &out);
  const double y0 = s.obs.obstacle[0].p_WO.y();
  const double side = static_cast<double>(opt->remembered_side(0));
  int k = 0;
  SolveTimes times;
  for (auto _ : state) {
    s.obs.obstacle[0].p_WO.y() = y0 + ((++k % 2) ? 0.02 * side : 0.0);
    times.Start();
    r = opt->Solve(s.plan, 0.0, s.obs, &out);
    times.Stop();
    benchmark::DoNotOptimize(out);
  }
  Report(state, r);
  times.Report(state);
  state.counters["warm"] = r.warm_started ? 1.0 : 0.0;
}
BENCHMARK(BM_FootstepPlanWarm)->Args({10, 1})->Args({16, 8})->Unit(benchmark::kMicrosecond);

#ifdef STRIDER_FOOTSTEP_BENCH_CERES
// The same problem in Ceres: the same residual blocks (cost functors over footstep_terms.hpp), the same stopping
// rule (LM, iterations, function/gradient/parameter tolerances, initial trust radius), dense normal Cholesky, from
// the same starting point: the nominal sequence shifted to the side our planner chose (Ceres has no side choice;
// from the raw nominal both end in the same unsafe, split local minimum). The problem is built inside the loop,
// as a solve would have to.
void RunCeres(benchmark::State& state, int max_iterations) {
  const Scene s = MakeScene(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  auto opt = std::make_unique<Optimiser>();
  if (opt->Init(FootstepConfig{}) != core::Status::kOk) state.SkipWithError("init");
  core::ContactPlan out;
  const FootstepResult r = opt->Solve(s.plan, 0.0, s.obs, &out);
  std::array<Vec2, Optimiser::kMaxContacts> x0{};
  for (int j = 0; j < s.plan.count; ++j) x0[static_cast<std::size_t>(j)] = opt->initial_guess(j);
  ceres::Solver::Options options = testing::CeresOptionsFor(opt->config());
  if (max_iterations > 0) options.max_num_iterations = max_iterations;
  ceres::Solver::Summary summary;
  SolveTimes times;
  for (auto _ : state) {
    auto p = x0;
    times.Start();
    summary = testing::SolveWithCeres(*opt, options, &p);
    times.Stop();
    benchmark::DoNotOptimize(p);
  }
  times.Report(state);
  state.counters["iterations"] = static_cast<double>(summary.iterations.size()) - 1.0;
  state.counters["cost"] = summary.final_cost;
  state.counters["ours_cost"] = r.final_cost;
  state.counters["converged"] = summary.termination_type == ceres::CONVERGENCE ? 1.0 : 0.0;
}

void BM_FootstepPlanCeres(benchmark::State& state) { RunCeres(state, 0); }
BENCHMARK(BM_FootstepPlanCeres)->Args({10, 1})->Args({16, 8})->Unit(benchmark::kMicrosecond);

// The same, but Ceres may iterate until it converges (cap 2000): the time Ceres needs to reach the optimum.
void BM_FootstepPlanCeresConverged(benchmark::State& state) { RunCeres(state, 2000); }
BENCHMARK(BM_FootstepPlanCeresConverged)->Args({10, 1})->Unit(benchmark::kMicrosecond);
#endif

}  // namespace
}  // namespace strider::footstep
