// SPDX-License-Identifier: MIT
// Goal-directed contact sequences: every footstep inside the leg's reach of the one before it, the walk ends with
// both feet beside the goal pose, the heading turns toward far goals (behind included), timing and capacity.
#include "control/footstep/goal_gait.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace strider::footstep {
namespace {

using core::Vec3;

core::Contact Stance(std::uint8_t foot, double x, double y, double yaw) {
  core::Contact c;
  c.foot = foot;
  c.p_WS = Vec3(x, y, 0.0);
  c.yaw = yaw;
  c.t_touchdown = -std::numeric_limits<double>::infinity();
  return c;
}

// Walks to `goal` by regenerating at every touchdown, as the controller does, with the landed footholds exactly
// at the plan (no disturbance). Returns the number of footsteps taken; -1 when it never completes.
struct Walked {
  int steps = 0;
  bool complete = false;
  double max_violation = 0.0;
  int heading_reversals = 0;
  core::Contact last[2];
};

Walked WalkTo(const GoalGaitParams& p, const Vec3& goal, double x0 = 0.0, double y0 = 0.0, double yaw0 = 0.0,
              int max_steps = 400) {
  const double c = std::cos(yaw0), s = std::sin(yaw0);
  core::Contact l = Stance(core::kLeft, x0 - s * 0.1, y0 + c * 0.1, yaw0);
  core::Contact r = Stance(core::kRight, x0 + s * 0.1, y0 - c * 0.1, yaw0);
  const std::uint8_t first = FirstSwingFoot(l, r, goal);
  core::Contact next = first == core::kLeft ? l : r, other = first == core::kLeft ? r : l;
  double t0 = 1.0;
  Walked w;
  core::ContactPlan plan;
  while (w.steps < max_steps) {
    GoalPlanInfo info;
    EXPECT_EQ(GoalPlan(p, next, other, t0, goal, &plan, &info), core::Status::kOk);
    for (int j = 2; j < plan.count; ++j) {
      const auto& a = plan.contact[static_cast<std::size_t>(j - 1)];
      const auto& b = plan.contact[static_cast<std::size_t>(j)];
      w.max_violation = std::max(w.max_violation, ReachViolation(p.reach, a, b));
      EXPECT_NE(a.foot, b.foot) << "feet alternate";
      EXPECT_GT(b.t_touchdown, a.t_touchdown);
      EXPECT_LT(b.t_touchdown, a.t_liftoff) << "a stance foot lifts only after the other lands";
    }
    if (info.steps == 0) {
      w.complete = info.complete;
      w.last[0] = plan.contact[0];
      w.last[1] = plan.contact[1];
      return w;
    }
    // Take one step: the first footstep lands; regenerate from the new stance at its touchdown.
    const core::Contact landed = plan.contact[2];
    EXPECT_NEAR(landed.t_touchdown, t0 + p.step_time_s, 1e-12);
    EXPECT_NEAR(plan.contact[0].t_liftoff, t0 + p.double_stance_s, 1e-12);
    next = other;
    other = landed;
    t0 = landed.t_touchdown;
    ++w.steps;
  }
  return w;
}

// Both soles beside the goal pose, each within the arrival tolerance of its place (exact up to rounding when the
// tolerance is ~0).
void ExpectAtGoal(const GoalGaitParams& p, const Walked& w, const Vec3& goal) {
  ASSERT_TRUE(w.complete);
  const double tm = p.arrive_tolerance_m + 1e-6, tr = p.arrive_tolerance_rad + 1e-6;
  const Vec3 mid = 0.5 * (w.last[0].p_WS + w.last[1].p_WS);
  EXPECT_NEAR(mid.x(), goal.x(), tm);
  EXPECT_NEAR(mid.y(), goal.y(), tm);
  EXPECT_NEAR(WrapAngle(w.last[0].yaw - goal.z()), 0.0, tr);
  EXPECT_NEAR(WrapAngle(w.last[1].yaw - goal.z()), 0.0, tr);
  EXPECT_NEAR((w.last[0].p_WS - w.last[1].p_WS).head<2>().norm(), p.step_width_m, 2.0 * tm);
}

GoalGaitParams Exact() {
  GoalGaitParams p;
  p.arrive_tolerance_m = 1e-9;
  p.arrive_tolerance_rad = 1e-9;
  return p;
}

TEST(GoalGait, DefaultsAreValidAndBadParamsAreRefused) {
  GoalGaitParams p;
  EXPECT_EQ(ValidateGoalGait(p), core::Status::kOk);
  GoalGaitParams q = p;
  q.max_forward_m = 0.5;  // beyond reach.x_max_m
  EXPECT_EQ(ValidateGoalGait(q), core::Status::kInvalidInput);
  q = p;
  q.step_time_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ValidateGoalGait(q), core::Status::kInvalidInput);
  q = p;
  q.double_stance_s = q.step_time_s;
  EXPECT_EQ(ValidateGoalGait(q), core::Status::kInvalidInput);
  core::ContactPlan plan;
  GoalPlanInfo info;
  const core::Contact l = Stance(core::kLeft, 0, 0.1, 0), r = Stance(core::kRight, 0, -0.1, 0);
  EXPECT_EQ(GoalPlan(p, l, l, 0.0, Vec3(1, 0, 0), &plan, &info), core::Status::kInvalidInput) << "same foot twice";
  EXPECT_EQ(GoalPlan(p, l, r, 0.0, Vec3(1, std::nan(""), 0), &plan, &info), core::Status::kInvalidInput);
}

TEST(GoalGait, StraightAheadMatchesTheNominalStepLength) {
  const GoalGaitParams p = Exact();
  const Vec3 goal(2.0, 0.0, 0.0);
  const Walked w = WalkTo(p, goal);
  ExpectAtGoal(p, w, goal);
  EXPECT_EQ(w.max_violation, 0.0);
  // 2 m at 0.2 m of midline per step, plus the closing step of the other foot.
  EXPECT_EQ(w.steps, 11);
}

GoalGaitParams SteppingOut() {
  GoalGaitParams p;
  p.max_sideways_out_m = 0.12;  // the widest the reach allows at the default step width
  return p;
}

TEST(GoalGait, GoalsInEveryDirectionUpTo4mAreReachedInsideTheReach) {
  for (const GoalGaitParams& p : {Exact(), GoalGaitParams{}, SteppingOut()})
  for (int k = 0; k < 16; ++k) {
    const double bearing = 2.0 * M_PI * k / 16.0;
    for (double dist : {0.3, 1.5, 4.0}) {
      for (double yaw : {0.0, 1.5, -2.5}) {
        const Vec3 goal(dist * std::cos(bearing), dist * std::sin(bearing), yaw);
        SCOPED_TRACE(testing::Message() << "goal " << goal.transpose());
        const Walked w = WalkTo(p, goal);
        ExpectAtGoal(p, w, goal);
        EXPECT_LE(w.max_violation, 1e-9);
        // Never much longer than facing the goal all the way: turn + walk + turn, in steps, plus slack.
        const double bound = (M_PI / p.max_turn_rad) * 2.0 + dist / p.max_forward_m + 4.0;
        EXPECT_LE(w.steps, bound);
      }
    }
  }
}

TEST(GoalGait, SteppingOutSidewaysWidensTheStanceAndSavesSteps) {
  // A goal 0.45 m to the left (omnidirectional range): the left foot may step out by max_sideways_out_m, the right
  // one follows by at most max_sideways_m; every stance stays inside [y_min, y_max] and fewer steps are needed.
  GoalGaitParams narrow = Exact();
  GoalGaitParams wide = Exact();
  wide.max_sideways_out_m = 0.12;
  ASSERT_EQ(ValidateGoalGait(wide), core::Status::kOk);
  GoalGaitParams too_wide = wide;
  too_wide.max_sideways_out_m = wide.reach.y_max_m - wide.step_width_m + 0.01;  // the stance would pass y_max
  EXPECT_EQ(ValidateGoalGait(too_wide), core::Status::kInvalidInput);
  for (double side : {1.0, -1.0}) {
    const Vec3 goal(0.0, side * 0.45, 0.0);
    SCOPED_TRACE(testing::Message() << "goal " << goal.transpose());
    const Walked a = WalkTo(narrow, goal), b = WalkTo(wide, goal);
    ExpectAtGoal(narrow, a, goal);
    ExpectAtGoal(wide, b, goal);
    EXPECT_LE(b.max_violation, 1e-9);
    EXPECT_LE(b.steps, a.steps - 2) << "0.45 m at 0.06 + 0.12 per two steps against 0.06 + 0.06";
    // The widest stance of the first plan: a step out beyond the narrow gait's step width + max_sideways_m.
    core::Contact l = Stance(core::kLeft, 0, 0.1, 0), r = Stance(core::kRight, 0, -0.1, 0);
    const std::uint8_t first = FirstSwingFoot(l, r, goal);
    EXPECT_EQ(first, side > 0.0 ? core::kLeft : core::kRight) << "the foot on the goal's side steps out first";
    core::ContactPlan plan;
    GoalPlanInfo info;
    ASSERT_EQ(GoalPlan(wide, first == core::kLeft ? l : r, first == core::kLeft ? r : l, 0.0, goal, &plan, &info),
              core::Status::kOk);
    double widest = 0.0;
    for (int j = 2; j < plan.count; ++j)
      widest = std::max(widest, (plan.contact[static_cast<std::size_t>(j)].p_WS -
                                 plan.contact[static_cast<std::size_t>(j - 1)].p_WS).head<2>().norm());
    EXPECT_GT(widest, narrow.step_width_m + narrow.max_sideways_m + 0.03);
    EXPECT_LE(widest, wide.reach.y_max_m + 1e-9);
  }
}

TEST(GoalGait, AFarGoalBehindTurnsInsteadOfWalkingBackwards) {
  GoalGaitParams p;
  const Vec3 goal(-4.0, 0.0, M_PI);
  core::Contact l = Stance(core::kLeft, 0, 0.1, 0), r = Stance(core::kRight, 0, -0.1, 0);
  core::ContactPlan plan;
  GoalPlanInfo info;
  ASSERT_EQ(GoalPlan(p, l, r, 0.0, goal, &plan, &info), core::Status::kOk);
  // Some footstep in the first plan faces backwards (|yaw| near pi): the robot turned, it did not back up 4 m.
  double max_yaw = 0.0;
  for (int j = 2; j < plan.count; ++j) max_yaw = std::max(max_yaw, std::fabs(plan.contact[static_cast<std::size_t>(j)].yaw));
  EXPECT_GT(max_yaw, 3.0);
  const Walked w = WalkTo(p, goal);
  ExpectAtGoal(p, w, goal);
  EXPECT_LT(w.steps, 4.0 / p.max_backward_m);  // backing up would take 40 steps
}

TEST(GoalGait, ADisplacedStanceIsPulledIntoTheReach) {
  GoalGaitParams p;
  // After a detour the stance is wide and skewed: the first footstep must still be inside the reach.
  const core::Contact l = Stance(core::kLeft, 0.25, 0.45, 0.0), r = Stance(core::kRight, 0.0, -0.1, 0.0);
  core::ContactPlan plan;
  GoalPlanInfo info;
  ASSERT_EQ(GoalPlan(p, r, l, 0.0, Vec3(3.0, 0.0, 0.0), &plan, &info), core::Status::kOk);
  for (int j = 2; j < plan.count; ++j)
    EXPECT_LE(ReachViolation(p.reach, plan.contact[static_cast<std::size_t>(j - 1)],
                             plan.contact[static_cast<std::size_t>(j)]), 1e-9) << j;
  EXPECT_GT(info.clamped, 0);
}

TEST(GoalGait, CapacityLimitsTheWindowAndTheWalkStillCompletes) {
  GoalGaitParams p;
  const Vec3 goal(8.0, 0.0, 0.0);  // 40 steps: more than a plan holds
  core::Contact l = Stance(core::kLeft, 0, 0.1, 0), r = Stance(core::kRight, 0, -0.1, 0);
  core::ContactPlan plan;
  GoalPlanInfo info;
  ASSERT_EQ(GoalPlan(p, l, r, 0.0, goal, &plan, &info), core::Status::kOk);
  EXPECT_EQ(plan.count, core::kMaxContacts);
  EXPECT_FALSE(info.complete);
  EXPECT_EQ(plan.contact[static_cast<std::size_t>(plan.count - 1)].t_liftoff, std::numeric_limits<double>::infinity());
  ExpectAtGoal(p, WalkTo(p, goal), goal);
}

TEST(GoalGait, AtTheGoalNoStepIsPlanned) {
  GoalGaitParams p;
  core::Contact l = Stance(core::kLeft, 1.0, 0.1, 0), r = Stance(core::kRight, 1.0, -0.1, 0);
  core::ContactPlan plan;
  GoalPlanInfo info;
  ASSERT_EQ(GoalPlan(p, l, r, 0.0, Vec3(1.0, 0.0, 0.0), &plan, &info), core::Status::kOk);
  EXPECT_EQ(info.steps, 0);
  EXPECT_TRUE(info.complete);
  EXPECT_EQ(plan.count, 2);
  EXPECT_EQ(plan.contact[0].t_liftoff, std::numeric_limits<double>::infinity());
}

// Waiting: every footstep lands where its foot stands, the feet alternate, and the timing is GoalPlan's (each
// stance foot lifts one double stance after the step starts, after the other foot has landed).
TEST(GoalGait, StepInPlaceKeepsEveryFootWhereItStands) {
  GoalGaitParams p;
  const core::Contact r = Stance(core::kRight, 1.0, -0.12, 0.3), l = Stance(core::kLeft, 1.05, 0.09, 0.25);
  core::ContactPlan plan;
  const double t0 = 4.0;
  ASSERT_EQ(StepInPlacePlan(p, r, l, t0, 4, &plan), core::Status::kOk);
  ASSERT_EQ(plan.count, 6);
  for (int j = 2; j < plan.count; ++j) {
    const core::Contact& c = plan.contact[static_cast<std::size_t>(j)];
    const core::Contact& same = c.foot == core::kRight ? r : l;
    EXPECT_NE(c.foot, plan.contact[static_cast<std::size_t>(j - 1)].foot);
    EXPECT_DOUBLE_EQ(c.p_WS.x(), same.p_WS.x());
    EXPECT_DOUBLE_EQ(c.p_WS.y(), same.p_WS.y());
    EXPECT_DOUBLE_EQ(c.yaw, same.yaw);
    EXPECT_NEAR(c.t_touchdown, t0 + (j - 1) * p.step_time_s, 1e-12);
    EXPECT_LT(c.t_touchdown, plan.contact[static_cast<std::size_t>(j - 1)].t_liftoff + p.step_time_s);
  }
  EXPECT_EQ(plan.contact[0].foot, core::kRight);
  EXPECT_NEAR(plan.contact[0].t_liftoff, t0 + p.double_stance_s, 1e-12);
  EXPECT_NEAR(plan.contact[1].t_liftoff, t0 + p.step_time_s + p.double_stance_s, 1e-12);
  EXPECT_EQ(plan.contact[4].t_liftoff, std::numeric_limits<double>::infinity());
  EXPECT_EQ(plan.contact[5].t_liftoff, std::numeric_limits<double>::infinity());
  EXPECT_EQ(StepInPlacePlan(p, r, l, t0, 1, &plan), core::Status::kInvalidInput);
  EXPECT_EQ(StepInPlacePlan(p, r, r, t0, 4, &plan), core::Status::kInvalidInput);
  EXPECT_EQ(StepInPlacePlan(p, r, l, NAN, 4, &plan), core::Status::kInvalidInput);
  EXPECT_EQ(StepInPlacePlan(p, r, l, t0, core::kMaxContacts - 1, &plan), core::Status::kInvalidInput);
}

// Retreating: the feet alternate, no footstep goes forward of where its foot stands, each moves back by at most one
// reach step (reach.x_min_m) more than the last, and every footstep that moves is inside the reach of the contact
// before it; the plan ends (nearly) `back` from the stance when the steps suffice; the timing is StepInPlacePlan's.
TEST(GoalGait, RetreatPlanStepsBackWithinTheReach) {
  GoalGaitParams p;
  p.step_time_s = 0.525;
  // Staggered as in a walk: the right foot (swinging first) 0.19 m behind the left, outside the reach (0.15 m).
  const core::Contact r = Stance(core::kRight, 0.76, -0.10, 0.0), l = Stance(core::kLeft, 0.95, 0.12, 0.0);
  const Eigen::Vector2d back(-0.5, 0.0);
  core::ContactPlan plan;
  const double t0 = 4.875;
  ASSERT_EQ(RetreatPlan(p, p.reach, r, l, t0, back, 6, &plan), core::Status::kOk);
  ASSERT_EQ(plan.count, 8);
  double prev_x[2] = {r.p_WS.x(), l.p_WS.x()};
  for (int j = 2; j < plan.count; ++j) {
    const core::Contact& c = plan.contact[static_cast<std::size_t>(j)];
    const core::Contact& before = plan.contact[static_cast<std::size_t>(j - 1)];
    EXPECT_NE(c.foot, before.foot);
    double& px = prev_x[c.foot == core::kRight ? 0 : 1];
    EXPECT_LE(c.p_WS.x(), px + 1e-12) << "footstep " << j << " never forward";
    if (c.p_WS.x() < px - 1e-12) {
      EXPECT_LE(ReachViolation(p.reach, before, c), 1e-9) << "footstep " << j;
    }
    px = c.p_WS.x();
    EXPECT_DOUBLE_EQ(c.yaw, 0.0);
    EXPECT_NEAR(c.t_touchdown, t0 + (j - 1) * p.step_time_s, 1e-12);
  }
  // The first step would be clamped forward (0.15 m behind the left foot is ahead of where the right one stands):
  // it is a step in place. Then 0.15 m a step: the left foot ends the whole 0.5 m back, the right one within reach
  // of it (0.15 m behind), 0.46 m back.
  EXPECT_EQ(plan.contact[2].p_WS, r.p_WS);
  EXPECT_NEAR(plan.contact[7].p_WS.x(), l.p_WS.x() - 0.5, 1e-9);
  EXPECT_NEAR(plan.contact[6].p_WS.x(), plan.contact[7].p_WS.x() + p.reach.x_min_m, 1e-9);
  // No retreat: steps in place.
  core::ContactPlan in_place;
  ASSERT_EQ(RetreatPlan(p, p.reach, r, l, t0, Eigen::Vector2d::Zero(), 4, &plan), core::Status::kOk);
  ASSERT_EQ(StepInPlacePlan(p, r, l, t0, 4, &in_place), core::Status::kOk);
  for (int j = 0; j < plan.count; ++j)
    EXPECT_EQ(plan.contact[static_cast<std::size_t>(j)].p_WS, in_place.contact[static_cast<std::size_t>(j)].p_WS);
  EXPECT_EQ(RetreatPlan(p, p.reach, r, l, t0, Eigen::Vector2d(NAN, 0.0), 4, &plan), core::Status::kInvalidInput);
  EXPECT_EQ(RetreatPlan(p, p.reach, r, r, t0, back, 4, &plan), core::Status::kInvalidInput);
  StepReach bad = p.reach;
  bad.x_min_m = 0.0;
  EXPECT_EQ(RetreatPlan(p, bad, r, l, t0, back, 4, &plan), core::Status::kInvalidInput);
}

TEST(GoalGait, FirstSwingFootIsOnTheSideOfTheTurn) {
  const core::Contact l = Stance(core::kLeft, 0, 0.1, 0), r = Stance(core::kRight, 0, -0.1, 0);
  EXPECT_EQ(FirstSwingFoot(l, r, Vec3(2, 0, 0)), core::kLeft);
  EXPECT_EQ(FirstSwingFoot(l, r, Vec3(2, -1.5, 0)), core::kRight);
  EXPECT_EQ(FirstSwingFoot(l, r, Vec3(0, 0, -1.0)), core::kRight);
  EXPECT_EQ(FirstSwingFoot(l, r, Vec3(0, 0.3, 0)), core::kLeft);
}

}  // namespace
}  // namespace strider::footstep
