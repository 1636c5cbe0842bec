// SPDX-License-Identifier: MIT
// Swing references: EvalSwing's end conditions, and SwingPathXY: equal to EvalSwing's x-y blend when not
// retargeted, continuous in position/velocity/acceleration through a retarget, landing on the new target at rest.
#include "control/wbc/swing_trajectory.hpp"

#include <gtest/gtest.h>

namespace strider::wbc {
namespace {

using Vec2 = Eigen::Vector2d;

TEST(SwingTrajectoryTest, EvalSwingStartsAndEndsAtRestOnTheEndPoints) {
  const core::Vec3 p0(0.0, 0.1, 0.0), p1(0.4, 0.15, 0.02);
  const SwingPoint a = EvalSwing(p0, p1, 1.0, 1.6, 0.08, 0.005, 1.0);
  const SwingPoint b = EvalSwing(p0, p1, 1.0, 1.6, 0.08, 0.005, 1.6);
  EXPECT_LT((a.p - p0).norm(), 1e-12);
  EXPECT_LT((b.p.head<2>() - p1.head<2>()).norm(), 1e-12);
  EXPECT_NEAR(b.p.z(), p1.z() - 0.005, 1e-12);
  EXPECT_LT(a.v.norm() + b.v.norm(), 1e-12);
  const SwingPoint mid = EvalSwing(p0, p1, 1.0, 1.6, 0.08, 0.005, 1.3);
  EXPECT_NEAR(mid.p.z(), 0.02 + 0.08, 1e-12);  // apex: the higher end + height
}

TEST(SwingTrajectoryTest, PathWithoutRetargetIsTheMinimumJerkBlend) {
  const core::Vec3 p0(0.0, 0.1, 0.0), p1(0.4, 0.15, 0.0);
  SwingPathXY path;
  path.Start(p0.head<2>(), p1.head<2>(), 1.0, 1.6);
  for (double t = 1.0; t <= 1.6 + 1e-12; t += 0.01) {
    const SwingPoint ref = EvalSwing(p0, p1, 1.0, 1.6, 0.08, 0.0, t);
    Vec2 p, v, a;
    path.Eval(t, &p, &v, &a);
    EXPECT_LT((p - ref.p.head<2>()).norm(), 1e-12) << t;
    EXPECT_LT((v - ref.v.head<2>()).norm(), 1e-9) << t;
    EXPECT_LT((a - ref.a.head<2>()).norm(), 1e-7) << t;
  }
}

TEST(SwingTrajectoryTest, RetargetKeepsTheReferenceContinuousAndLandsOnTheNewTarget) {
  SwingPathXY path;
  path.Start(Vec2(0.0, 0.1), Vec2(0.4, 0.3), 0.0, 0.6);
  const double tr = 0.45;  // s = 0.75: EvalSwing with the new end point would jump by 0.15 * b(0.75) = 0.134 m
  Vec2 p_before, v_before, a_before;
  path.Eval(tr, &p_before, &v_before, &a_before);
  path.Retarget(Vec2(0.4, 0.15), tr, 0.6);
  Vec2 p_after, v_after, a_after;
  path.Eval(tr, &p_after, &v_after, &a_after);
  EXPECT_LT((p_after - p_before).norm(), 1e-12);
  EXPECT_LT((v_after - v_before).norm(), 1e-12);
  EXPECT_LT((a_after - a_before).norm(), 1e-9);
  Vec2 p, v, a;
  path.Eval(0.6, &p, &v, &a);
  EXPECT_LT((p - Vec2(0.4, 0.15)).norm(), 1e-12);
  EXPECT_LT(v.norm(), 1e-12);
  path.Eval(0.7, &p, &v, &a);  // held after touchdown
  EXPECT_LT((p - Vec2(0.4, 0.15)).norm(), 1e-12);
  // The old way for comparison: the jump this avoids.
  const SwingPoint old_new = EvalSwing(core::Vec3(0.0, 0.1, 0.0), core::Vec3(0.4, 0.15, 0.0), 0.0, 0.6, 0.08, 0.0, tr);
  EXPECT_GT((old_new.p.head<2>() - p_before).norm(), 0.1);
}

TEST(SwingTrajectoryTest, RetargetFromRestAtStartEqualsAFreshStart) {
  SwingPathXY a, b;
  a.Start(Vec2(0.0, 0.0), Vec2(0.3, 0.0), 0.0, 0.6);
  a.Retarget(Vec2(0.3, 0.2), 0.0, 0.6);
  b.Start(Vec2(0.0, 0.0), Vec2(0.3, 0.2), 0.0, 0.6);
  for (double t = 0.0; t <= 0.6; t += 0.05) {
    Vec2 pa, va, aa, pb, vb, ab;
    a.Eval(t, &pa, &va, &aa);
    b.Eval(t, &pb, &vb, &ab);
    EXPECT_LT((pa - pb).norm(), 1e-12) << t;
  }
}

}  // namespace
}  // namespace strider::wbc
