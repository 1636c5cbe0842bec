// SPDX-License-Identifier: MIT
// Input of one MPC solve: the measured single-rigid-body state (x_0 of the OCP) and the contact plan to track.
#pragma once

#include <array>

#include "control/core/messages/contact_plan.hpp"
#include "control/core/robot_dims.hpp"
#include "control/core/status.hpp"

namespace strider::mpc {

/// Measured SRBD state, paper eq. 9-12 with the rigid foot of eq. 19 (one sole centre per foot). POD.
struct SrbdState {
  double t = 0.0;                                         ///< time of the measurement [s]
  core::Vec3 r = core::Vec3::Zero();                      ///< CoM position, world W [m]
  Eigen::Vector4d quat_WB = Eigen::Vector4d(0, 0, 0, 1);  ///< base (torso) orientation (x y z w), unit
  core::Vec3 rd = core::Vec3::Zero();                     ///< CoM velocity, W [m/s]
  core::Vec3 w_W = core::Vec3::Zero();                    ///< base angular velocity expressed in W [rad/s]
  std::array<core::Vec3, core::kNumFeet> p_foot{};        ///< sole centres p_WS, W [m]
  std::array<core::Vec3, core::kNumFeet> pd_foot{};       ///< sole velocities, W [m/s]
};

/// Snapshot submitted by the RT loop to the MPC worker (copied through a triple buffer). POD.
struct MpcInput {
  SrbdState state;
  core::ContactPlan plan;
  /// No obstacles around (so no footstep planner in force: walking, the controller's capture rules own the
  /// footholds): the solve weights the trunk's tilt by weights.tilt_open_floor instead of weights.tilt.
  bool open_floor = false;
};

/// Checks a measured state: finite numbers and | |quat_WB| - 1 | <= 0.1 (so a zero-norm quaternion is rejected).
/// Returns kInvalidInput otherwise. @rt safe
core::Status ValidateState(const SrbdState& state) noexcept;

}  // namespace strider::mpc
