// SPDX-License-Identifier: MIT
// Nominal straight-line contact sequence: geometry, Fig. 4 timing, scenario semantics and validation.
#include "control/footstep/nominal_plan.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace strider::footstep {
namespace {

TEST(NominalPlanTest, AlternatesFeetStartingWithTheLeftAndSpacesFootstepsByTheStepLength) {
  NominalParams p;  // 12 steps of 0.2 m, width 0.2 m, 0.75 s, start 1 s
  core::ContactPlan plan;
  ASSERT_EQ(GenerateNominalPlan(p, &plan), core::Status::kOk);
  ASSERT_EQ(plan.count, 14);
  EXPECT_EQ(plan.contact[0].foot, core::kLeft);
  EXPECT_EQ(plan.contact[1].foot, core::kRight);
  EXPECT_NEAR(plan.contact[0].p_WS.y(), 0.1, 1e-12);
  EXPECT_NEAR(plan.contact[1].p_WS.y(), -0.1, 1e-12);
  for (int i = 2; i < plan.count; ++i) {
    const core::Contact& c = plan.contact[static_cast<std::size_t>(i)];
    EXPECT_EQ(c.foot, i % 2 == 0 ? core::kLeft : core::kRight) << i;  // footstep 1 (i = 2) is the left foot
    EXPECT_NEAR(c.p_WS.x() - plan.contact[static_cast<std::size_t>(i - 1)].p_WS.x(), i == 2 ? 0.2 : 0.2, 1e-12);
    EXPECT_NEAR(std::abs(c.p_WS.y()), 0.1, 1e-12);
    EXPECT_EQ(c.p_WS.z(), 0.0);
  }
  EXPECT_NEAR(plan.contact[13].p_WS.x(), 12 * 0.2, 1e-12);
}

TEST(NominalPlanTest, TimingFollowsFigure4DoubleStanceThenSwing) {
  NominalParams p;
  p.steps = 4;
  core::ContactPlan plan;
  ASSERT_EQ(GenerateNominalPlan(p, &plan), core::Status::kOk);
  const double inf = std::numeric_limits<double>::infinity();
  // Initial stance since forever; the left foot lifts after 2 nodes (0.15 s) of double stance.
  EXPECT_EQ(plan.contact[0].t_touchdown, -inf);
  EXPECT_EQ(plan.contact[1].t_touchdown, -inf);
  EXPECT_NEAR(plan.contact[0].t_liftoff, 1.15, 1e-12);
  EXPECT_NEAR(plan.contact[1].t_liftoff, 1.9, 1e-12);
  // Footstep k lands at start + k T after an 8-node (0.6 s) swing.
  for (int k = 1; k <= 4; ++k) {
    const core::Contact& c = plan.contact[static_cast<std::size_t>(k + 1)];
    EXPECT_NEAR(c.t_touchdown, 1.0 + 0.75 * k, 1e-12);
    const core::Contact& prev_same_foot = plan.contact[static_cast<std::size_t>(k - 1)];
    EXPECT_NEAR(c.t_touchdown - prev_same_foot.t_liftoff, 0.6, 1e-12) << k;
  }
  // The last two stay forever; sorted by touchdown.
  EXPECT_EQ(plan.contact[4].t_liftoff, inf);
  EXPECT_EQ(plan.contact[5].t_liftoff, inf);
  for (int i = 1; i < plan.count; ++i)
    EXPECT_GE(plan.contact[static_cast<std::size_t>(i)].t_touchdown,
              plan.contact[static_cast<std::size_t>(i - 1)].t_touchdown);
}

TEST(NominalPlanTest, WalksAlongAnyHeading) {
  NominalParams p;
  p.steps = 6;
  p.start_x_m = 1.0;
  p.start_y_m = -2.0;
  p.start_yaw_rad = 2.0;
  core::ContactPlan plan;
  ASSERT_EQ(GenerateNominalPlan(p, &plan), core::Status::kOk);
  const Eigen::Vector2d t(std::cos(2.0), std::sin(2.0)), n(-std::sin(2.0), std::cos(2.0));
  for (int i = 0; i < plan.count; ++i) {
    const core::Contact& c = plan.contact[static_cast<std::size_t>(i)];
    const Eigen::Vector2d d = c.p_WS.head<2>() - Eigen::Vector2d(1.0, -2.0);
    const int k = i < 2 ? 0 : i - 1;
    EXPECT_NEAR(d.dot(t), 0.2 * k, 1e-12);
    EXPECT_NEAR(d.dot(n), c.foot == core::kLeft ? 0.1 : -0.1, 1e-12);
    EXPECT_EQ(c.yaw, 2.0);
  }
  EXPECT_NEAR(HeadingToGoal(0, 0, -1, 1, 0.0), 3.0 * M_PI / 4.0, 1e-12);
  EXPECT_EQ(HeadingToGoal(1, 1, 1, 1, 0.3), 0.3);
  EXPECT_EQ(StepsToGoal(2.0, 0.2), 11);  // midpoint of footsteps 10 and 11 at 2.1 m
  EXPECT_EQ(StepsToGoal(-1.0, 0.2), -1);
}

TEST(NominalPlanTest, RejectsBadParametersWithoutTouchingTheOutput) {
  core::ContactPlan plan;
  plan.count = 7;
  auto bad = [&](NominalParams p, core::Status expected) {
    EXPECT_EQ(GenerateNominalPlan(p, &plan), expected);
    EXPECT_EQ(plan.count, 7);
  };
  NominalParams p;
  p.step_time_s = 0.0;
  bad(p, core::Status::kInvalidInput);
  p = NominalParams{};
  p.double_stance_s = 0.75;
  bad(p, core::Status::kInvalidInput);
  p = NominalParams{};
  p.step_width_m = -0.1;
  bad(p, core::Status::kInvalidInput);
  p = NominalParams{};
  p.start_x_m = std::nan("");
  bad(p, core::Status::kInvalidInput);
  p = NominalParams{};
  p.steps = -1;
  bad(p, core::Status::kInvalidInput);
  p = NominalParams{};
  p.steps = core::kMaxContacts - 1;
  bad(p, core::Status::kCapacityExceeded);
  EXPECT_EQ(GenerateNominalPlan(NominalParams{}, nullptr), core::Status::kInvalidInput);
  p = NominalParams{};
  p.steps = 0;
  ASSERT_EQ(GenerateNominalPlan(p, &plan), core::Status::kOk);
  EXPECT_EQ(plan.count, 2);
  EXPECT_EQ(plan.contact[0].t_liftoff, std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace strider::footstep
