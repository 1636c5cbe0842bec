// SPDX-License-Identifier: MIT
// Contact-space planner benchmarks: BM_FootstepPlan (cold, from the nominal), BM_FootstepPlanWarm (re-solve after
// the obstacle moved 2 cm), BM_FootstepPlanHard / HardWarm (planner requests captured from campaign runs,
// fixtures/), and the Ceres reference pairs at equal accuracy (README.md "Footstep planner vs Ceres"):
// BM_FootstepPlanCeres* (the same problem, residuals and stopping rule in Ceres, built outside the timed loop);
// BM_Viability (the DCM viability rule, which runs in the RT tick while the planner is in force).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "control/footstep/capture_step.hpp"
#include "control/footstep/footstep_optimiser.hpp"
#include "control/footstep/nominal_plan.hpp"
#include "tests/bench/planner_fixture.hpp"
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
  /// p50_us, p99_us, max_us (nearest rank over the recorded solves), as `prefix`p50_us etc.
  void Report(benchmark::State& state, const std::string& prefix = "") {
    if (t_.empty()) return;
    std::sort(t_.begin(), t_.end());
    state.counters[prefix + "p50_us"] = t_[t_.size() / 2];
    state.counters[prefix + "p99_us"] = t_[t_.size() * 99 / 100];
    state.counters[prefix + "max_us"] = t_.back();
  }
  double Median() {
    if (t_.empty()) return 0.0;
    std::sort(t_.begin(), t_.end());
    return t_[t_.size() / 2];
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


// ---- DCM viability (capture_step.hpp AdjustForViability), once per RT tick while the planner owns the footholds ----
// range(0) = 0: a walking DCM (single stance on contact 2 at t = 2.0, the next touchdown 0.5 s ahead): nothing moves,
// the common case. 1: the DCM 5 cm behind the stance sole: the next foothold and the 7 after it move. The plan is
// restored before each call (outside the timed span; the Google Benchmark time includes that copy).
void BM_Viability(benchmark::State& state) {
  NominalParams n;
  n.steps = 10;
  n.start_s = 1.0;
  core::ContactPlan walk;
  if (GenerateNominalPlan(n, &walk) != core::Status::kOk) state.SkipWithError("nominal plan");
  CaptureParams p;
  p.viability = true;
  const Eigen::Vector2d ps(0.2, 0.1), at(0.37, -0.05);
  const Eigen::Vector2d xi = state.range(0) == 0 ? Eigen::Vector2d(ps + (at - ps) * std::exp(-p.omega * 0.5))
                                                 : Eigen::Vector2d(0.15, 0.08);
  SolveTimes times;
  core::ContactPlan plan = walk;
  int moved = 0;
  for (auto _ : state) {
    plan = walk;
    times.Start();
    const ViabilityResult r = AdjustForViability(p, 2.0, xi, &plan);
    times.Stop();
    moved = r.contact;
    benchmark::DoNotOptimize(plan);
  }
  if ((state.range(0) == 0) != (moved < 0)) state.SkipWithError("the scene did not give the case it names");
  state.counters["moved_contact"] = moved;
  times.Report(state);
}
BENCHMARK(BM_Viability)->Arg(0)->Arg(1)->ArgName("dcm_behind")->Unit(benchmark::kMicrosecond);

// ---- Planner requests captured from campaign runs (fixtures/README.md) --------------------------------------------

using HardOptimiser = FootstepOptimiser<core::kMaxContacts, core::kMaxObstacles>;  // the firmware's capacities

struct Request {
  core::ContactPlan plan;
  double t = 0.0;
  core::ObstacleSet obs;
};

// The request 10 ms later, as the next planner tick would see it: time and obstacles advanced at their velocity.
Request Advanced(const Request& rq, double dt) {
  Request n = rq;
  n.t += dt;
  n.obs.t += dt;
  for (int i = 0; i < n.obs.count; ++i) {
    auto& o = n.obs.obstacle[static_cast<std::size_t>(i)];
    o.p_WO += o.v_WO * dt;
  }
  return n;
}

struct HardSet {
  std::vector<Request> requests;
  std::vector<std::string> names;
  std::string error;
};

const HardSet& Hard() {
  static const HardSet set = [] {
    HardSet h;
    try {
      for (const std::string& path : strider::testing::HardFixturePaths())
        for (const auto& fx : strider::testing::LoadPlannerFixtures(path)) {
          h.requests.push_back({fx.request.nominal, fx.request.t, fx.request.obstacles});
          h.names.push_back(fx.name);
        }
      if (h.requests.empty()) h.error = "no fixtures in tests/bench/fixtures (hard_*.yaml)";
    } catch (const std::exception& e) {
      h.error = e.what();
    }
    return h;
  }();
  return set;
}

// Cold: Reset, then solve the captured request (side choice included), as BM_FootstepPlan.
void HardCold(benchmark::State& state, const Request& rq) {
  auto opt = std::make_unique<HardOptimiser>();
  if (opt->Init(FootstepConfig{}) != core::Status::kOk) state.SkipWithError("init");
  core::ContactPlan out;
  FootstepResult r;
  SolveTimes times;
  for (auto _ : state) {
    opt->Reset();
    times.Start();
    r = opt->Solve(rq.plan, rq.t, rq.obs, &out);
    times.Stop();
    benchmark::DoNotOptimize(out);
  }
  Report(state, r);
  state.counters["converged"] = (r.status == core::Status::kOk || r.status == core::Status::kInfeasible) ? 1.0 : 0.0;
  state.counters["obstacles"] = rq.obs.count;
  state.counters["contacts"] = rq.plan.count;
  times.Report(state);
}

// Warm: alternates between the request and the same one 10 ms later (obstacles moved at their velocity), each solve
// warm-started from the one before, as consecutive planner ticks.
void HardWarm(benchmark::State& state, const Request& rq) {
  auto opt = std::make_unique<HardOptimiser>();
  if (opt->Init(FootstepConfig{}) != core::Status::kOk) state.SkipWithError("init");
  const Request next = Advanced(rq, 0.01);
  core::ContactPlan out;
  FootstepResult r = opt->Solve(rq.plan, rq.t, rq.obs, &out);
  int k = 0;
  int warm = 0, solves = 0;
  SolveTimes times;
  for (auto _ : state) {
    const Request& q = (++k % 2) ? next : rq;
    times.Start();
    r = opt->Solve(q.plan, q.t, q.obs, &out);
    times.Stop();
    warm += r.warm_started ? 1 : 0;
    ++solves;
    benchmark::DoNotOptimize(out);
  }
  Report(state, r);
  state.counters["warm_fraction"] = solves > 0 ? static_cast<double>(warm) / solves : 0.0;
  times.Report(state);
}

#ifdef STRIDER_FOOTSTEP_BENCH_CERES
// ---- The Ceres reference at equal accuracy ---------------------------------------------------------------------
// The same problem in Ceres: the same residual blocks (cost functors over footstep_terms.hpp), the same stopping
// rule (LM, iterations, function/gradient/parameter tolerances, initial trust radius), dense normal Cholesky, from
// the same starting point: the initial guess of the candidate our planner kept (the nominal sequence shifted to the
// side it chose; Ceres has no side choice). The ceres::Problem is built once, outside the timed loop; the loop
// resets the parameters to that start point and calls ceres::Solve (which still runs Ceres' own per-Solve
// preprocessing: that is part of its solve).
//
// Every pair reports both sides: ours_* / ceres_* cost, converged, clearance_m, safe, iterations; max_dp_mm (the
// largest footstep position difference); same_result = 1 when |cost_ours - cost_ceres| <= 1e-6 max(1, cost_ours)
// and max_dp_mm <= 1. ours_p50_us is our cold median on the same problem in the same process; ratio_p50
// (ceres p50 / ours p50) is reported only when same_result = 1.

enum class CeresMode {
  kOwnRule,    // our stopping rule, our iteration cap (30)
  kConverged,  // our tolerances, cap 2000: Ceres' own convergence
  kToCost,     // tight tolerances, cap 2000, stopped by a callback as soon as its cost <= our final cost (+ tol)
};

class StopAtCost final : public ceres::IterationCallback {
 public:
  explicit StopAtCost(double target) : target_(target) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (s.cost <= target_) {
      reached_ = true;
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }
  void Clear() { reached_ = false; }
  bool reached() const { return reached_; }

 private:
  double target_;
  bool reached_ = false;
};

constexpr double kCostTol = 1e-6;  // relative, of max(1, cost)
constexpr double kPosTolMm = 1.0;

template <class Opt>
void CeresPair(benchmark::State& state, const Request& rq, CeresMode mode) {
  auto opt = std::make_unique<Opt>();
  if (opt->Init(FootstepConfig{}) != core::Status::kOk) state.SkipWithError("init");
  // Ours, cold, on the same problem (untimed by the framework; its median for the ratio).
  core::ContactPlan out;
  FootstepResult r;
  SolveTimes ours;
  for (int k = 0; k < 201; ++k) {
    opt->Reset();
    ours.Start();
    r = opt->Solve(rq.plan, rq.t, rq.obs, &out);
    ours.Stop();
  }
  const double ours_p50 = ours.Median();
  using Positions = typename testing::CeresReferenceProblem<Opt>::Positions;
  Positions x0{};
  for (int j = 0; j < rq.plan.count; ++j) x0[static_cast<std::size_t>(j)] = opt->initial_guess(j);
  auto problem = std::make_unique<testing::CeresReferenceProblem<Opt>>(*opt);
  ceres::Solver::Options options = testing::CeresOptionsFor(opt->config());
  const double target = r.final_cost + kCostTol * std::max(1.0, r.final_cost);
  StopAtCost stop(target);
  if (mode != CeresMode::kOwnRule) options.max_num_iterations = 2000;
  if (mode == CeresMode::kToCost) {
    options.function_tolerance = 1e-12;
    options.gradient_tolerance = 1e-12;
    options.parameter_tolerance = 1e-12;
    options.callbacks.push_back(&stop);
  }
  ceres::Solver::Summary summary;
  SolveTimes times;
  for (auto _ : state) {
    problem->SetPositions(x0);
    stop.Clear();
    times.Start();
    problem->Solve(options, &summary);
    times.Stop();
  }
  Positions p{};
  problem->GetPositions(&p);
  double dp = 0.0;
  for (int j = 0; j < out.count; ++j)
    dp = std::max(dp, (p[static_cast<std::size_t>(j)] - Vec2(out.contact[j].p_WS.head<2>())).norm());
  const FootstepConfig& c = opt->config();
  double viol = 0.0;
  for (int j = opt->first_free(); j < opt->num_contacts(); ++j)
    viol = std::max(viol, RelativeDistanceViolation(c, opt->contact_geom(j - 1), p[static_cast<std::size_t>(j - 1)],
                                                    p[static_cast<std::size_t>(j)]));
  const double ceres_clear = opt->ClearanceAt(p);
  const bool ceres_safe = ceres_clear >= c.d_th_m && viol <= 1e-9;  // the rule of FootstepResult::safe
  const bool same = std::abs(r.final_cost - summary.final_cost) <= kCostTol * std::max(1.0, r.final_cost) &&
                    dp * 1e3 <= kPosTolMm;
  const bool ours_conv = r.status == core::Status::kOk || r.status == core::Status::kInfeasible;
  const bool ceres_conv = summary.termination_type == ceres::CONVERGENCE;
  times.Report(state);  // p50_us, p99_us, max_us: Ceres
  auto& k = state.counters;
  k["ours_cost"] = r.final_cost;
  k["ceres_cost"] = summary.final_cost;
  k["ours_converged"] = ours_conv ? 1.0 : 0.0;
  k["ceres_converged"] = ceres_conv ? 1.0 : 0.0;
  k["ours_clearance_m"] = r.min_clearance_m;
  k["ceres_clearance_m"] = ceres_clear;
  k["ours_safe"] = r.safe ? 1.0 : 0.0;
  k["ceres_safe"] = ceres_safe ? 1.0 : 0.0;
  k["ours_iterations"] = r.iterations;
  k["ceres_iterations"] = static_cast<double>(summary.iterations.size()) - 1.0;
  k["max_dp_mm"] = dp * 1e3;
  k["ours_p50_us"] = ours_p50;
  // Consistency of the two problems: our cost function evaluated at Ceres' end point (relative difference).
  k["cost_check"] = std::abs(opt->CostAt(p) - summary.final_cost) / std::max(1.0, summary.final_cost);
  if (mode == CeresMode::kToCost) {
    k["target_cost"] = target;
    k["reached_cost"] = stop.reached() ? 1.0 : 0.0;
  }
  // A ratio only at the same result (for kToCost: the target reached, at our footsteps).
  const bool comparable = same && (mode != CeresMode::kToCost || stop.reached());
  k["same_result"] = comparable ? 1.0 : 0.0;
  if (comparable && ours_p50 > 0.0) k["ratio_p50"] = times.Median() / ours_p50;
}

Request SceneRequest(benchmark::State& state) {
  const Scene s = MakeScene(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  return {s.plan, 0.0, s.obs};
}

void BM_FootstepPlanCeres(benchmark::State& state) { CeresPair<Optimiser>(state, SceneRequest(state), CeresMode::kOwnRule); }
BENCHMARK(BM_FootstepPlanCeres)->Args({10, 1})->Args({16, 8})->Unit(benchmark::kMicrosecond);

// Ceres may iterate until it converges by its own tests (our tolerances, cap 2000).
void BM_FootstepPlanCeresConverged(benchmark::State& state) {
  CeresPair<Optimiser>(state, SceneRequest(state), CeresMode::kConverged);
}
BENCHMARK(BM_FootstepPlanCeresConverged)->Args({10, 1})->Args({16, 8})->Unit(benchmark::kMicrosecond);

// Time to our cost: Ceres stopped as soon as its cost is within tolerance of our final cost (reached_cost 0: never).
void BM_FootstepPlanCeresToCost(benchmark::State& state) {
  CeresPair<Optimiser>(state, SceneRequest(state), CeresMode::kToCost);
}
BENCHMARK(BM_FootstepPlanCeresToCost)->Args({10, 1})->Args({16, 8})->Unit(benchmark::kMicrosecond);

// Building the ceres::Problem alone (what the timed loops above leave out). Kept because our Solve includes its own
// set-up from the request (geometry, footprints), while Ceres' problem changes with every request too: a planner
// built on Ceres would pay build + solve per request; this row lets a reader add it.
void BM_FootstepPlanCeresBuild(benchmark::State& state) {
  const Request rq = SceneRequest(state);
  auto opt = std::make_unique<Optimiser>();
  if (opt->Init(FootstepConfig{}) != core::Status::kOk) state.SkipWithError("init");
  core::ContactPlan out;
  (void)opt->Solve(rq.plan, rq.t, rq.obs, &out);
  SolveTimes times;
  for (auto _ : state) {
    times.Start();
    auto problem = std::make_unique<testing::CeresReferenceProblem<Optimiser>>(*opt);
    times.Stop();
    benchmark::DoNotOptimize(problem);
  }
  times.Report(state);
}
BENCHMARK(BM_FootstepPlanCeresBuild)->Args({10, 1})->Args({16, 8})->Unit(benchmark::kMicrosecond);
#endif

// BM_FootstepPlanHard/<i> (cold), BM_FootstepPlanHardWarm/<i>, and with Ceres BM_FootstepPlanHardCeres/<i> (own
// rule), BM_FootstepPlanHardCeresConverged/<i>, BM_FootstepPlanHardCeresToCost/<i>: i indexes the sorted fixtures.
int RegisterHard() {
  const HardSet& h = Hard();
  if (!h.error.empty()) {
    benchmark::RegisterBenchmark("BM_FootstepPlanHard", [](benchmark::State& s) {
      for (auto _ : s) {
      }
      s.SkipWithError(Hard().error.c_str());
    });
    return 0;
  }
  for (std::size_t i = 0; i < h.requests.size(); ++i) {
    const std::string n = "/" + std::to_string(i);
    benchmark::RegisterBenchmark(("BM_FootstepPlanHard" + n).c_str(),
                                 [i](benchmark::State& s) { HardCold(s, Hard().requests[i]); })
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_FootstepPlanHardWarm" + n).c_str(),
                                 [i](benchmark::State& s) { HardWarm(s, Hard().requests[i]); })
        ->Unit(benchmark::kMicrosecond);
#ifdef STRIDER_FOOTSTEP_BENCH_CERES
    benchmark::RegisterBenchmark(("BM_FootstepPlanHardCeres" + n).c_str(), [i](benchmark::State& s) {
      CeresPair<HardOptimiser>(s, Hard().requests[i], CeresMode::kOwnRule);
    })->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_FootstepPlanHardCeresConverged" + n).c_str(), [i](benchmark::State& s) {
      CeresPair<HardOptimiser>(s, Hard().requests[i], CeresMode::kConverged);
    })->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_FootstepPlanHardCeresToCost" + n).c_str(), [i](benchmark::State& s) {
      CeresPair<HardOptimiser>(s, Hard().requests[i], CeresMode::kToCost);
    })->Unit(benchmark::kMicrosecond);
#endif
  }
  return static_cast<int>(h.requests.size());
}
[[maybe_unused]] const int kHardRegistered = RegisterHard();

}  // namespace
}  // namespace strider::footstep
