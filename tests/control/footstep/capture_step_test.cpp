// SPDX-License-Identifier: MIT
// Capture-point step adjustment: no change inside the deadband, the first adjustable foothold takes the DCM error
// grown to its touchdown, every moved foothold stays inside the recovery reach (no leg crossing), what one step
// cannot take goes to the next, and the linear-inverted-pendulum prediction matches a numerical integration.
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

TEST(CaptureStep, BadInputChangesNothing) {
  core::ContactPlan plan = Walk();
  const core::ContactPlan before = plan;
  CaptureParams p;
  EXPECT_EQ(AdjustForCapture(p, 2.0, Eigen::Vector2d(std::nan(""), 0.0), &plan).adjusted, 0);
  EXPECT_EQ(AdjustForCapture(p, std::nan(""), Eigen::Vector2d(0.1, 0.0), &plan).adjusted, 0);
  EXPECT_EQ(AdjustForCapture(p, 100.0, Eigen::Vector2d(0.1, 0.0), &plan).adjusted, 0) << "after the walk";
  EXPECT_EQ(plan.seq, before.seq);
}

}  // namespace
}  // namespace strider::footstep
