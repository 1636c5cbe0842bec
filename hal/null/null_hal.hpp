// SPDX-License-Identifier: MIT
// A HAL without a robot: joints that always report a fixed configuration (by default the nominal stance, at rest),
// an IMU at rest with the torso upright, no obstacles, and a manual clock; used by strider-jitter (--hal null) and
// by the mode-machine tests, which also inject read errors and bad measurements through it.
#pragma once

#include <cstdint>

#include "control/core/messages/joint_io.hpp"
#include "control/core/messages/obstacle.hpp"
#include "control/core/robot_description.hpp"
#include "control/core/status.hpp"
#include "hal/joint_bus.hpp"

namespace strider::hal {

/// Joint drivers that report `sample` (and `read_status`) on every Read() and keep the last written command.
/// Not thread-safe: one loop thread. @rt safe
class NullJointBus final : public JointBus {
 public:
  core::Status Read(core::JointSample* out) noexcept override {
    ++reads;
    *out = sample;
    return read_status;
  }
  core::Status Write(const core::JointCommandSet& cmd) noexcept override {
    ++writes;
    last_command = cmd;
    return write_status;
  }
  core::Status Enable() noexcept override {
    enabled = true;
    return core::Status::kOk;
  }
  core::Status Disable() noexcept override {
    enabled = false;
    return core::Status::kOk;
  }

  core::JointSample sample{};                    ///< what Read() reports (actuated order, knee = jd)
  core::Status read_status = core::Status::kOk;  ///< what Read() returns
  core::Status write_status = core::Status::kOk; ///< what Write() returns
  core::JointCommandSet last_command{};          ///< the last Write()
  std::uint64_t reads = 0, writes = 0;
  bool enabled = false;
};

/// An IMU at rest: orientation quat_WI, zero rate, specific force = +g (world z up) expressed in I. @rt safe
class NullImu final : public Imu {
 public:
  core::Status Read(core::ImuSample* out) noexcept override {
    *out = sample;
    return read_status;
  }
  /// IMU frame I with pose X_BI on the base B, base upright (R_WB = identity).
  void SetAtRest(const core::Transform& X_BI, double gravity_mps2 = 9.81) noexcept {
    const core::Quat q_WI(X_BI.R);
    sample.quat_WI = Eigen::Vector4d(q_WI.x(), q_WI.y(), q_WI.z(), q_WI.w());
    sample.w_I.setZero();
    sample.a_I = X_BI.R.transpose() * core::Vec3(0.0, 0.0, gravity_mps2);
  }
  core::ImuSample sample{};
  core::Status read_status = core::Status::kOk;
};

/// No obstacles: Read() returns kWouldBlock after the first (empty) set. @rt safe
class NullObstacleSource final : public ObstacleSource {
 public:
  core::Status Read(core::ObstacleSet* out) noexcept override {
    if (delivered_) return core::Status::kWouldBlock;
    *out = core::ObstacleSet{};
    delivered_ = true;
    return core::Status::kOk;
  }

 private:
  bool delivered_ = false;
};

/// A clock that only moves when told: SleepUntil(t) jumps to t (if later), Advance() adds compute time. Lets tests
/// drive the RT loop deterministically, overruns included. @rt safe
class ManualClock final : public Clock {
 public:
  std::int64_t now_ns() const noexcept override { return now_ns_; }
  void SleepUntil(std::int64_t t_ns) noexcept override {
    ++sleeps;
    last_deadline_ns = t_ns;
    if (t_ns > now_ns_) now_ns_ = t_ns;
  }
  void Advance(std::int64_t dt_ns) noexcept { now_ns_ += dt_ns; }
  std::uint64_t sleeps = 0;
  std::int64_t last_deadline_ns = 0;  ///< argument of the last SleepUntil() [ns]

 private:
  std::int64_t now_ns_ = 0;
};

/// The null robot: joints at `q` (actuated order) at rest, IMU at rest with the base upright.
class NullHal {
 public:
  /// @param desc the robot (for the torso_imu frame; identity when the description has none)
  /// @param q    (dim kNumActuated) joint angles every Read() reports [rad]
  NullHal(const core::RobotDescription& desc, const core::ActuatedVector& q, Clock& clock) noexcept
      : clock_(clock) {
    for (int a = 0; a < core::kNumActuated; ++a) joints.sample.joint[static_cast<std::size_t>(a)].q = q(a);
    const int imu_frame = desc.FindFrame("torso_imu");
    imu.SetAtRest(imu_frame >= 0 ? desc.frames[static_cast<std::size_t>(imu_frame)].X_BF : core::Transform{});
  }
  NullHal(const NullHal&) = delete;
  NullHal& operator=(const NullHal&) = delete;

  Hal hal() noexcept { return Hal{joints, imu, obstacles, clock_}; }

  NullJointBus joints;
  NullImu imu;
  NullObstacleSource obstacles;

 private:
  Clock& clock_;
};

}  // namespace strider::hal
