// SPDX-License-Identifier: MIT
// The HAL interfaces (hal/joint_bus.hpp) implemented over the simulated world, with a lockstep clock: the
// simulator owns time, and sleeping until a deadline steps the world to it.
#pragma once

#include <cstdint>

#include "hal/joint_bus.hpp"
#include "sim_hal/world/world.hpp"

namespace strider::sim {

/// The 25 simulated joint drivers. Like the hardware drivers they start DISABLED: Write() is refused
/// (kNotInitialised) until Enable(); Disable() puts every driver to zero torque (limp) and refuses writes again.
class SimJointBus final : public hal::JointBus {
 public:
  explicit SimJointBus(World& world) noexcept : world_(world) {}
  /// Measurements of the last world step (always fresh: age_cycles 0). @rt safe
  core::Status Read(core::JointSample* out) noexcept override;
  /// Hands the command to the drivers (held until the next Write). kInvalidInput for a non-finite value or a
  /// negative gain (the previous command stays; World::last_error() names the field), kNotInitialised when
  /// disabled. @rt safe
  core::Status Write(const core::JointCommandSet& cmd) noexcept override;
  /// @rt init-only
  core::Status Enable() noexcept override;
  /// @rt init-only
  core::Status Disable() noexcept override;
  bool enabled() const noexcept { return enabled_; }

 private:
  World& world_;
  bool enabled_ = false;
};

/// The torso IMU. @rt safe
class SimImu final : public hal::Imu {
 public:
  explicit SimImu(World& world) noexcept : world_(world) {}
  core::Status Read(core::ImuSample* out) noexcept override;

 private:
  World& world_;
};

/// Obstacle positions and velocities from the world (exact, at the world's current time). A new set arrives with
/// every world step: kOk on the first Read() and whenever the world time moved since the previous one, else
/// kWouldBlock with *out untouched.
class SimObstacleSource final : public hal::ObstacleSource {
 public:
  explicit SimObstacleSource(World& world) noexcept : world_(world) {}
  /// @rt safe
  core::Status Read(core::ObstacleSet* out) noexcept override;

 private:
  World& world_;
  std::int64_t last_read_ns_ = -1;
};

/// Lockstep clock: now_ns() is the world time; SleepUntil(t_ns) steps the world until its time is >= t_ns, i.e.
/// exactly t_ns when t_ns is a multiple of the world step, else the next step boundary (a step cannot be split).
/// A deadline in the past returns at once.
class LockstepClock final : public hal::Clock {
 public:
  explicit LockstepClock(World& world) noexcept : world_(world) {}
  /// @rt safe
  std::int64_t now_ns() const noexcept override { return world_.time_ns(); }
  /// @rt safe (as World::Step)
  void SleepUntil(std::int64_t t_ns) noexcept override;
  /// Steps that returned something other than kOk (a diverged simulation).
  int failed_steps() const noexcept { return failed_steps_; }

 private:
  World& world_;
  int failed_steps_ = 0;
};

/// All the simulated devices of one World, ready to hand to the RT loop as a hal::Hal.
class SimHal {
 public:
  explicit SimHal(World& world) noexcept : joints_(world), imu_(world), obstacles_(world), clock_(world) {}
  SimHal(const SimHal&) = delete;
  SimHal& operator=(const SimHal&) = delete;

  hal::Hal hal() noexcept { return hal::Hal{joints_, imu_, obstacles_, clock_}; }
  SimJointBus& joints() noexcept { return joints_; }
  SimImu& imu() noexcept { return imu_; }
  SimObstacleSource& obstacles() noexcept { return obstacles_; }
  LockstepClock& clock() noexcept { return clock_; }

 private:
  SimJointBus joints_;
  SimImu imu_;
  SimObstacleSource obstacles_;
  LockstepClock clock_;
};

}  // namespace strider::sim
