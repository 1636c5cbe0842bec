// SPDX-License-Identifier: MIT
// SafetySupervisor: every fault it latches (id, cycle, index, value), the thresholds' edges, latching semantics,
// and the sanitising of non-finite or out-of-range commands.
#include "control/safety/safety_supervisor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "control/core/status.hpp"

namespace strider::safety {
namespace {

using core::FaultId;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Limits differ per joint (so an index mix-up shows): q in [-1 - a/100, 1 + a/100], |qd| <= 5 + a, |tau| <= 10 + a.
double Lower(int a) { return -1.0 - 0.01 * a; }
double Upper(int a) { return 1.0 + 0.01 * a; }
double VelocityLimit(int a) { return 5.0 + a; }
double Effort(int a) { return 10.0 + a; }

core::RobotDescription Description() {
  core::RobotDescription d;
  for (int a = 0; a < core::kNumActuated; ++a) {
    auto& j = d.joints[static_cast<std::size_t>(core::kActuatedJoint[static_cast<std::size_t>(a)])];
    j.lower = Lower(a);
    j.upper = Upper(a);
    j.velocity = VelocityLimit(a);
    j.effort = Effort(a);
  }
  return d;
}

class SafetySupervisorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    sup_.Init(cfg_, Description());
    for (auto& j : joints_.joint) j = core::JointMeasurement{};
    for (auto& c : cmd_.joint) c = core::JointCommand{1.0, 0.1, 0.0, 50.0, 2.0};
    in_ = SupervisorInput{};
    in_.joints = &joints_;
  }
  bool Check(std::uint64_t cycle) {
    in_.cycle = cycle;
    return sup_.Check(in_, cmd_);
  }
  // Exactly one fault latched: this one.
  void ExpectOnly(FaultId id, std::uint64_t cycle, int index, double value) {
    const core::FaultSet& f = sup_.faults();
    ASSERT_TRUE(f.has(id)) << core::ToString(id) << " not latched";
    EXPECT_EQ(f.mask(), std::uint64_t{1} << static_cast<unsigned>(id)) << "other faults latched too";
    const core::FaultRecord& r = f.record(id);
    EXPECT_EQ(r.id, id);
    EXPECT_EQ(r.cycle, cycle);
    EXPECT_EQ(r.index, index);
    if (std::isnan(value)) {
      EXPECT_TRUE(std::isnan(r.value));
    } else {
      EXPECT_DOUBLE_EQ(r.value, value);
    }
    EXPECT_EQ(f.first().id, id);
  }

  SafetyConfig cfg_;
  SafetySupervisor sup_;
  core::JointSample joints_;
  core::JointCommandSet cmd_;
  SupervisorInput in_;
};

TEST_F(SafetySupervisorTest, HealthyInputsLatchNothing) {
  for (std::uint64_t c = 0; c < 10; ++c) EXPECT_FALSE(Check(c));
  EXPECT_FALSE(sup_.faults().any());
}

TEST_F(SafetySupervisorTest, PositionBeyondTheLimitPlusMarginLatchesWithJointCycleAndValue) {
  const int a = 7;
  joints_.joint[a].q = Upper(a) + cfg_.position_margin_rad - 1e-6;  // inside the margin: fine
  EXPECT_FALSE(Check(3));
  joints_.joint[a].q = Upper(a) + cfg_.position_margin_rad + 1e-3;
  EXPECT_TRUE(Check(4));
  ExpectOnly(FaultId::kJointPositionLimit, 4, a, Upper(a) + cfg_.position_margin_rad + 1e-3);
}

TEST_F(SafetySupervisorTest, PositionBelowTheLowerLimitLatches) {
  const int a = 12;
  joints_.joint[a].q = Lower(a) - cfg_.position_margin_rad - 0.01;
  EXPECT_TRUE(Check(9));
  ExpectOnly(FaultId::kJointPositionLimit, 9, a, joints_.joint[a].q);
}

TEST_F(SafetySupervisorTest, VelocityLimitIsOnTheMagnitude) {
  const int a = 3;
  const double limit = cfg_.velocity_factor * VelocityLimit(a);  // the actuator boards' relative threshold
  joints_.joint[a].qd = -limit;                                   // at the threshold: fine
  EXPECT_FALSE(Check(1));
  joints_.joint[a].qd = -limit - 0.5;
  EXPECT_TRUE(Check(2));
  ExpectOnly(FaultId::kJointVelocityLimit, 2, a, -limit - 0.5);
}

TEST_F(SafetySupervisorTest, CommandedTorqueAboveTheEffortLatches) {
  const int a = 20;
  const double limit = cfg_.torque_factor * Effort(a);
  cmd_.joint[a].tau_ff = limit;  // at the threshold: fine
  EXPECT_FALSE(Check(5));
  cmd_.joint[a].tau_ff = -(limit + 0.25);
  EXPECT_TRUE(Check(6));
  ExpectOnly(FaultId::kJointTorqueLimit, 6, a, -(limit + 0.25));
}

TEST_F(SafetySupervisorTest, TorqueFactorScalesTheTorqueLimit) {
  cfg_.torque_factor = 2.0;
  sup_.Init(cfg_, Description());
  cmd_.joint[0].tau_ff = 1.9 * Effort(0);
  EXPECT_FALSE(Check(0));
  cmd_.joint[0].tau_ff = 2.1 * Effort(0);
  EXPECT_TRUE(Check(1));
  ExpectOnly(FaultId::kJointTorqueLimit, 1, 0, 2.1 * Effort(0));
}

TEST_F(SafetySupervisorTest, EveryNonFiniteCommandFieldLatchesNonFiniteCommand) {
  double core::JointCommand::*fields[] = {&core::JointCommand::tau_ff, &core::JointCommand::q_des,
                                          &core::JointCommand::qd_des, &core::JointCommand::kp,
                                          &core::JointCommand::kd};
  int joint = 0;
  for (auto field : fields) {
    for (const double bad : {kNaN, kInf, -kInf}) {
      SetUp();
      cmd_.joint[static_cast<std::size_t>(joint)].*field = bad;
      EXPECT_TRUE(Check(11));
      ExpectOnly(FaultId::kNonFiniteCommand, 11, joint, 0.0);
    }
    joint += 5;
  }
}

TEST_F(SafetySupervisorTest, NonFiniteMeasurementLatchesNonFiniteStateNotALimit) {
  joints_.joint[4].q = kNaN;
  EXPECT_TRUE(Check(2));
  ExpectOnly(FaultId::kNonFiniteState, 2, 4, 0.0);
  SetUp();
  joints_.joint[9].qd = -kInf;
  EXPECT_TRUE(Check(3));
  ExpectOnly(FaultId::kNonFiniteState, 3, 9, 0.0);
}

TEST_F(SafetySupervisorTest, DriverErrorFlagsLatchWithTheFlags) {
  joints_.joint[15].error_flags = 0x12;
  EXPECT_TRUE(Check(8));
  ExpectOnly(FaultId::kDriverError, 8, 15, 18.0);
}

TEST_F(SafetySupervisorTest, ReplyOlderThanTheBoundLatchesReplyTimeout) {
  joints_.joint[1].age_cycles = static_cast<std::uint32_t>(cfg_.max_reply_age_cycles);
  EXPECT_FALSE(Check(1));
  joints_.joint[1].age_cycles = static_cast<std::uint32_t>(cfg_.max_reply_age_cycles + 1);
  EXPECT_TRUE(Check(2));
  ExpectOnly(FaultId::kReplyTimeout, 2, 1, cfg_.max_reply_age_cycles + 1.0);
}

TEST_F(SafetySupervisorTest, HalReadErrorLatchesWithTheErrorCode) {
  in_.hal_read_ok = false;
  in_.hal_error_code = static_cast<int>(core::Status::kIoError);
  EXPECT_TRUE(Check(42));
  ExpectOnly(FaultId::kHalReadError, 42, -1, static_cast<double>(core::Status::kIoError));
}

TEST_F(SafetySupervisorTest, EstopInputLatchesEstop) {
  in_.estop = true;
  EXPECT_TRUE(Check(17));
  ExpectOnly(FaultId::kEstop, 17, -1, 1.0);
}

TEST_F(SafetySupervisorTest, StalePlanIsHeldForTheHoldTimeThenLatches) {
  // The plan ages by one tick per cycle from just past max_plan_age_s: hold (no fault) for stale_hold_s, then latch.
  in_.plan_required = true;
  const double dt = 0.001;
  bool latched = false;
  std::uint64_t k = 0;
  for (; k < 10000 && !latched; ++k) {
    in_.plan_age_s = cfg_.max_plan_age_s + dt * static_cast<double>(k + 1);
    latched = Check(k);
  }
  ASSERT_TRUE(latched);
  const std::uint64_t at = k - 1;
  const double held_s = dt * static_cast<double>(at);
  EXPECT_GT(held_s, cfg_.stale_hold_s);
  EXPECT_LE(held_s, cfg_.stale_hold_s + 2 * dt);
  ExpectOnly(FaultId::kStalePlan, at, -1, cfg_.max_plan_age_s + dt * static_cast<double>(at + 1));
}

TEST_F(SafetySupervisorTest, OldPlanIsIgnoredWhenNoPlanIsRequiredAndAFreshOneResetsTheHold) {
  in_.plan_age_s = 10.0;
  in_.plan_required = false;
  EXPECT_FALSE(Check(0));
  in_.plan_required = true;
  in_.plan_age_s = cfg_.max_plan_age_s + 0.01;
  EXPECT_FALSE(Check(1));
  in_.plan_age_s = 0.0;  // fresh plan arrives: the hold restarts
  EXPECT_FALSE(Check(2));
  in_.plan_age_s = cfg_.max_plan_age_s + 0.01 + 0.9 * cfg_.stale_hold_s;
  EXPECT_FALSE(Check(3)) << "the hold did not restart after a fresh plan";
}

TEST_F(SafetySupervisorTest, ConsecutiveOverrunsBeyondTheBoundLatchTickOverrun) {
  in_.consecutive_overruns = cfg_.max_consecutive_overruns;
  EXPECT_FALSE(Check(100));
  in_.consecutive_overruns = cfg_.max_consecutive_overruns + 1;
  EXPECT_TRUE(Check(101));
  ExpectOnly(FaultId::kTickOverrun, 101, -1, cfg_.max_consecutive_overruns + 1.0);
}

TEST_F(SafetySupervisorTest, LowBaseLatchesFallWithIndexZeroAndTiltWithIndexOne) {
  in_.base_height_m = cfg_.min_base_height_m - 0.01;
  EXPECT_TRUE(Check(30));
  ExpectOnly(FaultId::kFall, 30, 0, cfg_.min_base_height_m - 0.01);
  SetUp();
  in_.tilt_rad = cfg_.max_tilt_rad + 0.1;
  EXPECT_TRUE(Check(31));
  ExpectOnly(FaultId::kFall, 31, 1, cfg_.max_tilt_rad + 0.1);
}

TEST_F(SafetySupervisorTest, FaultsStayLatchedAndKeepTheirFirstRecord) {
  joints_.joint[2].qd = 100.0;
  EXPECT_TRUE(Check(5));
  joints_.joint[2].qd = 200.0;  // again, later, worse
  EXPECT_TRUE(Check(6));
  joints_.joint[2].qd = 0.0;  // healthy again: still latched
  EXPECT_TRUE(Check(7));
  ExpectOnly(FaultId::kJointVelocityLimit, 5, 2, 100.0);
  // A second, different fault adds its own record; first() stays the first.
  in_.estop = true;
  EXPECT_TRUE(Check(8));
  EXPECT_TRUE(sup_.faults().has(FaultId::kEstop));
  EXPECT_EQ(sup_.faults().record(FaultId::kEstop).cycle, 8U);
  EXPECT_EQ(sup_.faults().first().id, FaultId::kJointVelocityLimit);
  EXPECT_EQ(sup_.faults().first().cycle, 5U);
  sup_.Clear();
  in_.estop = false;
  EXPECT_FALSE(Check(9));
}

TEST_F(SafetySupervisorTest, SanitiseReplacesNonFiniteCommandsByDampingAtTheMeasuredPosition) {
  core::ActuatedVector kd;
  for (int a = 0; a < core::kNumActuated; ++a) {
    kd(a) = 1.0 + a;
    joints_.joint[static_cast<std::size_t>(a)].q = 0.01 * a;
  }
  cmd_.joint[0].tau_ff = kNaN;
  cmd_.joint[1].q_des = kInf;
  cmd_.joint[2].qd_des = -kInf;
  cmd_.joint[3].kp = kNaN;
  cmd_.joint[4].kd = kNaN;
  cmd_.joint[5].kp = -1.0;  // a negative gain is as bad
  cmd_.joint[6].kd = -0.1;
  cmd_.joint[7].tau_ff = kNaN;
  joints_.joint[7].q = kNaN;  // and the measurement too: hold zero
  const core::JointCommandSet before = cmd_;
  sup_.Sanitise(joints_, kd, &cmd_);
  for (int a = 0; a < 8; ++a) {
    const auto& j = cmd_.joint[static_cast<std::size_t>(a)];
    EXPECT_EQ(j.tau_ff, 0.0) << a;
    EXPECT_EQ(j.kp, 0.0) << a;
    EXPECT_EQ(j.qd_des, 0.0) << a;
    EXPECT_EQ(j.kd, kd(a)) << a;
    EXPECT_EQ(j.q_des, a == 7 ? 0.0 : 0.01 * a) << a;
  }
  for (int a = 8; a < core::kNumActuated; ++a) {  // healthy joints untouched
    const auto& j = cmd_.joint[static_cast<std::size_t>(a)];
    const auto& b = before.joint[static_cast<std::size_t>(a)];
    EXPECT_EQ(j.tau_ff, b.tau_ff);
    EXPECT_EQ(j.q_des, b.q_des);
    EXPECT_EQ(j.kp, b.kp);
    EXPECT_EQ(j.kd, b.kd);
  }
  EXPECT_FALSE(sup_.faults().any()) << "Sanitise only repairs; Check latches";
}

TEST_F(SafetySupervisorTest, SanitiseClampsFeedForwardTorqueToTheEffortLimit) {
  core::ActuatedVector kd = core::ActuatedVector::Constant(2.0);
  cmd_.joint[10].tau_ff = 1e6;
  cmd_.joint[11].tau_ff = -1e6;
  cmd_.joint[12].tau_ff = 0.5 * Effort(12);
  sup_.Sanitise(joints_, kd, &cmd_);
  EXPECT_EQ(cmd_.joint[10].tau_ff, Effort(10));
  EXPECT_EQ(cmd_.joint[11].tau_ff, -Effort(11));
  EXPECT_EQ(cmd_.joint[12].tau_ff, 0.5 * Effort(12));
  EXPECT_EQ(cmd_.joint[10].kp, 50.0);  // the rest of a finite command stays
}

}  // namespace
}  // namespace strider::safety
