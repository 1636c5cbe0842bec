// SPDX-License-Identifier: MIT
// SwingTracker: a mid-swing retarget is continuous and adds no more x-y acceleration than its bound (a late move is
// cut to what the time left allows, an early one is not), an MPC foothold is used only near the planner's target, and
// it is clamped into the leg's reach of the other foot.
#include "control/locomotion/swing_tracker.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace strider::locomotion {
namespace {

constexpr double kLiftoff = 1.0, kTouchdown = 1.6;  // the left foot's swing
constexpr double kTick = 0.001;

// Left foot: stands at (0, 0.1) until kLiftoff, lands at `target` at kTouchdown. Right foot stands throughout.
core::ContactPlan Plan(const core::Vec3& target) {
  core::ContactPlan plan;
  plan.count = 3;
  plan.contact[0].foot = core::kLeft;
  plan.contact[0].p_WS = core::Vec3(0.0, 0.1, 0.0);
  plan.contact[0].t_touchdown = 0.0;
  plan.contact[0].t_liftoff = kLiftoff;
  plan.contact[1].foot = core::kRight;
  plan.contact[1].p_WS = core::Vec3(0.0, -0.1, 0.0);
  plan.contact[1].t_touchdown = 0.0;
  plan.contact[2].foot = core::kLeft;
  plan.contact[2].p_WS = target;
  plan.contact[2].t_touchdown = kTouchdown;
  return plan;
}

struct SwingRun {
  double max_acc = 0.0;        // largest x-y reference acceleration over the swing [m/s^2]
  double max_jump = 0.0;       // largest change of the x-y reference between ticks [m]
  Eigen::Vector2d landed = Eigen::Vector2d::Zero();  // the x-y reference at touchdown
  SwingStats stats;
};

// Swings the left foot; at t_move the planner's target moves from `a` to `b`.
SwingRun Swing(const SwingConfig& cfg, const core::Vec3& a, const core::Vec3& b, double t_move,
          const core::MpcPlan* mpc = nullptr) {
  SwingTracker tracker;
  tracker.Init(cfg);
  const core::ContactPlan first = Plan(a), second = Plan(b);
  SwingRun run;
  Eigen::Vector2d prev = Eigen::Vector2d(0.0, 0.1);
  core::Vec3 sole(0.0, 0.1, 0.0);
  for (double t = 0.5; t < kTouchdown - 0.5 * kTick; t += kTick) {
    const FootTarget ft = tracker.Update(core::kLeft, t, t < t_move ? first : second, mpc, sole);
    if (ft.stance) continue;
    sole = ft.p;  // the foot follows its reference
    run.max_acc = std::max(run.max_acc, ft.a.head<2>().norm());
    run.max_jump = std::max(run.max_jump, (ft.p.head<2>() - prev).norm());
    prev = ft.p.head<2>();
    run.landed = ft.p.head<2>();
  }
  run.stats = tracker.stats();
  return run;
}

SwingConfig Config(double accel) {
  SwingConfig c;
  c.retarget_accel_mps2 = accel;
  c.mpc_foothold_tolerance_m = 0.0;
  return c;
}

TEST(SwingTrackerTest, WithoutAMoveTheSwingIsTheMinimumJerkPath) {
  const core::Vec3 target(0.3, 0.1, 0.0);
  const SwingRun run = Swing(Config(20.0), target, target, 10.0);
  EXPECT_EQ(run.stats.retargets, 0u);
  EXPECT_LT((run.landed - target.head<2>()).norm(), 1e-3);
  // Minimum jerk over 0.3 m in 0.6 s peaks at (10 / sqrt 3) 0.3 / 0.36 = 4.81 m/s^2.
  EXPECT_NEAR(run.max_acc, 10.0 / std::sqrt(3.0) * 0.3 / 0.36, 0.05);
}

TEST(SwingTrackerTest, AnEarlyMoveIsFollowedInFull) {
  const core::Vec3 a(0.3, 0.1, 0.0), b(0.3, 0.3, 0.0);
  const SwingRun run = Swing(Config(20.0), a, b, kLiftoff + 0.1);  // 0.5 s left: reach 0.87 m
  EXPECT_EQ(run.stats.retargets, 1u);
  EXPECT_EQ(run.stats.retargets_cut, 0u);
  EXPECT_LT((run.landed - b.head<2>()).norm(), 1e-3);
  EXPECT_LT(run.max_jump, 0.01);
}

TEST(SwingTrackerTest, ALateMoveIsCutToTheAccelerationBound) {
  const core::Vec3 a(0.3, 0.1, 0.0), b(0.3, 0.3, 0.0);
  const double left = 0.18;  // s = 0.7, before the freeze at 0.8
  const double reach = 20.0 * left * left * std::sqrt(3.0) / 10.0;  // 0.112 m
  const SwingRun bounded = Swing(Config(20.0), a, b, kTouchdown - left);
  EXPECT_EQ(bounded.stats.retargets, 1u);
  EXPECT_EQ(bounded.stats.retargets_cut, 1u);
  EXPECT_NEAR(bounded.stats.cut_max_m, 0.2 - reach, 2e-3);
  EXPECT_NEAR((bounded.landed - a.head<2>()).norm(), reach, 2e-3);  // toward b, as far as the bound allows
  EXPECT_GT(bounded.landed.y(), a.y() + 0.1);
  // The path's own acceleration (<= 4.81 m/s^2) plus at most the bound.
  EXPECT_LT(bounded.max_acc, 4.82 + 20.0 + 0.5);
  EXPECT_LT(bounded.max_jump, 0.01);
  // Unbounded, the same move lands on b and needs far more acceleration than the bound.
  const SwingRun unbounded = Swing(Config(0.0), a, b, kTouchdown - left);
  EXPECT_EQ(unbounded.stats.retargets_cut, 0u);
  EXPECT_LT((unbounded.landed - b.head<2>()).norm(), 1e-3);
  EXPECT_GT(unbounded.max_acc, 30.0);
}

TEST(SwingTrackerTest, AfterTheFreezeTheTargetHolds) {
  const core::Vec3 a(0.3, 0.1, 0.0), b(0.3, 0.3, 0.0);
  const SwingRun run = Swing(Config(0.0), a, b, kTouchdown - 0.1);  // s = 0.83
  EXPECT_EQ(run.stats.retargets, 0u);
  EXPECT_LT((run.landed - a.head<2>()).norm(), 1e-3);
}

// An MPC plan whose left foot stands at `p` from t0 on (only the feet matter here).
core::MpcPlan MpcWithLeftFoot(const core::Vec3& p) {
  core::MpcPlan plan;
  plan.seq = 1;
  plan.t0 = kLiftoff;
  plan.status = core::Status::kOk;
  for (auto& n : plan.node) {
    n.p_foot[0] = p;
    n.p_foot[1] = core::Vec3(0.0, -0.1, 0.0);
    n.pd_foot[0].setZero();
    n.pd_foot[1].setZero();
  }
  return plan;
}

TEST(SwingTrackerTest, TheMpcFootholdIsUsedOnlyNearThePlannersTarget) {
  const core::Vec3 target(0.3, 0.1, 0.0);
  SwingConfig cfg = Config(20.0);
  cfg.mpc_foothold_tolerance_m = 0.23;
  const core::MpcPlan near = MpcWithLeftFoot(core::Vec3(0.4, 0.2, 0.0));  // 0.14 m away
  const SwingRun with_near = Swing(cfg, target, target, 10.0, &near);
  EXPECT_LT((with_near.landed - Eigen::Vector2d(0.4, 0.2)).norm(), 1e-3);
  EXPECT_EQ(with_near.stats.mpc_footholds_ignored, 0u);
  const core::MpcPlan far = MpcWithLeftFoot(core::Vec3(-0.1, 0.1, 0.0));  // 0.4 m away: solved for another target
  const SwingRun with_far = Swing(cfg, target, target, 10.0, &far);
  EXPECT_LT((with_far.landed - target.head<2>()).norm(), 1e-3);
  EXPECT_GT(with_far.stats.mpc_footholds_ignored, 500u);  // every swing tick
  cfg.mpc_foothold_tolerance_m = 0.0;  // no check: the MPC's foothold wins
  const SwingRun unchecked = Swing(cfg, target, target, 10.0, &far);
  EXPECT_LT((unchecked.landed - Eigen::Vector2d(-0.1, 0.1)).norm(), 1e-3);
}

TEST(SwingTrackerTest, TheMpcFootholdIsClampedIntoTheLegsReach) {
  // The right foot stands at (0, -0.1), heading 0: the left foot may land 0.14-0.45 m to its left, -0.25..0.40 m
  // along it (DRACO3's reach).
  const core::Vec3 target(0.3, 0.1, 0.0);
  SwingConfig cfg = Config(0.0);
  cfg.clamp_to_reach = true;
  cfg.reach = footstep::StepReach{-0.25, 0.40, 0.14, 0.45, 0.6};
  struct Case {
    core::Vec3 mpc;
    Eigen::Vector2d landed;
  };
  const Case cases[] = {
      {core::Vec3(0.35, 0.2, 0.0), Eigen::Vector2d(0.35, 0.2)},     // inside: used as it is
      {core::Vec3(0.1, -0.15, 0.0), Eigen::Vector2d(0.1, 0.04)},    // across the right foot: the narrowest stance
      {core::Vec3(0.6, 0.5, 0.0), Eigen::Vector2d(0.40, 0.35)},     // too far forward and out: the corner
      {core::Vec3(-0.4, 0.1, 0.0), Eigen::Vector2d(-0.25, 0.1)},    // too far back
  };
  for (const Case& c : cases) {
    const core::MpcPlan mpc = MpcWithLeftFoot(c.mpc);
    const SwingRun run = Swing(cfg, target, target, 10.0, &mpc);
    EXPECT_LT((run.landed - c.landed).norm(), 1e-3) << c.mpc.transpose();
    const bool inside = (c.mpc.head<2>() - c.landed).norm() < 1e-9;
    EXPECT_EQ(run.stats.mpc_footholds_clamped == 0u, inside) << c.mpc.transpose();
    EXPECT_NEAR(run.stats.clamp_max_m, (c.mpc.head<2>() - c.landed).norm(), 1e-9) << c.mpc.transpose();
  }
  // Off: the MPC's foothold as it is, across the other foot (counted, 0.19 m outside).
  cfg.clamp_to_reach = false;
  const core::MpcPlan across = MpcWithLeftFoot(core::Vec3(0.1, -0.15, 0.0));
  const SwingRun off = Swing(cfg, target, target, 10.0, &across);
  EXPECT_LT((off.landed - Eigen::Vector2d(0.1, -0.15)).norm(), 1e-3);
  EXPECT_GT(off.stats.mpc_footholds_clamped, 500u);
  EXPECT_NEAR(off.stats.clamp_max_m, 0.19, 1e-9);
}

TEST(SwingTracker, WasStanceIsFalseUntilTheLandingTickIsTracked) {
  // The controller keeps a contact landing at this tick (not yet committed) at its planned position: it asks
  // was_stance before the tick's Update.
  SwingTracker tracker;
  tracker.Init(SwingConfig{});
  const core::ContactPlan plan = Plan(core::Vec3(0.3, 0.1, 0.0));
  const core::Vec3 sole(0.0, 0.1, 0.0);
  EXPECT_TRUE(tracker.was_stance(core::kLeft));  // before any Update: standing
  EXPECT_TRUE(tracker.Update(core::kLeft, 0.5, plan, nullptr, sole).stance);
  EXPECT_TRUE(tracker.was_stance(core::kLeft));
  EXPECT_FALSE(tracker.Update(core::kLeft, 1.2, plan, nullptr, sole).stance);
  EXPECT_FALSE(tracker.was_stance(core::kLeft));  // swinging; at the landing tick, before its Update, still false
  const FootTarget landed = tracker.Update(core::kLeft, kTouchdown, plan, nullptr, sole);
  EXPECT_TRUE(landed.touched_down);
  EXPECT_TRUE(tracker.was_stance(core::kLeft));
  EXPECT_TRUE(tracker.was_stance(core::kRight));  // never updated: standing
}

}  // namespace
}  // namespace strider::locomotion
