// SPDX-License-Identifier: MIT
// Cross-check against Ceres: the same residual blocks (cost functors over footstep_terms.hpp), solved by Ceres'
// Levenberg-Marquardt from the same initial guess, reach the same optimum as the fixed-size solver.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "control/footstep/footstep_optimiser.hpp"
#include "tests/control/footstep/ceres_reference.hpp"
#include "tests/control/footstep/footstep_test_scenes.hpp"

namespace strider::footstep {
namespace {

using testing::Box;
using testing::Cylinder;
using testing::Obstacles;
using testing::PaperWalk;
using testing::Sphere;

using Optimiser = FootstepOptimiser<core::kMaxContacts, core::kMaxObstacles>;

struct Case {
  const char* name;
  core::ContactPlan plan;
  core::ObstacleSet obs;
  double t_now;
};

std::vector<Case> Cases() {
  return {
      {"sphere on the path (10 contacts)", PaperWalk(8), Obstacles({Sphere(1, 1.0, 0.0, 0.3)}), 0.0},
      {"sphere on the path (14 contacts)", PaperWalk(12), Obstacles({Sphere(1, 1.3, 0.0, 0.3)}), 0.0},
      {"box", PaperWalk(12), Obstacles({Box(1, 1.3, 0.0, 0.2, 0.25, 0.3)}), 0.0},
      {"moving sphere", PaperWalk(12), Obstacles({Sphere(1, 1.3, 1.0, 0.3, 0.0, -0.3)}, 2.0), 2.0},
      {"three shapes", PaperWalk(20),
       Obstacles({Sphere(1, 1.0, 0.05, 0.25), Cylinder(2, 2.2, -0.1, 0.2, 1.0), Box(3, 3.2, 0.0, 0.2, 0.2, 0.25)}),
       0.0},
  };
}

FootstepConfig Tight() {
  FootstepConfig tight;
  tight.function_tolerance = 1e-12;
  tight.gradient_tolerance = 1e-10;
  tight.parameter_tolerance = 1e-12;
  tight.max_iterations = 500;
  return tight;
}

// Ceres methods tried from the same initial guess, in this order: its Levenberg-Marquardt with our stopping rule,
// the same with non-monotonic steps, dogleg, and line-search BFGS. Plain LM (a Gauss-Newton model) stalls on the
// dead-zone barriers of the larger problems, creeping with a collapsing trust region (the failure the issue
// measured); the others get there.
std::vector<std::pair<const char*, ceres::Solver::Options>> CeresMethods(const FootstepConfig& c) {
  std::vector<std::pair<const char*, ceres::Solver::Options>> m;
  ceres::Solver::Options o = testing::CeresOptionsFor(c);
  o.max_num_iterations = 2000;
  m.emplace_back("LM", o);
  o.use_nonmonotonic_steps = true;
  m.emplace_back("LM non-monotonic", o);
  o.use_nonmonotonic_steps = false;
  o.trust_region_strategy_type = ceres::DOGLEG;
  m.emplace_back("dogleg", o);
  o = testing::CeresOptionsFor(c);
  o.max_num_iterations = 2000;
  o.minimizer_type = ceres::LINE_SEARCH;
  o.line_search_direction_type = ceres::BFGS;
  m.emplace_back("BFGS", o);
  return m;
}

// Tolerance of the comparison: both run to tight tolerances (relative cost decrease 1e-12). The best Ceres result
// equals ours to 1e-7 in relative cost and 1e-5 m in every contact position; no Ceres method ends lower than ours
// (by more than 1e-9 relative); and Ceres started at our solution stops there (stationary for it too).
TEST(FootstepOptimiserCeresTest, CeresReachesTheSameOptimumFromTheSameInitialGuess) {
  const FootstepConfig tight = Tight();
  for (const Case& c : Cases()) {
    SCOPED_TRACE(c.name);
    auto opt = std::make_unique<Optimiser>();
    ASSERT_EQ(opt->Init(tight), core::Status::kOk);
    core::ContactPlan out;
    const FootstepResult r = opt->Solve(c.plan, c.t_now, c.obs, &out);
    ASSERT_TRUE(r.safe);
    ASSERT_EQ(r.status, core::Status::kOk);
    double best_cost = std::numeric_limits<double>::infinity(), best_dist = 0.0;
    const char* best_name = "";
    for (const auto& [name, options] : CeresMethods(tight)) {
      std::array<Vec2, core::kMaxContacts> p{};
      for (int j = 0; j < out.count; ++j) p[static_cast<std::size_t>(j)] = opt->initial_guess(j);
      const ceres::Solver::Summary s = testing::SolveWithCeres(*opt, options, &p);
      EXPECT_NEAR(opt->CostAt(p), s.final_cost, 1e-9 * (1.0 + s.final_cost));  // same cost convention (1/2 |e|^2)
      EXPECT_GE(s.final_cost, r.final_cost * (1.0 - 1e-9)) << name << " found a lower cost";
      double dist = 0.0;
      for (int j = 0; j < out.count; ++j)
        dist = std::max(dist, (p[static_cast<std::size_t>(j)] - Vec2(out.contact[j].p_WS.head<2>())).norm());
      std::printf("[ceres] %-34s ours %3d it cost %.9g | ceres %-16s %4d it cost %.9g  max |dp| %.1e\n", c.name,
                  r.iterations, r.final_cost, name, static_cast<int>(s.iterations.size()) - 1, s.final_cost, dist);
      if (s.final_cost < best_cost) {
        best_cost = s.final_cost;
        best_dist = dist;
        best_name = name;
      }
    }
    SCOPED_TRACE(best_name);
    EXPECT_NEAR(best_cost, r.final_cost, 1e-7 * r.final_cost);
    EXPECT_LE(best_dist, 1e-5);
    // Started at our solution, Ceres' LM does not move.
    std::array<Vec2, core::kMaxContacts> p{};
    for (int j = 0; j < out.count; ++j) p[static_cast<std::size_t>(j)] = out.contact[j].p_WS.head<2>();
    const ceres::Solver::Summary s = testing::SolveWithCeres(*opt, testing::CeresOptionsFor(tight), &p);
    EXPECT_LE(static_cast<int>(s.iterations.size()) - 1, 2);
    EXPECT_NEAR(s.final_cost, r.final_cost, 1e-9 * r.final_cost);
  }
}

TEST(FootstepOptimiserCeresTest, UnderTheDefaultStoppingRuleOursEndsAtTheOptimumAndCeresNoLower) {
  const FootstepConfig cfg;  // function_tolerance 3e-4, 30 iterations
  for (const Case& c : Cases()) {
    SCOPED_TRACE(c.name);
    auto opt = std::make_unique<Optimiser>();
    ASSERT_EQ(opt->Init(cfg), core::Status::kOk);
    core::ContactPlan out;
    const FootstepResult r = opt->Solve(c.plan, c.t_now, c.obs, &out);
    std::array<Vec2, core::kMaxContacts> p{};
    for (int j = 0; j < out.count; ++j) p[static_cast<std::size_t>(j)] = opt->initial_guess(j);
    const ceres::Solver::Summary s = testing::SolveWithCeres(*opt, testing::CeresOptionsFor(cfg), &p);
    // Ours converges within the rule (function tolerance 3e-4) to within 1e-3 of the tight optimum; Ceres' LM under
    // the same rule ends at or above it.
    EXPECT_EQ(r.status, core::Status::kOk);
    auto ref = std::make_unique<Optimiser>();
    ASSERT_EQ(ref->Init(Tight()), core::Status::kOk);
    core::ContactPlan ref_out;
    const FootstepResult r_tight = ref->Solve(c.plan, c.t_now, c.obs, &ref_out);
    EXPECT_NEAR(r.final_cost, r_tight.final_cost, 1e-3 * r_tight.final_cost);
    EXPECT_GE(s.final_cost, r_tight.final_cost * (1.0 - 1e-9));
    std::printf("[ceres] %-34s default rule: ours %2d it cost %.6g | ceres %2d it cost %.6g (%s)\n", c.name,
                r.iterations, r.final_cost, static_cast<int>(s.iterations.size()) - 1, s.final_cost,
                ceres::TerminationTypeToString(s.termination_type));
  }
}

}  // namespace
}  // namespace strider::footstep
