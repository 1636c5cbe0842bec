// SPDX-License-Identifier: MIT
// InterpolatePlan meets the node values, is consistent with the MPC's model between nodes, clamps, never allocates;
// ShiftPlan re-samples a plan on a later grid.
#include "control/mpc/plan_interpolation.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "firmware/alloc_counter/alloc_counter.hpp"

namespace strider::mpc {
namespace {

using core::MpcPlan;
using core::Status;
using core::Vec3;

// A dynamically consistent plan: piecewise-constant CoM accelerations, feet on cubic paths, rotation about z.
MpcPlan MakePlan() {
  MpcPlan p;
  p.seq = 7;
  p.t0 = 2.0;
  p.dt = 0.075;
  Vec3 r(0.1, 0.0, 0.7), v(0.3, 0.0, 0.0);
  for (int k = 0; k < core::kMpcNodes; ++k) {
    core::MpcNode& n = p.node[static_cast<std::size_t>(k)];
    const Vec3 a(std::sin(0.3 * k), 0.2 * std::cos(0.5 * k), 0.1);
    n.r = r;
    n.rd = v;
    n.rdd = a;
    r += v * p.dt + 0.5 * a * p.dt * p.dt;
    v += a * p.dt;
    const double yaw = 0.1 * k;
    n.quat = Eigen::Vector4d(0, 0, std::sin(0.5 * yaw), std::cos(0.5 * yaw));
    n.w = Vec3(0, 0, 0.1 / p.dt);
    const double t = k * p.dt;
    n.p_foot[0] = Vec3(t * t * t, 0.1, 0.02 * t);
    n.pd_foot[0] = Vec3(3 * t * t, 0.0, 0.02);
    n.p_foot[1] = Vec3(0.3, -0.1, 0.0);
    for (int j = 0; j < 2; ++j) {
      n.force[0][static_cast<std::size_t>(j)] = Vec3(0, 0, 10.0 * k + j);
      n.force[1][static_cast<std::size_t>(j)] = Vec3(1, 0, 100.0);
    }
    n.stance = {k % 3 != 0, true};
  }
  return p;
}

TEST(PlanInterpolationTest, MeetsTheNodesAndTheModelBetweenThem) {
  const MpcPlan plan = MakePlan();
  PlanSample s;
  for (int k = 0; k < core::kMpcIntervals; ++k) {
    const core::MpcNode& n = plan.node[static_cast<std::size_t>(k)];
    ASSERT_EQ(InterpolatePlan(plan, plan.t0 + k * plan.dt, ForceInterpolation::kZeroOrderHold, &s), Status::kOk);
    EXPECT_LT((s.r - n.r).norm(), 1e-12);
    EXPECT_LT((s.rd - n.rd).norm(), 1e-12);
    EXPECT_LT((s.p_foot[0] - n.p_foot[0]).norm(), 1e-12);
    EXPECT_LT((s.quat_WB - n.quat).norm(), 1e-12);
    EXPECT_EQ(s.stance, n.stance);
    // Just before the next node: continuous with it.
    const core::MpcNode& m = plan.node[static_cast<std::size_t>(k + 1)];
    ASSERT_EQ(InterpolatePlan(plan, plan.t0 + (k + 1) * plan.dt - 1e-9, ForceInterpolation::kZeroOrderHold, &s),
              Status::kOk);
    EXPECT_LT((s.r - m.r).norm(), 1e-8);
    EXPECT_LT((s.rd - m.rd).norm(), 1e-7);
    EXPECT_LT((s.p_foot[0] - m.p_foot[0]).norm(), 1e-8);
    EXPECT_LT((s.pd_foot[0] - m.pd_foot[0]).norm(), 1e-7);
  }
  // Mid-interval: CoM by the constant-acceleration model, feet exact for a cubic, forces held or linear.
  const int k = 7;
  const double tau = 0.3 * plan.dt;
  const core::MpcNode& n = plan.node[k];
  ASSERT_EQ(InterpolatePlan(plan, plan.t0 + k * plan.dt + tau, ForceInterpolation::kZeroOrderHold, &s), Status::kOk);
  EXPECT_LT((s.r - (n.r + n.rd * tau + 0.5 * n.rdd * tau * tau)).norm(), 1e-12);
  EXPECT_LT((s.rdd - n.rdd).norm(), 1e-12);
  const double t = k * plan.dt + tau;
  EXPECT_NEAR(s.p_foot[0].x(), t * t * t, 1e-12);
  EXPECT_NEAR(s.pd_foot[0].x(), 3 * t * t, 1e-11);
  EXPECT_NEAR(s.pdd_foot[0].x(), 6 * t, 1e-9);
  EXPECT_NEAR(s.force[0][1].z(), 10.0 * k + 1, 1e-12);
  const double yaw = 0.1 * (k + 0.3);
  EXPECT_NEAR(s.quat_WB[2], std::sin(0.5 * yaw), 1e-12);
  ASSERT_EQ(InterpolatePlan(plan, plan.t0 + k * plan.dt + tau, ForceInterpolation::kLinear, &s), Status::kOk);
  EXPECT_NEAR(s.force[0][1].z(), 10.0 * (k + 0.3) + 1, 1e-12);
}

TEST(PlanInterpolationTest, ClampsToTheHorizonAndRejectsBadInput) {
  const MpcPlan plan = MakePlan();
  PlanSample s;
  ASSERT_EQ(InterpolatePlan(plan, plan.t0 - 1.0, ForceInterpolation::kZeroOrderHold, &s), Status::kOk);
  EXPECT_LT((s.r - plan.node[0].r).norm(), 1e-12);
  ASSERT_EQ(InterpolatePlan(plan, plan.t0 + 100.0, ForceInterpolation::kZeroOrderHold, &s), Status::kOk);
  EXPECT_LT((s.r - plan.node[core::kMpcIntervals].r).norm(), 1e-9);
  PlanSample untouched;
  untouched.t = -5.0;
  EXPECT_EQ(InterpolatePlan(plan, std::numeric_limits<double>::quiet_NaN(), ForceInterpolation::kLinear, &untouched),
            Status::kInvalidInput);
  MpcPlan none;
  EXPECT_EQ(InterpolatePlan(none, 0.0, ForceInterpolation::kLinear, &untouched), Status::kInvalidInput);
  EXPECT_EQ(untouched.t, -5.0);
}

TEST(PlanInterpolationTest, NeverAllocates) {
  const MpcPlan plan = MakePlan();
  PlanSample s;
  double acc = 0.0;
  firmware::ScopedAllocCount count;
  for (int i = 0; i < 10000; ++i) {
    (void)InterpolatePlan(plan, plan.t0 + 1e-4 * i, ForceInterpolation::kLinear, &s);
    acc += s.r.x();
  }
  EXPECT_EQ(count.Stop(), 0u);
  EXPECT_TRUE(std::isfinite(acc));
}

TEST(PlanInterpolationTest, ShiftPlanResamplesOnTheNewGrid) {
  const MpcPlan plan = MakePlan();
  MpcPlan shifted;
  ShiftPlan(plan, plan.t0 + 2 * plan.dt, &shifted);  // whole nodes: an exact shift
  EXPECT_EQ(shifted.seq, plan.seq);
  EXPECT_DOUBLE_EQ(shifted.t0, plan.t0 + 2 * plan.dt);
  for (int k = 0; k + 2 < core::kMpcNodes; ++k) {
    EXPECT_LT((shifted.node[static_cast<std::size_t>(k)].r - plan.node[static_cast<std::size_t>(k + 2)].r).norm(),
              1e-9);
    if (k + 2 < core::kMpcIntervals) {
      EXPECT_EQ(shifted.node[static_cast<std::size_t>(k)].force[0][0],
                plan.node[static_cast<std::size_t>(k + 2)].force[0][0]);
      EXPECT_EQ(shifted.node[static_cast<std::size_t>(k)].stance, plan.node[static_cast<std::size_t>(k + 2)].stance);
    }
  }
  // Past the end it holds the last node.
  EXPECT_LT((shifted.node[core::kMpcIntervals].r - plan.node[core::kMpcIntervals].r).norm(), 1e-9);
  MpcPlan same = plan;
  ShiftPlan(same, plan.t0 + 0.5 * plan.dt, &same);  // aliasing is allowed
  PlanSample a;
  ASSERT_EQ(InterpolatePlan(plan, plan.t0 + 0.5 * plan.dt, ForceInterpolation::kZeroOrderHold, &a), Status::kOk);
  EXPECT_LT((same.node[0].r - a.r).norm(), 1e-12);
}

}  // namespace
}  // namespace strider::mpc
