// SPDX-License-Identifier: MIT
// Floating-base state of the robot (estimated or ground truth), Pinocchio free-flyer convention (core/frames.hpp).
#pragma once

#include "control/core/robot_dims.hpp"

namespace strider::core {

struct RobotState {
  double t = 0.0;                             ///< time of the measurement [s]
  ConfigVector q = ConfigVector::Zero();      ///< p_WB [m], quat_WB (x y z w), joint angles [rad]
  VelocityVector v = VelocityVector::Zero();  ///< v_B [m/s], w_B [rad/s] (base frame), joint rates [rad/s]
  std::array<bool, kNumFeet> foot_contact{};  ///< contact flags used by the estimator (schedule or sensing)
};

}  // namespace strider::core
