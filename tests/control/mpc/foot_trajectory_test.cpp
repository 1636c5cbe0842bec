// SPDX-License-Identifier: MIT
// Sole trajectories: rest on footholds, half-sine swings between them, a swing under way continues from the measured
// state and still lands on the solved foothold at rest in x-y; derivatives against finite differences.
#include "control/mpc/foot_trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/control/mpc/mpc_test_support.hpp"

namespace strider::mpc {
namespace {

using core::Vec3;

std::array<Vec3, core::kMaxContacts> Footholds(const core::ContactPlan& plan) {
  std::array<Vec3, core::kMaxContacts> f{};
  for (int c = 0; c < plan.count; ++c) f[static_cast<std::size_t>(c)] = plan.contact[static_cast<std::size_t>(c)].p_WS;
  return f;
}

void ExpectDerivativesMatch(const FootTrajectory& ft, int foot, double t) {
  const double h = 1e-6;
  const FootState a = ft.Eval(foot, t - h), b = ft.Eval(foot, t + h), c = ft.Eval(foot, t);
  EXPECT_LT(((b.p - a.p) / (2 * h) - c.pd).norm(), 1e-6) << "t " << t;
  EXPECT_LT(((b.pd - a.pd) / (2 * h) - c.pdd).norm(), 1e-4) << "t " << t;
}

TEST(FootTrajectoryTest, RestsOnFootholdsAndSwingsWithTheHalfSineApex) {
  const core::ContactPlan plan = test::MakeWalkPlan(4, 0.2, 0.2, 0.75, 0.6, 0.5, 0.08);
  std::array<Vec3, core::kMaxContacts> f = Footholds(plan);
  f[2] = Vec3(0.25, 0.12, 0.0);  // the MPC moved L1
  SrbdState s0 = test::StandingState(plan, test::DeterministicConfig(), 0.2);
  FootTrajectory ft;
  ft.Setup(&plan, s0, f);
  const FootState on = ft.Eval(core::kLeft, 0.4);
  EXPECT_TRUE(on.stance);
  EXPECT_EQ(on.p, f[0]);
  EXPECT_EQ(on.pd, Vec3::Zero());
  const FootState apex = ft.Eval(core::kLeft, 0.8);  // mid-swing 0.5 -> 1.1
  EXPECT_FALSE(apex.stance);
  EXPECT_NEAR(apex.p.x(), 0.125, 1e-12);
  EXPECT_NEAR(apex.p.y(), 0.11, 1e-12);
  EXPECT_NEAR(apex.p.z(), 0.08, 1e-12);
  const FootState land = ft.Eval(core::kLeft, 1.1 - 1e-9);
  EXPECT_LT((land.p - f[2]).norm(), 1e-6);
  EXPECT_LT(land.pd.head<2>().norm(), 1e-6);  // lands at rest in x-y
  EXPECT_TRUE(ft.Eval(core::kLeft, 1.1).stance);
  for (double t : {0.55, 0.7, 0.9, 1.05}) ExpectDerivativesMatch(ft, core::kLeft, t);
}

TEST(FootTrajectoryTest, SwingUnderWayStartsFromTheMeasuredSole) {
  const core::ContactPlan plan = test::MakeWalkPlan(4, 0.2, 0.2, 0.75, 0.6, 0.5, 0.08);
  std::array<Vec3, core::kMaxContacts> f = Footholds(plan);
  f[2] = Vec3(0.28, 0.1, 0.0);
  SrbdState s0 = test::StandingState(plan, test::DeterministicConfig(), 0.7);
  s0.p_foot[0] = Vec3(0.05, 0.1, 0.06);  // mid-swing, off the nominal path
  s0.pd_foot[0] = Vec3(0.5, 0.02, 0.3);
  FootTrajectory ft;
  ft.Setup(&plan, s0, f);
  const FootState start = ft.Eval(core::kLeft, 0.7);
  EXPECT_LT((start.p - s0.p_foot[0]).norm(), 1e-12);
  EXPECT_LT((start.pd - s0.pd_foot[0]).norm(), 1e-12);
  const FootState land = ft.Eval(core::kLeft, 1.1 - 1e-9);
  EXPECT_LT((land.p - f[2]).norm(), 1e-6);
  EXPECT_LT(land.pd.head<2>().norm(), 1e-5);
  for (double t : {0.72, 0.85, 1.0, 1.09}) ExpectDerivativesMatch(ft, core::kLeft, t);
  // The right foot stands on R0 until 1.25, then swings to R1.
  EXPECT_TRUE(ft.Eval(core::kRight, 1.0).stance);
  EXPECT_FALSE(ft.Eval(core::kRight, 1.5).stance);
}

}  // namespace
}  // namespace strider::mpc
