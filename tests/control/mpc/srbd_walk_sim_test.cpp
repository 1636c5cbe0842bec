// SPDX-License-Identifier: MIT
// Closed loop on the SRBD plant (1 kHz, forces held between solves, lockstep solves every 50 ms applied after a
// 50 ms latency): a 10-step forward walk, the paper's Fig. 3 pushes and forced solver failures. Deterministic: the
// solver runs with its iteration caps only (no time limits). Prints the solve-time and iteration distributions.
#include <gtest/gtest.h>

#include <cstdio>

#include "tests/control/mpc/mpc_test_support.hpp"
#include "tests/control/mpc/srbd_plant.hpp"

namespace strider::mpc {
namespace {

using core::Status;

struct Bounds {
  double com_z_min = 0.62, com_z_max = 0.78;  ///< CoM height band [m] (reference 0.70)
  double tilt_max = 0.25;                     ///< body tilt [rad]
};

const core::ContactPlan& Plan() {
  static const core::ContactPlan plan = test::MakeWalkPlan(10);  // 0.2 m steps, 0.2 m width, 0.75 s steps
  return plan;
}

test::ClosedLoopResult RunWalk(const test::ClosedLoopOptions& opt, MpcSolver* solver_out = nullptr) {
  MpcConfig cfg = test::DeterministicConfig();
  test::UsePlantReach(&cfg);
  MpcSolver local;
  MpcSolver& solver = solver_out != nullptr ? *solver_out : local;
  EXPECT_EQ(solver.Init(cfg), Status::kOk);
  return test::RunClosedLoop(solver, Plan(), test::StandingState(Plan(), cfg), opt);
}

void PrintDistribution(const char* name, const test::ClosedLoopResult& r) {
  std::vector<double> it(r.iterations.begin(), r.iterations.end());
  std::printf(
      "[%s] %zu solves: wall p50 %.1f p99 %.1f max %.1f ms | thread CPU p50 %.1f p99 %.1f max %.1f ms | "
      "iterations p50 %.0f p99 %.0f max %.0f\n",
      name, r.solve_ms.size(), test::Percentile(r.solve_ms, 50), test::Percentile(r.solve_ms, 99),
      test::Percentile(r.solve_ms, 100), test::Percentile(r.cpu_ms, 50), test::Percentile(r.cpu_ms, 99),
      test::Percentile(r.cpu_ms, 100), test::Percentile(it, 50), test::Percentile(it, 99), test::Percentile(it, 100));
}

// Touchdown foothold error of every contact of the walk (x, y) [m]; index = contact index.
std::vector<core::Vec3> FootholdErrors(const test::ClosedLoopResult& r) {
  std::vector<core::Vec3> e(static_cast<std::size_t>(Plan().count), core::Vec3::Zero());
  for (const test::Touchdown& td : r.touchdowns) {
    e[static_cast<std::size_t>(td.contact)] = td.p - Plan().contact[static_cast<std::size_t>(td.contact)].p_WS;
  }
  return e;
}

void ExpectWalkCompleted(const test::ClosedLoopResult& r, const Bounds& b) {
  EXPECT_FALSE(r.fell);
  EXPECT_GT(r.min_com_z, b.com_z_min);
  EXPECT_LT(r.max_com_z, b.com_z_max);
  EXPECT_LT(r.max_tilt, b.tilt_max);
  EXPECT_EQ(static_cast<int>(r.touchdowns.size()), Plan().count - 2);  // every footstep taken
  EXPECT_NEAR(r.final_state.r.x(), 2.0, 0.05);                         // stands over the last footholds
  EXPECT_NEAR(r.final_state.r.y(), 0.0, 0.05);
  EXPECT_LT(r.final_state.rd.norm(), 0.05);
}

TEST(SrbdWalkSimTest, WalksTenStepsAlongThePlan) {
  const test::ClosedLoopResult r = RunWalk(test::ClosedLoopOptions{});
  PrintDistribution("walk", r);
  ExpectWalkCompleted(r, Bounds{0.66, 0.72, 0.12});
  for (Status s : r.status) EXPECT_EQ(s, Status::kOk);
  // Unpushed, the MPC places the feet close to the plan (it may adjust them: x-y tracking is the light term).
  const std::vector<core::Vec3> e = FootholdErrors(r);
  for (int c = 2; c < Plan().count; ++c) {
    EXPECT_LT(e[static_cast<std::size_t>(c)].head<2>().norm(), 0.08) << "contact " << c;
    EXPECT_NEAR(e[static_cast<std::size_t>(c)].z(), 0.0, 1e-9);
  }
}

TEST(SrbdWalkSimTest, RecoversFromThePushesOfFig3WithLongerSteps) {
  test::ClosedLoopOptions opt;
  opt.pushes = {test::Push{0.25}, test::Push{0.85}};  // 97.5 N (2.5 m_r) for 0.1 s, forward
  const test::ClosedLoopResult r = RunWalk(opt);
  PrintDistribution("push", r);
  ASSERT_GE(r.pushes[0].t_applied, 0.0);
  ASSERT_GE(r.pushes[1].t_applied, 0.0);
  ExpectWalkCompleted(r, Bounds{});
  const test::ClosedLoopResult nominal = RunWalk(test::ClosedLoopOptions{});
  const std::vector<core::Vec3> e = FootholdErrors(r);
  const std::vector<core::Vec3> e0 = FootholdErrors(nominal);
  for (const test::Push& pu : r.pushes) {
    // The next two footsteps after the push (the first may be about to land and can hardly move): the MPC steps
    // further forward than the plan, and than it does unpushed, as in Fig. 3.
    double best = -1.0, best0 = 0.0;
    int seen = 0;
    for (const test::Touchdown& td : r.touchdowns) {
      if (td.t <= pu.t_applied || seen == 2) continue;
      ++seen;
      const double dx = e[static_cast<std::size_t>(td.contact)].x();
      const double dx0 = e0[static_cast<std::size_t>(td.contact)].x();
      std::printf("[push] at t=%.2f (CoM x %.2f): footstep %d lands %+.3f m from the plan in x (unpushed %+.3f)\n",
                  pu.t_applied, pu.x_trigger, td.contact, dx, dx0);
      if (dx > best) {
        best = dx;
        best0 = dx0;
      }
    }
    ASSERT_EQ(seen, 2);
    EXPECT_GT(best, 0.02);
    EXPECT_GT(best - best0, 0.015);
  }
  // All footholds stay near the plan, and the last ones are back on it.
  for (int c = 2; c < Plan().count; ++c) EXPECT_LT(e[static_cast<std::size_t>(c)].head<2>().norm(), 0.2) << c;
  for (int c = Plan().count - 3; c < Plan().count; ++c)
    EXPECT_LT(e[static_cast<std::size_t>(c)].head<2>().norm(), 0.03) << c;
}

TEST(SrbdWalkSimTest, RecoversFromForcedSolverFailures) {
  test::ClosedLoopOptions opt;
  opt.fail_at_solve = 40;  // mid-walk (t = 2 s) ...
  opt.fail_count = 5;      // ... five Ipopt runs time out: K = 3 failures, then a cold start that also fails
  MpcSolver solver;
  const test::ClosedLoopResult r = RunWalk(opt, &solver);
  PrintDistribution("failures", r);
  ExpectWalkCompleted(r, Bounds{0.64, 0.74, 0.2});
  int failed = 0;
  for (std::size_t i = 0; i < r.status.size(); ++i) {
    if (r.status[i] != Status::kOk) {
      ++failed;
      EXPECT_EQ(r.status[i], Status::kTimeout);
      EXPECT_GE(i, 40u);
      EXPECT_LT(i, 45u);
    }
  }
  EXPECT_EQ(failed, 5);
  EXPECT_EQ(solver.stats().failures, 5u);
  EXPECT_GE(solver.stats().cold_starts, 3u);  // start-up, after K failures, and again after the failed cold start
  EXPECT_EQ(solver.stats().consecutive_failures, 0u);
  EXPECT_TRUE(r.warm.back());  // back to warm starts
}

}  // namespace
}  // namespace strider::mpc
