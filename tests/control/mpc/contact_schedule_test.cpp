// SPDX-License-Identifier: MIT
// ContactPlan validation, the swing references of eq. 15 and the gait schedule of Fig. 4 shifting with time.
#include "control/mpc/contact_schedule.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "tests/control/mpc/mpc_test_support.hpp"

namespace strider::mpc {
namespace {

using core::Status;
using P = SrbdProblem;

TEST(ContactScheduleTest, ValidatesPlans) {
  const core::ContactPlan ok = test::MakeWalkPlan(4);
  EXPECT_EQ(ValidateContactPlan(ok), Status::kOk);
  core::ContactPlan bad = ok;
  std::swap(bad.contact[3], bad.contact[4]);
  EXPECT_EQ(ValidateContactPlan(bad), Status::kInvalidInput) << "unsorted";
  bad = ok;
  bad.contact[2].t_liftoff = bad.contact[2].t_touchdown;
  EXPECT_EQ(ValidateContactPlan(bad), Status::kInvalidInput) << "empty contact";
  bad = ok;
  bad.contact[2].foot = 2;
  EXPECT_EQ(ValidateContactPlan(bad), Status::kInvalidInput) << "foot index";
  bad = ok;
  bad.contact[4].yaw = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ValidateContactPlan(bad), Status::kInvalidInput) << "NaN yaw";
  bad = ok;
  bad.count = core::kMaxContacts + 1;
  EXPECT_EQ(ValidateContactPlan(bad), Status::kInvalidInput) << "count";
  bad = ok;
  for (int c = 0; c < bad.count; ++c) bad.contact[static_cast<std::size_t>(c)].foot = core::kLeft;
  EXPECT_EQ(ValidateContactPlan(bad), Status::kInvalidInput) << "one foot only / overlapping";
  bad = ok;
  bad.swing_height = -0.1;
  EXPECT_EQ(ValidateContactPlan(bad), Status::kInvalidInput) << "swing height";
}

TEST(ContactScheduleTest, SwingReferenceIsLinearInXyWithAHalfSineApex) {
  const core::ContactPlan plan = test::MakeWalkPlan(4, 0.2, 0.2, 0.75, 0.6, 0.5, 0.08);
  // Left foot: L0 at x 0 lifts off at 0.5, lands at x 0.2 at 1.1.
  const FootReference stance = EvalFootReference(plan, core::kLeft, 0.2);
  EXPECT_TRUE(stance.stance);
  EXPECT_EQ(stance.p, plan.contact[0].p_WS);
  const FootReference mid = EvalFootReference(plan, core::kLeft, 0.8);
  EXPECT_FALSE(mid.stance);
  EXPECT_NEAR(mid.p.x(), 0.1, 1e-12);
  EXPECT_NEAR(mid.p.y(), 0.1, 1e-12);
  EXPECT_NEAR(mid.p.z(), 0.08, 1e-12);
  EXPECT_NEAR(mid.ground_z, 0.0, 1e-12);
  const FootReference quarter = EvalFootReference(plan, core::kLeft, 0.65);
  EXPECT_NEAR(quarter.p.x(), 0.05, 1e-12);
  EXPECT_NEAR(quarter.p.z(), 0.08 * std::sin(0.25 * M_PI), 1e-12);
  const FootReference landed = EvalFootReference(plan, core::kLeft, 1.1);
  EXPECT_TRUE(landed.stance);
  EXPECT_NEAR(landed.p.x(), 0.2, 1e-12);
}

TEST(ContactScheduleTest, StanceFlagsFollowTheIntervalMidTimesAndShiftWithTime) {
  const MpcConfig cfg = test::DeterministicConfig();
  const core::ContactPlan plan = test::MakeWalkPlan(6);
  P::Params a, b;
  SrbdState s = test::StandingState(plan, cfg, 0.3);
  ASSERT_EQ(BuildSchedule(plan, s, cfg, &a), Status::kOk);
  s.t = 0.3 + cfg.dt;
  ASSERT_EQ(BuildSchedule(plan, s, cfg, &b), Status::kOk);
  for (int k = 0; k < P::kN; ++k) {
    const double tm = 0.3 + (k + 0.5) * cfg.dt;
    for (int i = 0; i < 2; ++i) {
      EXPECT_EQ(a.interval[static_cast<std::size_t>(k)].stance[static_cast<std::size_t>(i)],
                EvalFootReference(plan, i, tm).stance)
          << k << " " << i;
      if (k + 1 < P::kN) {  // one node later, the same schedule one interval earlier (Fig. 4 shifting)
        EXPECT_EQ(b.interval[static_cast<std::size_t>(k)].stance[static_cast<std::size_t>(i)],
                  a.interval[static_cast<std::size_t>(k + 1)].stance[static_cast<std::size_t>(i)]);
      }
    }
  }
  // t0 = 0.3: the left foot swings from 0.5 to 1.1 (intervals with mid-time in there), both stand before.
  EXPECT_TRUE(a.interval[0].stance[0] && a.interval[0].stance[1]);
  EXPECT_FALSE(a.interval[4].stance[0]);  // mid 0.6375
  EXPECT_TRUE(a.interval[4].stance[1]);
  EXPECT_FALSE(a.interval[10].stance[0]);  // mid 1.0875
  EXPECT_TRUE(a.interval[11].stance[0]);   // mid 1.1625
}

TEST(ContactScheduleTest, FootholdSlotsAreFixedOnTheGroundAndFreeAhead) {
  const MpcConfig cfg = test::DeterministicConfig();
  const core::ContactPlan plan = test::MakeWalkPlan(6);
  SrbdState s = test::StandingState(plan, cfg, 0.3);
  s.p_foot[0] += core::Vec3(0.01, 0.0, 0.0);  // the measured foothold differs from the plan
  P::Params p;
  ASSERT_EQ(BuildSchedule(plan, s, cfg, &p), Status::kOk);
  // Left: L0 (on the ground, fixed at the measured sole), L1 (x 0.2, lands at 1.1, free).
  const P::SlotParams& l0 = p.slot[0];
  const P::SlotParams& l1 = p.slot[1];
  EXPECT_TRUE(l0.used && l0.fixed);
  EXPECT_EQ(l0.contact, 0);
  EXPECT_EQ(l0.value, s.p_foot[0]);
  EXPECT_TRUE(l1.used && !l1.fixed);
  EXPECT_EQ(l1.ref, plan.contact[2].p_WS);
  // L1 covers nodes at t in [1.1, 1.8 + ...): t0 + k dt for k = 11..20 -> 10 nodes.
  EXPECT_DOUBLE_EQ(l1.nodes, 10.0);
  EXPECT_EQ(p.interval[0].slot[0], 0);
  EXPECT_EQ(p.interval[12].slot[0], 1);
  EXPECT_EQ(p.interval[5].slot[0], -1);  // swinging
  // Its foothold box: the full 0.15 m, 0.8 s before touchdown (0.02 + 0.8 m/s x 0.8 s > 0.15).
  EXPECT_DOUBLE_EQ(l1.box, cfg.foothold_box_m);
  // Right: R0 fixed, R1 lands at 1.85 (mid-time of interval 20 would be 1.8375: not in this horizon).
  EXPECT_TRUE(p.slot[4].used && p.slot[4].fixed);
  EXPECT_FALSE(p.slot[5].used);
  // A foot about to land within half a node is committed where its sole is heading.
  SrbdState late = test::StandingState(plan, cfg, 1.08);
  late.p_foot[0] = core::Vec3(0.19, 0.1, 0.01);
  late.pd_foot[0] = core::Vec3(0.1, 0.0, -0.5);
  ASSERT_EQ(BuildSchedule(plan, late, cfg, &p), Status::kOk);
  EXPECT_TRUE(p.slot[0].fixed);
  EXPECT_EQ(p.slot[0].contact, 2);
  EXPECT_NEAR(p.slot[0].value.x(), 0.19 + 0.02 * 0.1, 1e-12);
  EXPECT_NEAR(p.slot[0].value.z(), 0.0, 1e-12);
}

TEST(ContactScheduleTest, NoStanceInTheWholeHorizonIsInfeasible) {
  const MpcConfig cfg = test::DeterministicConfig();
  core::ContactPlan plan = test::MakeWalkPlan(2);
  plan.count = 4;
  plan.contact[0].t_liftoff = plan.contact[1].t_liftoff = 0.1;
  plan.contact[2].t_touchdown = plan.contact[3].t_touchdown = 3.0;
  plan.contact[2].t_liftoff = plan.contact[3].t_liftoff = 4.0;
  ASSERT_EQ(ValidateContactPlan(plan), Status::kOk);
  P::Params p;
  EXPECT_EQ(BuildSchedule(plan, test::StandingState(plan, cfg, 0.2), cfg, &p), Status::kInfeasible);
  EXPECT_EQ(BuildSchedule(plan, test::StandingState(plan, cfg, 0.0), cfg, &p), Status::kOk);
}

TEST(ContactScheduleTest, FootholdBoxShrinksAsTouchdownNears) {
  const MpcConfig cfg = test::DeterministicConfig();
  const core::ContactPlan plan = test::MakeWalkPlan(6);  // the left foot lands at 1.1 s
  P::Params p;
  for (const double t0 : {0.3, 0.95, 1.0, 1.04}) {
    ASSERT_EQ(BuildSchedule(plan, test::StandingState(plan, cfg, t0), cfg, &p), Status::kOk);
    const P::SlotParams* l1 = nullptr;  // the slot of the left foot's next contact (plan contact 2)
    for (const P::SlotParams& sp : p.slot)
      if (sp.used && sp.contact == 2) l1 = &sp;
    ASSERT_NE(l1, nullptr) << t0;
    if (l1->fixed) continue;  // within half a node of touchdown: committed
    const double want = std::min(cfg.foothold_box_m, cfg.foothold_box_min_m + cfg.foothold_reach_mps * (1.1 - t0));
    EXPECT_NEAR(l1->box, want, 1e-12) << t0;
  }
  MpcConfig off = cfg;
  off.foothold_box_m = 0.0;  // disabled: no bound
  ASSERT_EQ(BuildSchedule(plan, test::StandingState(plan, off, 0.95), off, &p), Status::kOk);
  for (const P::SlotParams& sp : p.slot) EXPECT_EQ(sp.box, 0.0);
}

}  // namespace
}  // namespace strider::mpc
