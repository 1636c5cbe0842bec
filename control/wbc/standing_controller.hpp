// SPDX-License-Identifier: MIT
// Standing controller: model gravity compensation with the weight split between both feet, plus joint impedance to
// a posture. Used for the STAND mode ramp and as the foundation's first closed loop.
#pragma once

#include <array>

#include "control/core/messages/joint_io.hpp"
#include "control/core/robot_dims.hpp"
#include "control/core/status.hpp"
#include "control/model/knee_coupling.hpp"
#include "control/model/robot_model.hpp"

namespace strider::wbc {

struct StandingConfig {
  core::ActuatedVector kp = core::ActuatedVector::Constant(100.0);  ///< [N m/rad], >= 0
  core::ActuatedVector kd = core::ActuatedVector::Constant(2.0);    ///< [N m s/rad], > 0
  core::ActuatedVector tau_limit = core::ActuatedVector::Constant(50.0);  ///< |tau_ff| cap [N m], > 0
  int left_sole_frame = -1;   ///< model frame index of l_foot_contact
  int right_sole_frame = -1;  ///< model frame index of r_foot_contact
};

/// @rt safe after Init.
class StandingController {
 public:
  /// @rt init-only
  core::Status Init(const StandingConfig& config);

  /// Gravity-compensating feed-forward for the current configuration (`data` must be Update()d with it), with the
  /// foot wrenches the least-norm split that balances the base: min |F - F0|^2 s.t. J_b^T F = g_b, F0 = half the
  /// weight on each foot. Then tau = g_a - J_a^T F on the 25 actuated (reduced) coordinates.
  /// @param data the robot model's workspace, Update()d with the current configuration
  /// @param tau_ff out: feed-forward torques, actuated order [N m]
  core::Status ComputeGravityCompensation(model::RobotData& data, core::ActuatedVector* tau_ff) noexcept;

  /// Full command: tau_ff from gravity compensation, q_des = posture, qd_des = 0, configured gains.
  core::Status Compute(model::RobotData& data, const core::ActuatedVector& posture,
                       core::JointCommandSet* cmd) noexcept;

  /// Foot wrenches of the last gravity compensation, world-aligned at the sole frames: [force; moment] per foot.
  const Eigen::Matrix<double, 12, 1>& foot_wrenches() const noexcept { return F_; }

 private:
  StandingConfig cfg_;
  bool ok_ = false;
  model::Matrix6xNv J_;
  Eigen::Matrix<double, 12, 1> F_ = Eigen::Matrix<double, 12, 1>::Zero();
};

}  // namespace strider::wbc
