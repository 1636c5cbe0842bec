// SPDX-License-Identifier: MIT
// Capture-point step adjustment: no change inside the deadband, the first adjustable foothold takes the DCM error
// grown to its touchdown, every moved foothold stays inside the recovery reach (no leg crossing), what one step
// cannot take goes to the next, and the linear-inverted-pendulum prediction matches a numerical integration. Step
// timing: an error the reach cannot take brings the touchdowns earlier by whole MPC nodes, within the swing and
// double-stance bounds, leaving less error; an error the footholds absorb leaves the timing alone. DCM viability:
// a walking DCM moves nothing; one falling behind pulls the next foothold back until its best-case DCM (checked
// against a numerical integration of the pendulum) is on the box edge, within the reach; a double stance counts both
// soles; a swing about to land, the option off and bad input move nothing. Step timing for viability: a walking DCM
// changes nothing; a push the reach cannot take brings every later event earlier by whole nodes, within the swing
// bounds, and the DCM (integrated numerically) meets the earlier foothold nearer; a DCM beyond the inner side, the
// bounds and bad input change nothing.
#include "control/footstep/capture_step.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "control/footstep/nominal_plan.hpp"

namespace strider::footstep {
namespace {

core::ContactPlan Walk() {
  NominalParams n;
  n.steps = 10;
  n.start_s = 1.0;
  core::ContactPlan plan;
  EXPECT_EQ(GenerateNominalPlan(n, &plan), core::Status::kOk);
  return plan;
}

TEST(CaptureStep, InsideTheDeadbandNothingMoves) {
  core::ContactPlan plan = Walk();
  const core::ContactPlan before = plan;
  CaptureParams p;
  const CaptureResult r = AdjustForCapture(p, 2.0, Eigen::Vector2d(0.02, -0.02), &plan);
  EXPECT_EQ(r.adjusted, 0);
  EXPECT_EQ(plan.seq, before.seq);
  for (int j = 0; j < plan.count; ++j)
    EXPECT_EQ(plan.contact[static_cast<std::size_t>(j)].p_WS, before.contact[static_cast<std::size_t>(j)].p_WS);
}

TEST(CaptureStep, AForwardErrorMovesTheNextFootholdByThePendulumPrediction) {
  core::ContactPlan plan = Walk();
  const core::ContactPlan before = plan;
  CaptureParams p;
  p.deadband_m = 0.0;
  // t = 2.0: step 2 (contact 3, right) touches down at 2.5 (0.5 s ahead): adjustable.
  const double t = 2.0;
  const Eigen::Vector2d e(0.02, 0.0);
  const CaptureResult r = AdjustForCapture(p, t, e, &plan);
  ASSERT_GE(r.adjusted, 1);
  // The LIP x_dd = omega^2 (x - p) integrated for 0.5 s from a CoM offset e at rest (a DCM error of e).
  double x = e.x(), v = 0.0;
  const double dt = 1e-5;
  for (double s = 0.0; s < 0.5 - 1e-12; s += dt) {
    v += p.omega * p.omega * x * dt;
    x += v * dt;
  }
  const double xi = x + v / p.omega;
  const double moved = plan.contact[3].p_WS.x() - before.contact[3].p_WS.x();
  EXPECT_NEAR(moved, xi, 1e-3 * xi);
  EXPECT_NEAR(r.first_shift.x(), moved, 1e-12);
  EXPECT_GT(plan.seq, before.seq);
  // Contacts already down are never moved.
  for (int j = 0; j < 3; ++j)
    EXPECT_EQ(plan.contact[static_cast<std::size_t>(j)].p_WS, before.contact[static_cast<std::size_t>(j)].p_WS);
}

TEST(CaptureStep, APushTowardTheStanceFootCannotCrossTheLegsAndGoesToTheNextStep) {
  core::ContactPlan plan = Walk();
  const core::ContactPlan before = plan;
  CaptureParams p;
  // t = 2.0: the right foot (contact 3) swings, the left (contact 2) stands. A push to the left: the right foot
  // can move left only until it is y_min right of the left foot; the left step after it takes the rest.
  const CaptureResult r = AdjustForCapture(p, 2.0, Eigen::Vector2d(0.0, 0.11), &plan);
  ASSERT_EQ(r.adjusted, 2);
  for (int j = 3; j < plan.count; ++j)
    EXPECT_LE(ReachViolation(p.reach, plan.contact[static_cast<std::size_t>(j - 1)],
                             plan.contact[static_cast<std::size_t>(j)]), 1e-9) << j;
  const double lat = plan.contact[2].p_WS.y() - plan.contact[3].p_WS.y();
  EXPECT_NEAR(lat, p.reach.y_min_m, 1e-9) << "the right foot stops at the narrowest stance";
  EXPECT_GT(plan.contact[4].p_WS.y() - before.contact[4].p_WS.y(), plan.contact[3].p_WS.y() - before.contact[3].p_WS.y())
      << "the next (left) step moves out further";
}

TEST(CaptureStep, ASwingAboutToLandIsNotMoved) {
  core::ContactPlan plan = Walk();
  const core::ContactPlan before = plan;
  CaptureParams p;
  // Contact 3 touches down at 2.5; at t = 2.45 it is within min_lead_s: contact 4 takes the error.
  const CaptureResult r = AdjustForCapture(p, 2.45, Eigen::Vector2d(0.06, 0.0), &plan);
  ASSERT_GE(r.adjusted, 1);
  EXPECT_EQ(plan.contact[3].p_WS, before.contact[3].p_WS);
  EXPECT_GT(plan.contact[4].p_WS.x(), before.contact[4].p_WS.x());
}

// Every event time of `b` is that of `a`, or `shift` earlier when it lies after `after`.
void ExpectShifted(const core::ContactPlan& a, const core::ContactPlan& b, double after, double shift) {
  ASSERT_EQ(a.count, b.count);
  for (int j = 0; j < a.count; ++j) {
    const core::Contact& x = a.contact[static_cast<std::size_t>(j)];
    const core::Contact& y = b.contact[static_cast<std::size_t>(j)];
    for (auto [u, v] : {std::pair{x.t_touchdown, y.t_touchdown}, std::pair{x.t_liftoff, y.t_liftoff}}) {
      if (!std::isfinite(u)) EXPECT_EQ(u, v) << j;
      else EXPECT_NEAR(v, u > after ? u - shift : u, 1e-12) << j;
    }
  }
}

// At every millisecond one foot at least stands, and every swing and double stance after t meets the bounds.
void ExpectWalkable(const core::ContactPlan& plan, const CaptureParams& p, double t) {
  for (double s = t; s < plan.contact[static_cast<std::size_t>(plan.count - 1)].t_touchdown; s += 1e-3) {
    bool standing = false;
    for (int j = 0; j < plan.count; ++j) {
      const core::Contact& c = plan.contact[static_cast<std::size_t>(j)];
      standing = standing || (c.t_touchdown <= s && s < c.t_liftoff);
    }
    ASSERT_TRUE(standing) << "no foot down at " << s;
  }
  for (int j = 2; j < plan.count; ++j) {
    const core::Contact& c = plan.contact[static_cast<std::size_t>(j)];
    if (c.t_touchdown <= t) continue;
    const core::Contact& prev_same = plan.contact[static_cast<std::size_t>(j - 2)];  // the gait alternates
    EXPECT_GE(c.t_touchdown - prev_same.t_liftoff, p.min_swing_s - 1e-9) << j;
    const core::Contact& other = plan.contact[static_cast<std::size_t>(j - 1)];
    EXPECT_GE(other.t_liftoff - c.t_touchdown, p.min_double_stance_s - 1e-9) << j;
  }
}

TEST(CaptureStep, APushTheReachCannotTakeBringsTheTouchdownsEarlierByWholeNodes) {
  const core::ContactPlan walk = Walk();
  CaptureParams fixed;
  fixed.max_advance_nodes = 0;
  CaptureParams timed;  // the defaults: up to 3 nodes earlier
  // t = 2.0, the right foot swings toward 2.5: a push to the left it cannot follow (the legs do not cross).
  const double t = 2.0;
  const Eigen::Vector2d e(0.0, 0.12);
  core::ContactPlan a = walk, b = walk;
  const CaptureResult ra = AdjustForCapture(fixed, t, e, &a);
  const CaptureResult rb = AdjustForCapture(timed, t, e, &b);
  EXPECT_EQ(ra.advance_s, 0.0);
  ExpectShifted(walk, a, t, 0.0);
  ASSERT_GT(rb.advance_s, 0.0);
  const double nodes = rb.advance_s / timed.node_s;
  EXPECT_NEAR(nodes, std::round(nodes), 1e-9) << "the contact switches stay on the MPC's node grid";
  EXPECT_LE(std::lround(nodes), timed.max_advance_nodes);
  ExpectShifted(walk, b, t, rb.advance_s);
  ExpectWalkable(b, timed, t);
  EXPECT_LE(rb.residual.norm(), ra.residual.norm() - timed.min_gain_m) << "the earlier step leaves less error";
  for (int j = 3; j < b.count; ++j)
    EXPECT_LE(ReachViolation(timed.reach, b.contact[static_cast<std::size_t>(j - 1)],
                             b.contact[static_cast<std::size_t>(j)]), 1e-9) << j;
}

TEST(CaptureStep, AnErrorTheFootholdsTakeLeavesTheTimingAlone) {
  const core::ContactPlan walk = Walk();
  core::ContactPlan plan = walk;
  const CaptureResult r = AdjustForCapture(CaptureParams{}, 2.0, Eigen::Vector2d(0.06, 0.0), &plan);
  ASSERT_GE(r.adjusted, 1);
  EXPECT_EQ(r.advance_s, 0.0);
  ExpectShifted(walk, plan, 2.0, 0.0);
}

TEST(CaptureStep, NoAdvanceBreaksTheSwingBound) {
  const core::ContactPlan walk = Walk();
  CaptureParams p;
  // The nominal swing is the shortest allowed: no touchdown may come earlier.
  const core::Contact& c3 = walk.contact[3];
  p.min_swing_s = c3.t_touchdown - walk.contact[1].t_liftoff;
  core::ContactPlan plan = walk;
  const CaptureResult r = AdjustForCapture(p, 2.0, Eigen::Vector2d(0.0, 0.12), &plan);
  ASSERT_GE(r.adjusted, 1);
  EXPECT_EQ(r.advance_s, 0.0);
  ExpectShifted(walk, plan, 2.0, 0.0);
  // Late in the swing (past max_swing_phase) the swing under way is not shortened either; the next ones may be.
  CaptureParams q;
  plan = walk;
  const double late = walk.contact[1].t_liftoff + 0.72 * (c3.t_touchdown - walk.contact[1].t_liftoff);
  const CaptureResult rl = AdjustForCapture(q, late, Eigen::Vector2d(0.0, 0.12), &plan);
  ASSERT_GE(rl.adjusted, 1);
  EXPECT_NEAR(plan.contact[3].t_touchdown, c3.t_touchdown, 1e-12);
  ExpectWalkable(plan, q, late);
}

TEST(CaptureStep, ADcmPredictedOutsideTheLandingFootMovesItOutWithinReach) {
  const core::ContactPlan walk = Walk();
  CaptureParams p;
  p.lateral_margin = true;  // off by default
  p.lateral_trigger_m = 0.0;
  // Contact 4 (left) touches down at 3.25; the plan predicts the DCM there 5 cm left of the foot (above the trigger).
  const core::Contact& c4 = walk.contact[4];
  ASSERT_EQ(c4.foot, core::kLeft);
  PredictedDcm pred{4, c4.t_touchdown, c4.p_WS.head<2>() + Eigen::Vector2d(0.01, 0.05)};
  core::ContactPlan plan = walk;
  const Eigen::Vector2d a = AdjustForLateralMargin(p, &pred, 1, &plan);
  EXPECT_NEAR(a.x(), 0.0, 1e-12) << "only across the foot's heading";
  EXPECT_NEAR(a.y(), 0.05 + p.lateral_margin_m, 1e-12);
  EXPECT_GT(plan.seq, walk.seq);
  for (int j = 0; j < plan.count; ++j) {
    const Eigen::Vector2d d = plan.contact[static_cast<std::size_t>(j)].p_WS.head<2>() -
                              walk.contact[static_cast<std::size_t>(j)].p_WS.head<2>();
    EXPECT_NEAR((d - (j >= 4 ? a : Eigen::Vector2d::Zero())).norm(), 0.0, 1e-12) << j;
  }
  // Inside the foot, or a prediction for a touchdown that has moved since: nothing.
  for (const PredictedDcm& q : {PredictedDcm{4, c4.t_touchdown, c4.p_WS.head<2>() + Eigen::Vector2d(0.0, -0.01)},
                                PredictedDcm{4, c4.t_touchdown - 0.075, pred.xi}}) {
    core::ContactPlan same = walk;
    EXPECT_EQ(AdjustForLateralMargin(p, &q, 1, &same), Eigen::Vector2d::Zero());
    EXPECT_EQ(same.seq, walk.seq);
  }
  // Far outside: the foot stops at the reach of the contact before it (no leg crossing, no overreach).
  PredictedDcm far{4, c4.t_touchdown, c4.p_WS.head<2>() + Eigen::Vector2d(0.0, 1.0)};
  core::ContactPlan wide = walk;
  (void)AdjustForLateralMargin(p, &far, 1, &wide);
  EXPECT_LE(ReachViolation(p.reach, wide.contact[3], wide.contact[4]), 1e-9);
  EXPECT_NEAR(wide.contact[4].p_WS.y() - wide.contact[3].p_WS.y(), p.reach.y_max_m, 1e-9);
  // Off: nothing.
  p.lateral_margin = false;
  core::ContactPlan off = walk;
  EXPECT_EQ(AdjustForLateralMargin(p, &pred, 1, &off), Eigen::Vector2d::Zero());
}

TEST(CaptureStep, BadInputChangesNothing) {
  core::ContactPlan plan = Walk();
  const core::ContactPlan before = plan;
  CaptureParams p;
  EXPECT_EQ(AdjustForCapture(p, 2.0, Eigen::Vector2d(std::nan(""), 0.0), &plan).adjusted, 0);
  EXPECT_EQ(AdjustForCapture(p, std::nan(""), Eigen::Vector2d(0.1, 0.0), &plan).adjusted, 0);
  EXPECT_EQ(AdjustForCapture(p, 100.0, Eigen::Vector2d(0.1, 0.0), &plan).adjusted, 0) << "after the walk";
  EXPECT_EQ(plan.seq, before.seq);
}

// ---- DCM viability. Walk(): contact 2 (left, (0.2, 0.1)) lands at 1.75 and stands until 2.65; contact 3 (right,
// (0.4, -0.1)) lands at 2.5; the right foot's stance contact 1 lifts off at 1.9.
CaptureParams Viable() {
  CaptureParams p;
  p.viability = true;
  return p;
}

// The DCM after tau seconds of xi_dot = omega (xi - u), integrated numerically.
Eigen::Vector2d Integrate(double omega, Eigen::Vector2d xi, const Eigen::Vector2d& u, double tau) {
  const double dt = 1e-5;
  for (double s = 0.0; s < tau - 1e-12; s += dt) xi += omega * (xi - u) * dt;
  return xi;
}

TEST(CaptureStep, ViabilityLeavesAWalkingDcmAlone) {
  core::ContactPlan plan = Walk();
  const core::ContactPlan before = plan;
  const CaptureParams p = Viable();
  // Single stance on contact 2 at t = 2.0: a DCM that the pendulum on the sole centre brings to 3 cm behind and 5 cm
  // inside the right foot's landing point at 2.5, as in walking.
  const Eigen::Vector2d ps(0.2, 0.1), at(0.37, -0.05);
  const Eigen::Vector2d xi = ps + (at - ps) * std::exp(-p.omega * 0.5);
  const ViabilityResult r = AdjustForViability(p, 2.0, xi, &plan);
  EXPECT_EQ(r.contact, -1);
  EXPECT_EQ(plan.seq, before.seq);
  for (int j = 0; j < plan.count; ++j)
    EXPECT_EQ(plan.contact[static_cast<std::size_t>(j)].p_WS, before.contact[static_cast<std::size_t>(j)].p_WS);
}

TEST(CaptureStep, ADcmFallingBehindPullsTheNextFootholdBackToTheBoxEdge) {
  core::ContactPlan plan = Walk();
  const core::ContactPlan before = plan;
  const CaptureParams p = Viable();
  const double t = 2.0, tau = 0.5;
  const Eigen::Vector2d xi(0.15, 0.08);  // 5 cm behind the stance sole: the robot tips backward
  const ViabilityResult r = AdjustForViability(p, t, xi, &plan);
  ASSERT_EQ(r.contact, 3);
  // Best case: the centre of pressure on the heel (it pushes the DCM forward, toward the landing foot) and across
  // the sole as far toward the right foot as the range allows.
  const Eigen::Vector2d u(0.2 - p.cop_x_m, 0.1 - p.cop_y_m);
  const Eigen::Vector2d end = Integrate(p.omega, xi, u, tau);
  EXPECT_NEAR(plan.contact[3].p_WS.x(), end.x() + p.viability_back_m, 1e-3);  // the DCM on the box's back edge
  EXPECT_LT(plan.contact[3].p_WS.x(), before.contact[3].p_WS.x() - 0.02);  // 2.4 cm back
  EXPECT_NEAR(r.shift.y(), 0.0, 1e-12);  // inside the lateral bounds
  EXPECT_GT(plan.seq, before.seq);
  for (int j = 4; j < plan.count; ++j) {  // the contacts after it move with it
    const Eigen::Vector2d d = (plan.contact[static_cast<std::size_t>(j)].p_WS - before.contact[static_cast<std::size_t>(j)].p_WS).head<2>();
    EXPECT_NEAR((d - r.shift).norm(), 0.0, 1e-12) << j;
  }
  for (int j = 0; j <= 2; ++j)  // contacts on the ground stay
    EXPECT_EQ(plan.contact[static_cast<std::size_t>(j)].p_WS, before.contact[static_cast<std::size_t>(j)].p_WS);
  // Asked again with the same state, the moved foothold is viable.
  const core::ContactPlan moved = plan;
  EXPECT_EQ(AdjustForViability(p, t, xi, &plan).contact, -1);
  EXPECT_EQ(plan.contact[3].p_WS, moved.contact[3].p_WS);
}

TEST(CaptureStep, AViabilityMoveStaysInsideTheReach) {
  core::ContactPlan plan = Walk();
  const CaptureParams p = Viable();
  const ViabilityResult r = AdjustForViability(p, 2.0, Eigen::Vector2d(0.0, 0.1), &plan);  // 20 cm behind
  ASSERT_EQ(r.contact, 3);
  EXPECT_NEAR(ReachViolation(p.reach, plan.contact[2], plan.contact[3]), 0.0, 1e-9);
  EXPECT_NEAR(plan.contact[3].p_WS.x(), 0.2 + p.reach.x_min_m, 1e-9);  // the longest backward step
  EXPECT_DOUBLE_EQ(plan.contact[3].yaw, 0.0);
}

TEST(CaptureStep, ViabilityInDoubleStanceUsesBothSoles) {
  const CaptureParams p = Viable();
  // t = 1.8: contact 2 (left) has landed, the right foot lifts off at 1.9 and lands at 2.5. A DCM between the feet
  // can be brought over the left sole while both stand: nothing moves.
  core::ContactPlan plan = Walk();
  EXPECT_EQ(AdjustForViability(p, 1.8, Eigen::Vector2d(0.12, 0.0), &plan).contact, -1);
  // Behind both soles, no centre of pressure between them holds it: the right foot steps back.
  plan = Walk();
  const ViabilityResult r = AdjustForViability(p, 1.8, Eigen::Vector2d(-0.06, 0.0), &plan);
  ASSERT_EQ(r.contact, 3);
  EXPECT_LT(r.shift.x(), -0.1);
}

TEST(CaptureStep, ViabilityIgnoresASwingAboutToLandAndBadInput) {
  const CaptureParams p = Viable();
  core::ContactPlan plan = Walk();
  const core::ContactPlan before = plan;
  EXPECT_EQ(AdjustForViability(p, 2.5 - 0.5 * p.min_lead_s, Eigen::Vector2d(0.0, 0.1), &plan).contact, -1);
  EXPECT_EQ(AdjustForViability(p, 2.0, Eigen::Vector2d(NAN, 0.1), &plan).contact, -1);
  CaptureParams off = p;
  off.viability = false;
  EXPECT_EQ(AdjustForViability(off, 2.0, Eigen::Vector2d(0.0, 0.1), &plan).contact, -1);
  EXPECT_EQ(AdjustForViability(p, 2.0, Eigen::Vector2d(0.0, 0.1), nullptr).contact, -1);
  EXPECT_EQ(plan.seq, before.seq);
  EXPECT_EQ(plan.contact[3].p_WS, before.contact[3].p_WS);
}

// ---- Step timing for viability (AdjustTimingForViability): single stance on contact 2 (left, y = 0.1) at t = 2.0,
// the right foot in the air since 1.9, landing at 2.5 (contact 3).

TEST(CaptureStep, ViabilityTimingLeavesAWalkingDcmAlone) {
  core::ContactPlan plan = Walk();
  const core::ContactPlan before = plan;
  const CaptureParams p;
  const Eigen::Vector2d ps(0.2, 0.1), at(0.37, -0.05);  // as in ViabilityLeavesAWalkingDcmAlone
  const ViabilityResult r = AdjustTimingForViability(p, 2.0, ps + (at - ps) * std::exp(-p.omega * 0.5), &plan);
  EXPECT_EQ(r.advance_s, 0.0);
  EXPECT_EQ(plan.seq, before.seq);
  for (int j = 0; j < plan.count; ++j) {
    EXPECT_EQ(plan.contact[static_cast<std::size_t>(j)].t_touchdown, before.contact[static_cast<std::size_t>(j)].t_touchdown);
    EXPECT_EQ(plan.contact[static_cast<std::size_t>(j)].p_WS, before.contact[static_cast<std::size_t>(j)].p_WS);
  }
}

TEST(CaptureStep, APushTowardTheSwingFootBeyondTheReachBringsItsTouchdownEarlier) {
  const CaptureParams p;
  const double t = 2.0;
  const Eigen::Vector2d xi(0.25, -0.05);  // 0.15 m right of the stance sole: pushed toward the swinging right foot
  // Timing fixed, the foothold rule with the timing check's box: the reach (0.45 m from the left foot) leaves the DCM
  // far outside the right foot at 2.5 (the pendulum on the sole's centre line grows 0.15 m by e^(0.5 omega) = 5.2).
  CaptureParams fixed = p;
  fixed.viability_outside_m = p.timing_outside_m;
  fixed.cop_y_m = p.timing_cop_y_m;
  core::ContactPlan held = Walk();
  ASSERT_EQ(AdjustForViability(fixed, t, xi, &held).contact, 3);
  const double out_fixed = -(Integrate(p.omega, xi, Eigen::Vector2d(0.2, 0.1), 0.5).y() - held.contact[3].p_WS.y());
  EXPECT_GT(out_fixed, 0.2);

  core::ContactPlan plan = Walk();
  const core::ContactPlan before = plan;
  const ViabilityResult r = AdjustTimingForViability(p, t, xi, &plan);
  ASSERT_EQ(r.contact, 3);
  ASSERT_GT(r.advance_s, 0.0);
  const double k = r.advance_s / p.node_s;
  EXPECT_NEAR(k, std::round(k), 1e-9);  // whole MPC nodes
  EXPECT_LE(std::round(k), p.max_advance_nodes);
  EXPECT_GT(plan.seq, before.seq);
  // Every event after t comes earlier by the same; the swing stays above its minimum.
  for (int j = 0; j < plan.count; ++j) {
    const core::Contact &a = before.contact[static_cast<std::size_t>(j)], &b = plan.contact[static_cast<std::size_t>(j)];
    EXPECT_DOUBLE_EQ(b.t_touchdown, a.t_touchdown > t ? a.t_touchdown - r.advance_s : a.t_touchdown) << j;
    if (std::isfinite(a.t_liftoff)) {
      EXPECT_DOUBLE_EQ(b.t_liftoff, a.t_liftoff > t ? a.t_liftoff - r.advance_s : a.t_liftoff) << j;
    }
  }
  EXPECT_GE(plan.contact[3].t_touchdown - plan.contact[1].t_liftoff, p.min_swing_s - 1e-9);
  EXPECT_NEAR(ReachViolation(p.reach, plan.contact[2], plan.contact[3]), 0.0, 1e-9);
  // At the earlier touchdown the DCM (integrated numerically, the centre of pressure on the sole's centre line)
  // lies within timing_outside_m of the moved foot, or far nearer it than with the timing fixed.
  const double tau = plan.contact[3].t_touchdown - t;
  const double out = -(Integrate(p.omega, xi, Eigen::Vector2d(0.2, 0.1), tau).y() - plan.contact[3].p_WS.y());
  EXPECT_LT(out, std::max(p.timing_outside_m + 1e-3, out_fixed - 0.1));
  EXPECT_LT(out, out_fixed - p.min_gain_m);
  for (int j = 4; j < plan.count; ++j)  // the contacts after it move with it
    EXPECT_NEAR(((plan.contact[static_cast<std::size_t>(j)].p_WS - before.contact[static_cast<std::size_t>(j)].p_WS)
                     .head<2>() - r.shift).norm(), 0.0, 1e-12) << j;
}

TEST(CaptureStep, ViabilityTimingLooksAtTheOuterSideOnly) {
  // A DCM heading left, away from the landing right foot (0.05 m left of the stance sole): the foothold rule finds it
  // beyond the box's inner side, the timing rule leaves it (an earlier touchdown would not bring it nearer).
  const CaptureParams p;
  const Eigen::Vector2d xi(0.3, 0.15);
  core::ContactPlan moved = Walk();
  CaptureParams fixed = p;
  fixed.cop_y_m = p.timing_cop_y_m;
  ASSERT_EQ(AdjustForViability(fixed, 2.0, xi, &moved).contact, 3);
  core::ContactPlan plan = Walk();
  const core::ContactPlan before = plan;
  EXPECT_EQ(AdjustTimingForViability(p, 2.0, xi, &plan).advance_s, 0.0);
  EXPECT_EQ(plan.seq, before.seq);
  EXPECT_EQ(plan.contact[3].t_touchdown, before.contact[3].t_touchdown);
  EXPECT_EQ(plan.contact[3].p_WS, before.contact[3].p_WS);
}

TEST(CaptureStep, ViabilityTimingKeepsTheSwingBoundsAndIgnoresBadInput) {
  const Eigen::Vector2d xi(0.25, -0.05);
  core::ContactPlan plan = Walk();
  const core::ContactPlan before = plan;
  CaptureParams p;
  p.min_swing_s = 0.6;  // the swing 1.9 -> 2.5 is already this short: no advance is allowed
  EXPECT_EQ(AdjustTimingForViability(p, 2.0, xi, &plan).advance_s, 0.0);
  p = CaptureParams{};
  p.max_advance_nodes = 0;
  EXPECT_EQ(AdjustTimingForViability(p, 2.0, xi, &plan).advance_s, 0.0);
  p = CaptureParams{};
  EXPECT_EQ(AdjustTimingForViability(p, 2.0, Eigen::Vector2d(NAN, 0.0), &plan).advance_s, 0.0);
  EXPECT_EQ(AdjustTimingForViability(p, NAN, xi, &plan).advance_s, 0.0);
  EXPECT_EQ(AdjustTimingForViability(p, 2.0, xi, nullptr).advance_s, 0.0);
  EXPECT_EQ(AdjustTimingForViability(p, 2.5 - 0.5 * p.min_lead_s, xi, &plan).advance_s, 0.0);  // about to land
  EXPECT_EQ(plan.seq, before.seq);
  EXPECT_EQ(plan.contact[3].t_touchdown, before.contact[3].t_touchdown);
}

}  // namespace
}  // namespace strider::footstep
