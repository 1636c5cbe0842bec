// SPDX-License-Identifier: MIT
// Per-joint command and measurement exchanged between the controller and a HAL backend. Actuated order
// (core::kActuatedJoint); the knee entry is the jd coordinate (hardware sees 2x angle, 1/2 torque: the CAN codec
// converts).
#pragma once

#include <array>
#include <cstdint>

#include "control/core/robot_dims.hpp"

namespace strider::core {

/// Joint impedance command as executed by the driver: tau = tau_ff + kp (q_des - q) + kd (qd_des - qd),
/// saturated at the joint torque limit.
struct JointCommand {
  double tau_ff = 0.0;  ///< feed-forward torque [N m]
  double q_des = 0.0;   ///< [rad]
  double qd_des = 0.0;  ///< [rad/s]
  double kp = 0.0;      ///< [N m / rad]
  double kd = 0.0;      ///< [N m s / rad]
};

struct JointCommandSet {
  std::uint64_t cycle = 0;
  std::array<JointCommand, kNumActuated> joint{};
};

struct JointMeasurement {
  double q = 0.0;            ///< [rad]
  double qd = 0.0;           ///< [rad/s]
  double tau = 0.0;          ///< measured (or applied) torque [N m]
  double temperature_c = 0.0;
  std::uint8_t error_flags = 0;   ///< driver error bits (0 = healthy)
  std::uint32_t age_cycles = 0;   ///< cycles since the last fresh reply (0 = fresh this cycle)
};

struct JointSample {
  double t = 0.0;  ///< [s]
  std::array<JointMeasurement, kNumActuated> joint{};
};

/// IMU on the torso (frame I = torso_imu).
struct ImuSample {
  double t = 0.0;
  Eigen::Vector4d quat_WI = Eigen::Vector4d(0, 0, 0, 1);  ///< orientation of I in W, (x y z w)
  Vec3 w_I = Vec3::Zero();                               ///< angular rate in I [rad/s]
  Vec3 a_I = Vec3::Zero();                               ///< specific force (accelerometer) in I [m/s^2]
  std::uint8_t error_flags = 0;
};

}  // namespace strider::core
