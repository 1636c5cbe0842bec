// SPDX-License-Identifier: MIT
// HAL devices over the simulated world.
#include "sim_hal/sim_hal.hpp"

namespace strider::sim {

core::Status SimJointBus::Read(core::JointSample* out) noexcept {
  *out = world_.joints();
  return core::Status::kOk;
}

core::Status SimJointBus::Write(const core::JointCommandSet& cmd) noexcept {
  if (!enabled_) return core::Status::kNotInitialised;
  return world_.SetCommand(cmd);
}

core::Status SimJointBus::Enable() noexcept {
  enabled_ = true;
  return core::Status::kOk;
}

core::Status SimJointBus::Disable() noexcept {
  enabled_ = false;
  return world_.SetCommand(core::JointCommandSet{});  // zero torque, zero gains: drivers off
}

core::Status SimImu::Read(core::ImuSample* out) noexcept {
  *out = world_.imu();
  return core::Status::kOk;
}

core::Status SimObstacleSource::Read(core::ObstacleSet* out) noexcept {
  const std::int64_t now = world_.time_ns();
  if (now == last_read_ns_) return core::Status::kWouldBlock;
  last_read_ns_ = now;
  *out = world_.obstacle_states(world_.time());
  return core::Status::kOk;
}

void LockstepClock::SleepUntil(std::int64_t t_ns) noexcept {
  while (world_.time_ns() < t_ns)
    if (world_.Step() != core::Status::kOk) ++failed_steps_;
}

}  // namespace strider::sim
