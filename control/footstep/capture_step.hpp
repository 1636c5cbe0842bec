// SPDX-License-Identifier: MIT
// Capture-point step adjustment (push recovery): moves the next footholds of a contact plan by the deviation of the
// divergent component of motion (DCM, xi = c + c_dot / omega) from the reference, propagated to each touchdown by
// the linear inverted pendulum, within the leg's reach of the contact before each one. What a step cannot take
// (the reach, or a swing too close to touchdown) is carried to the next step, grown by e^(omega T).
#pragma once

#include <Eigen/Core>

#include "control/core/messages/contact_plan.hpp"
#include "control/footstep/goal_gait.hpp"

namespace strider::footstep {

struct CaptureParams {
  double omega = 3.3;           ///< pendulum eigenfrequency sqrt(g / z_CoM) [1/s]
  double gain = 1.0;            ///< fraction of the predicted DCM error the footholds take [-]
  /// DCM errors below this are left to the MPC [m]. Walking undisturbed, the error against the MPC's reference
  /// (model mismatch, a plan 0-75 ms old) oscillates with the gait up to 2.1 cm (walk scenario, every snapshot).
  double deadband_m = 0.03;
  double min_lead_s = 0.12;     ///< a swing this close to touchdown is not moved (its target is frozen) [s]
  int max_steps = 2;            ///< footholds adjusted; later ones translate with the last
  /// The leg's reach for a recovery step (wider than the walking pattern's: DRACO3's kinematic reach).
  StepReach reach{-0.25, 0.40, 0.14, 0.45, 0.6};
};

struct CaptureResult {
  int adjusted = 0;                                  ///< footholds moved (0: error inside the deadband)
  Eigen::Vector2d first_shift = Eigen::Vector2d::Zero();  ///< shift of the first adjusted foothold [m]
  Eigen::Vector2d residual = Eigen::Vector2d::Zero();     ///< DCM error left at the last adjusted touchdown [m]
};

/// Moves the footholds of `plan` touching down after t + min_lead_s by the DCM error `dxi` (measured - reference,
/// at t, x-y in W) as the pendulum grows it to each touchdown, each clamped into `reach` of the contact before it;
/// the remainder carries to the next. Contacts with t_touchdown <= t are never moved. plan->seq is bumped when
/// anything moved. @rt safe
CaptureResult AdjustForCapture(const CaptureParams& p, double t, const Eigen::Vector2d& dxi,
                               core::ContactPlan* plan) noexcept;

}  // namespace strider::footstep
