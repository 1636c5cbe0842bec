// SPDX-License-Identifier: MIT
// HAL interfaces: what the RT loop needs from a robot, real or simulated. Backends: hal/socketcan (DRACO3 over
// SocketCAN) and sim_hal (ODE). The controller cannot tell them apart.
#pragma once

#include <cstdint>

#include "control/core/messages/joint_io.hpp"
#include "control/core/messages/obstacle.hpp"
#include "control/core/messages/operator.hpp"
#include "control/core/status.hpp"

namespace strider::hal {

/// The joint drivers (25 actuated joints, actuated order).
class JointBus {
 public:
  virtual ~JointBus() = default;
  /// Newest measurement of every joint; stale joints keep their last value with age_cycles > 0. @rt safe
  virtual core::Status Read(core::JointSample* out) noexcept = 0;
  /// Sends one impedance command per joint. Never blocks. @rt safe
  virtual core::Status Write(const core::JointCommandSet& cmd) noexcept = 0;
  /// Drivers into their active (impedance) mode. @rt init-only
  virtual core::Status Enable() noexcept = 0;
  /// Drivers off (after damping). @rt init-only
  virtual core::Status Disable() noexcept = 0;
};

/// Torso IMU.
class Imu {
 public:
  virtual ~Imu() = default;
  /// @rt safe
  virtual core::Status Read(core::ImuSample* out) noexcept = 0;
};

/// Obstacle positions and velocities (perception, or the simulator's ground truth).
class ObstacleSource {
 public:
  virtual ~ObstacleSource() = default;
  /// kWouldBlock when nothing new arrived (the previous set stays valid). @rt safe
  virtual core::Status Read(core::ObstacleSet* out) noexcept = 0;
  /// The clock's reading at loop time 0 [ns]: RtLoop::Run calls it once, before the first Read(), for sources that
  /// carry measurement stamps into loop time (hal/lcm). Default: nothing to do. @rt init-only
  virtual void SetLoopEpoch(std::int64_t clock_ns) noexcept { (void)clock_ns; }
  /// The source's own verdict on its newest set by its staleness bound (kNever: none yet, or the source has no
  /// bound: the UDP datagrams and the simulator's truth). @rt safe
  virtual core::ObstacleFreshness freshness() const noexcept { return core::ObstacleFreshness::kNever; }
  /// Age of the newest measurement at the last Read() [s]; < 0 when unknown (the loop then uses ObstacleSet::t).
  /// @rt safe
  virtual double age_s() const noexcept { return -1.0; }
};

/// Monotonic time. In lockstep simulation SleepUntil() advances the simulated world to the deadline.
class Clock {
 public:
  virtual ~Clock() = default;
  /// Monotonic time [ns]. @rt safe
  virtual std::int64_t now_ns() const noexcept = 0;
  /// Sleeps (or simulates) until the absolute time t_ns. @rt safe
  virtual void SleepUntil(std::int64_t t_ns) noexcept = 0;
};

/// The devices of one robot, as handed to the RT loop by the composition root (firmware).
struct Hal {
  JointBus& joints;
  Imu& imu;
  ObstacleSource& obstacles;
  Clock& clock;
};

}  // namespace strider::hal
