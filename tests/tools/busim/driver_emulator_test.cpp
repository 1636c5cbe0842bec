// SPDX-License-Identifier: MIT
// The emulated driver's state machine: limp when disabled, motor mode on enable, the command watchdog that drops to
// damping (latched until the next enable), set-zero, and the knee seen through the codec.
#include "tools/busim/driver_emulator.hpp"

#include <gtest/gtest.h>

namespace strider::busim {
namespace {

sc::JointSpec Knee() {
  sc::JointSpec j;
  j.name = "l_knee_fe_jd";
  j.actuated = 3;
  j.node = 4;
  j.ratio = 2.0;
  j.ranges.q = {-0.6, 3.6};
  j.ranges.qd = {-32, 32};
  j.ranges.kp = {0, 500};
  j.ranges.kd = {0, 10};
  j.ranges.tau = {-85, 85};
  j.damping_kd = 2.0;
  return j;
}

sc::CanFrame Special(sc::Special s) {
  sc::CanFrame f;
  f.id = 4;
  f.len = 8;
  sc::EncodeSpecial(s, f.data.data());
  return f;
}

sc::CanFrame Command(const core::JointCommand& joint) {
  sc::CanFrame f;
  f.id = 4;
  f.len = 8;
  (void)sc::EncodeCommand(sc::ToActuator(joint, 2.0), Knee().ranges, f.data.data());
  return f;
}

TEST(DriverEmulatorTest, IsLimpUntilEnabledAndIgnoresCommandsMeanwhile) {
  DriverEmulator d;
  d.Configure(Knee(), 0.02);
  core::JointMeasurement m;
  m.q = 0.5;
  EXPECT_EQ(d.mode(), DriverEmulator::Mode::kDisabled);
  EXPECT_EQ(d.OnFrame(Command({0, 0.6, 0, 800, 8}), m), DriverEmulator::Rx::kImpedance);
  const core::JointCommand c = d.JointCommand(m);
  EXPECT_EQ(c.kp, 0.0);
  EXPECT_EQ(c.kd, 0.0);
  EXPECT_EQ(c.tau_ff, 0.0);
  EXPECT_FALSE(d.has_command());
}

TEST(DriverEmulatorTest, AppliesTheKneeCommandInJointUnits) {
  DriverEmulator d;
  d.Configure(Knee(), 0.02);
  core::JointMeasurement m;
  m.q = 0.5;
  EXPECT_EQ(d.OnFrame(Special(sc::Special::kEnable), m), DriverEmulator::Rx::kEnable);
  EXPECT_EQ(d.mode(), DriverEmulator::Mode::kEnabled);
  // Enabled without a command yet: damped with the driver's own kd (2 at the actuator = 8 at the joint).
  EXPECT_NEAR(d.JointCommand(m).kd, 8.0, 1e-12);
  ASSERT_EQ(d.OnFrame(Command({20.0, 0.6, 0.1, 800.0, 8.0}), m), DriverEmulator::Rx::kImpedance);
  const core::JointCommand c = d.JointCommand(m);
  EXPECT_NEAR(c.q_des, 0.6, 1e-4);
  EXPECT_NEAR(c.qd_des, 0.1, 0.01);
  EXPECT_NEAR(c.tau_ff, 20.0, 0.05);
  EXPECT_NEAR(c.kp, 800.0, 0.3);
  EXPECT_NEAR(c.kd, 8.0, 0.01);
  // The reply carries 2 q_jd, tau_jd / 2 and the motor-mode bit.
  m.q = 0.55;
  m.tau = 30.0;
  const sc::CanFrame r = d.MakeReply(m, true, true, 0);
  EXPECT_EQ(r.id, sc::ReplyId(4));
  sc::DriverState s;
  ASSERT_EQ(sc::DecodeReply(r.data.data(), r.len, Knee().ranges, 4, &s), sc::ReplyStatus::kOk);
  EXPECT_TRUE(s.enabled);
  EXPECT_NEAR(s.q, 1.1, 1e-4);
  EXPECT_NEAR(s.tau, 15.0, 0.03);
}

TEST(DriverEmulatorTest, CommandTimeoutDropsToDampingUntilTheNextEnable) {
  DriverEmulator d;
  d.Configure(Knee(), 0.02);
  core::JointMeasurement m;
  (void)d.OnFrame(Special(sc::Special::kEnable), m);
  (void)d.OnFrame(Command({5.0, 0.6, 0.0, 800.0, 8.0}), m);
  for (int i = 0; i < 19; ++i) d.OnStep(0.001, false);
  EXPECT_EQ(d.mode(), DriverEmulator::Mode::kEnabled);  // 19 ms without a command
  d.OnStep(0.001, false);
  EXPECT_EQ(d.mode(), DriverEmulator::Mode::kTimedOut);  // 20 ms
  EXPECT_EQ(d.error_flags() & sc::Bit(sc::DriverError::kCommandTimeout), sc::Bit(sc::DriverError::kCommandTimeout));
  core::JointCommand c = d.JointCommand(m);
  EXPECT_EQ(c.kp, 0.0);
  EXPECT_EQ(c.tau_ff, 0.0);
  EXPECT_NEAR(c.kd, 8.0, 1e-12);
  // Latched: a new command does not revive it.
  (void)d.OnFrame(Command({5.0, 0.6, 0.0, 800.0, 8.0}), m);
  d.OnStep(0.001, true);
  EXPECT_EQ(d.JointCommand(m).kp, 0.0);
  EXPECT_NE(d.MakeReply(m, false, false, 0).data[7], 0);
  // Enable clears it.
  (void)d.OnFrame(Special(sc::Special::kEnable), m);
  EXPECT_EQ(d.mode(), DriverEmulator::Mode::kEnabled);
  EXPECT_EQ(d.error_flags(), 0);
  // Commands keep the watchdog quiet.
  for (int i = 0; i < 100; ++i) {
    (void)d.OnFrame(Command({5.0, 0.6, 0.0, 800.0, 8.0}), m);
    d.OnStep(0.001, true);
  }
  EXPECT_EQ(d.mode(), DriverEmulator::Mode::kEnabled);
}

TEST(DriverEmulatorTest, SetZeroMovesTheReportedOriginOnlyWhenDisabled) {
  DriverEmulator d;
  d.Configure(Knee(), 0.02);
  core::JointMeasurement m;
  m.q = 0.4;  // actuator 0.8
  EXPECT_EQ(d.OnFrame(Special(sc::Special::kSetZero), m), DriverEmulator::Rx::kSetZero);
  EXPECT_NEAR(d.zero_offset(), 0.8, 1e-12);
  sc::DriverState s;
  const sc::CanFrame r = d.MakeReply(m, false, false, 0);
  ASSERT_EQ(sc::DecodeReply(r.data.data(), r.len, Knee().ranges, 4, &s), sc::ReplyStatus::kOk);
  EXPECT_NEAR(s.q, 0.0, 1e-4);
  (void)d.OnFrame(Special(sc::Special::kEnable), m);
  m.q = 0.5;
  (void)d.OnFrame(Special(sc::Special::kSetZero), m);
  EXPECT_NEAR(d.zero_offset(), 0.8, 1e-12);  // ignored in motor mode
  // A command at actuator 0 in the zeroed frame is joint 0.4.
  (void)d.OnFrame(Command({0.0, 0.0, 0.0, 100.0, 1.0}), m);
  EXPECT_NEAR(d.JointCommand(m).q_des, 0.4, 1e-4);
}

TEST(DriverEmulatorTest, RejectsMalformedFrames) {
  DriverEmulator d;
  d.Configure(Knee(), 0.02);
  core::JointMeasurement m;
  sc::CanFrame f = Special(sc::Special::kEnable);
  f.len = 7;
  EXPECT_EQ(d.OnFrame(f, m), DriverEmulator::Rx::kMalformed);
  EXPECT_EQ(d.mode(), DriverEmulator::Mode::kDisabled);
}

}  // namespace
}  // namespace strider::busim
