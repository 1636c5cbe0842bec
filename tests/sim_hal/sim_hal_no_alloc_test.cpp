// SPDX-License-Identifier: MIT
// The HAL calls the RT loop makes (joint Read/Write, IMU and obstacle Read, clock now) allocate nothing, and neither
// does the world step once ODE's arenas are warm (standing robot, one obstacle).
#include <gtest/gtest.h>

#include "firmware/alloc_counter/alloc_counter.hpp"
#include "firmware/loaders/urdf_loader.hpp"
#include "sim_hal/sim_hal.hpp"
#include "sim_hal/world/kinematics.hpp"
#include "tests/sim_hal/stand_helper.hpp"
#include "tests/support/test_paths.hpp"

namespace strider::sim {
namespace {

TEST(SimHalNoAllocTest, HalCallsDoNotAllocate) {
  const core::RobotDescription desc = config::LoadUrdf(strider::test::ModelPath());
  WorldConfig cfg;
  cfg.num_obstacles = 1;
  cfg.obstacles[0].size = core::Vec3(0.3, 0, 0);
  cfg.obstacles[0].start_W = core::Vec3(1.3, 1.5, 0.3);
  cfg.obstacles[0].stop_W = core::Vec3(1.3, 0.0, 0.3);
  cfg.obstacles[0].move_duration_s = 2.0;
  World world(desc, cfg);
  SimHal sim(world);
  hal::Hal hal = sim.hal();
  const core::ConfigVector q = PlaceOnGround(desc, NominalStanceJoints());
  ASSERT_EQ(world.SetState(q, core::VelocityVector::Zero()), core::Status::kOk);
  const core::JointCommandSet cmd = standing::StandCommand(desc, q, standing::StandGains());
  ASSERT_EQ(hal.joints.Enable(), core::Status::kOk);
  core::JointSample joints;
  core::ImuSample imu;
  core::ObstacleSet obstacles;
  std::int64_t t = 0;
  for (int i = 0; i < 100; ++i) {  // warm up ODE's arenas
    t += 1'000'000;
    hal.clock.SleepUntil(t);
  }
  std::uint64_t hal_allocs = 0, step_allocs = 0;
  for (int i = 0; i < 3000; ++i) {
    firmware::ScopedAllocCount count;
    (void)hal.joints.Read(&joints);
    (void)hal.imu.Read(&imu);
    (void)hal.obstacles.Read(&obstacles);
    if (hal.joints.Write(cmd) != core::Status::kOk) ADD_FAILURE();
    t = hal.clock.now_ns() + 1'000'000;
    hal_allocs += count.Stop();
    firmware::ScopedAllocCount step_count;
    hal.clock.SleepUntil(t);
    step_allocs += step_count.Stop();
  }
  EXPECT_EQ(hal_allocs, 0u);
  EXPECT_EQ(step_allocs, 0u) << "malloc interposed: " << firmware::AllocCounter::MallocInterposed();
  EXPECT_GT(world.ground_truth().base_height, 0.7);
}

}  // namespace
}  // namespace strider::sim
