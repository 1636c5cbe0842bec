// SPDX-License-Identifier: MIT
// The HAL devices over the world: lockstep clock, joint bus round trip and enable state, IMU, obstacle source.
#include "sim_hal/sim_hal.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "firmware/loaders/urdf_loader.hpp"
#include "sim_hal/world/kinematics.hpp"
#include "tests/support/test_paths.hpp"

namespace strider::sim {
namespace {

const core::RobotDescription& Desc() {
  static const core::RobotDescription desc = config::LoadUrdf(strider::test::ModelPath());
  return desc;
}

// Torso welded in the air, no gravity: joints move only when commanded.
WorldConfig Hanging() {
  WorldConfig c;
  c.fixed_base = true;
  c.gravity_W = core::Vec3::Zero();
  return c;
}

TEST(SimHalTest, LockstepClockStepsTheWorldExactlyToTheDeadline) {
  World w(Desc(), Hanging());
  SimHal sim(w);
  hal::Clock& clock = sim.hal().clock;
  EXPECT_EQ(clock.now_ns(), 0);
  clock.SleepUntil(12'000'000);
  EXPECT_EQ(clock.now_ns(), 12'000'000);
  EXPECT_EQ(w.time_ns(), 12'000'000);
  EXPECT_EQ(w.step_count(), 12);
  clock.SleepUntil(5'000'000);  // in the past: no step
  EXPECT_EQ(w.step_count(), 12);
  clock.SleepUntil(12'000'000);  // now: no step
  EXPECT_EQ(w.step_count(), 12);
  clock.SleepUntil(13'500'000);  // between steps: the next step boundary
  EXPECT_EQ(clock.now_ns(), 14'000'000);
  EXPECT_EQ(sim.clock().failed_steps(), 0);
}

TEST(SimHalTest, ClockFollowsAConfiguredStep) {
  WorldConfig c = Hanging();
  c.step_s = 0.00125;  // 800 Hz as in the paper
  World w(Desc(), c);
  SimHal sim(w);
  sim.clock().SleepUntil(1'000'000'000);
  EXPECT_EQ(sim.clock().now_ns(), 1'000'000'000);
  EXPECT_EQ(w.step_count(), 800);
}

TEST(SimHalTest, JointBusWriteReadRoundTrip) {
  World w(Desc(), Hanging());
  SimHal sim(w);
  hal::Hal hal = sim.hal();
  ASSERT_EQ(hal.joints.Enable(), core::Status::kOk);
  core::JointCommandSet cmd;
  cmd.joint[24] = core::JointCommand{0.1, 0.0, 0.0, 0.0, 0.0};   // neck: 0.1 N m feed-forward
  cmd.joint[3] = core::JointCommand{0.0, 0.4, 0.0, 200.0, 5.0};  // left knee (jd)
  ASSERT_EQ(hal.joints.Write(cmd), core::Status::kOk);
  hal.clock.SleepUntil(500'000'000);
  core::JointSample s;
  ASSERT_EQ(hal.joints.Read(&s), core::Status::kOk);
  const GroundTruth gt = w.ground_truth();
  EXPECT_DOUBLE_EQ(s.t, 0.5);
  for (int a = 0; a < core::kNumActuated; ++a) {
    const int j = core::kActuatedJoint[static_cast<std::size_t>(a)];
    EXPECT_EQ(s.joint[static_cast<std::size_t>(a)].q, gt.q[7 + j]) << a;
    EXPECT_EQ(s.joint[static_cast<std::size_t>(a)].qd, gt.v[6 + j]) << a;
    EXPECT_EQ(s.joint[static_cast<std::size_t>(a)].age_cycles, 0u);
    EXPECT_EQ(s.joint[static_cast<std::size_t>(a)].error_flags, 0);
  }
  EXPECT_NEAR(s.joint[24].tau, 0.1, 1e-12);
  EXPECT_GT(s.joint[24].q, 0.1);         // the head turned under the feed-forward
  EXPECT_NEAR(s.joint[3].q, 0.4, 1e-3);  // the knee reached its target (no load without gravity)
  EXPECT_NEAR(gt.knee_jp[0], gt.knee_jd[0], 1e-4);
}

TEST(SimHalTest, DisabledBusRefusesWritesAndDisableGoesLimp) {
  World w(Desc(), Hanging());
  SimHal sim(w);
  core::JointCommandSet cmd;
  cmd.joint[24].tau_ff = 0.1;
  EXPECT_FALSE(sim.joints().enabled());
  EXPECT_EQ(sim.joints().Write(cmd), core::Status::kNotInitialised);
  EXPECT_EQ(w.command().joint[24].tau_ff, 0.0);
  ASSERT_EQ(sim.joints().Enable(), core::Status::kOk);
  ASSERT_EQ(sim.joints().Write(cmd), core::Status::kOk);
  EXPECT_EQ(w.command().joint[24].tau_ff, 0.1);
  ASSERT_EQ(sim.joints().Disable(), core::Status::kOk);
  EXPECT_EQ(w.command().joint[24].tau_ff, 0.0);
  EXPECT_EQ(sim.joints().Write(cmd), core::Status::kNotInitialised);
}

TEST(SimHalTest, BadCommandThroughTheBusIsRejected) {
  World w(Desc(), Hanging());
  SimHal sim(w);
  ASSERT_EQ(sim.joints().Enable(), core::Status::kOk);
  core::JointCommandSet cmd;
  cmd.joint[5].kp = -3.0;
  EXPECT_EQ(sim.joints().Write(cmd), core::Status::kInvalidInput);
  EXPECT_NE(std::string(w.last_error()).find("kp"), std::string::npos);
}

TEST(SimHalTest, ImuAndObstacleSourceReadTheWorld) {
  WorldConfig c = Hanging();
  c.num_obstacles = 1;
  c.obstacles[0].size = core::Vec3(0.3, 0, 0);
  c.obstacles[0].start_W = core::Vec3(1.3, 1.5, 0.3);
  c.obstacles[0].stop_W = core::Vec3(1.3, 0.0, 0.3);
  c.obstacles[0].move_start_s = 0.0;
  c.obstacles[0].move_duration_s = 2.0;
  World w(Desc(), c);
  SimHal sim(w);
  hal::Hal hal = sim.hal();
  core::ImuSample imu;
  ASSERT_EQ(hal.imu.Read(&imu), core::Status::kOk);
  EXPECT_EQ(imu.quat_WI, w.imu().quat_WI);

  core::ObstacleSet set;
  ASSERT_EQ(hal.obstacles.Read(&set), core::Status::kOk);
  EXPECT_EQ(set.count, 1);
  set.t = -1.0;
  EXPECT_EQ(hal.obstacles.Read(&set), core::Status::kWouldBlock);  // nothing new: untouched
  EXPECT_EQ(set.t, -1.0);
  hal.clock.SleepUntil(1'000'000'000);
  ASSERT_EQ(hal.obstacles.Read(&set), core::Status::kOk);
  EXPECT_DOUBLE_EQ(set.t, 1.0);
  EXPECT_LT((set.obstacle[0].p_WO - core::Vec3(1.3, 0.75, 0.3)).norm(), 1e-12);
  EXPECT_LT((set.obstacle[0].v_WO - core::Vec3(0.0, -0.75, 0.0)).norm(), 1e-12);
  EXPECT_EQ(set.obstacle[0].shape, core::ShapeType::kSphere);
  ASSERT_EQ(hal.imu.Read(&imu), core::Status::kOk);
  EXPECT_DOUBLE_EQ(imu.t, 1.0);
}

}  // namespace
}  // namespace strider::sim
