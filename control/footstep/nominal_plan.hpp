// SPDX-License-Identifier: MIT
// Nominal (global) contact sequence: alternating left/right footsteps along a straight line (paper Sec. VI, Fig. 4).
#pragma once

#include "control/core/messages/contact_plan.hpp"
#include "control/core/status.hpp"

namespace strider::footstep {

/// Parameters of a straight-line walk. Semantics follow the scenario files (DESIGN §6).
///
/// Geometry (world frame W, z up): the walk starts from the stance pose (start_x_m, start_y_m, start_yaw_rad), the
/// midpoint between the soles and the heading; it goes straight along the heading (any heading). The initial stance
/// has the left sole at +step_width_m/2 and the right sole at -step_width_m/2 across the heading. Footstep k
/// (k = 1..steps) is at step_length_m * k along the heading, so consecutive footsteps are step_length_m apart and a
/// foot's swing is 2 * step_length_m long (the first right swing included). Odd k = left (the first swing foot,
/// Fig. 4), even k = right. Every sole is at height ground_z_m with yaw = start_yaw_rad.
///
/// Timing: step k occupies [start_s + (k-1) T, start_s + k T] with T = step_time_s: first a double stance of
/// double_stance_s (MPC: 2 nodes = 0.15 s), then the swing (T - double_stance_s; MPC: 8 nodes = 0.6 s). Footstep k
/// touches down at start_s + k T and lifts off when its foot swings again, at start_s + (k+1) T + double_stance_s.
/// The initial stance contacts have t_touchdown = -inf; the last two contacts have t_liftoff = +inf.
struct NominalParams {
  double start_x_m = 0.0;        ///< stance midpoint, W [m]
  double start_y_m = 0.0;        ///< stance midpoint, W [m]
  double start_yaw_rad = 0.0;    ///< walking heading = yaw of every foot [rad]
  double ground_z_m = 0.0;       ///< height of the support plane [m]
  int steps = 12;                ///< footsteps after the initial stance, >= 0
  double step_length_m = 0.2;    ///< forward distance between consecutive footsteps [m], |.| <= 1
  double step_width_m = 0.2;     ///< lateral distance between the soles [m], in (0, 1]
  double step_time_s = 0.75;     ///< one step = double stance + swing [s], > 0
  double double_stance_s = 0.15; ///< double-stance part of a step [s], in [0, step_time_s)
  double start_s = 1.0;          ///< time the first step starts [s]
  double swing_height_m = 0.08;  ///< apex of the swing reference [m], >= 0
};

/// Checks every field of `p` against the ranges documented in NominalParams and the plan capacity
/// (steps + 2 <= core::kMaxContacts). Returns kOk, kInvalidInput or kCapacityExceeded. @rt safe
[[nodiscard]] core::Status ValidateNominalParams(const NominalParams& p) noexcept;

/// Fills `out` with the nominal plan of `p` (2 + p.steps contacts, sorted by touchdown, seq left unchanged).
/// On a non-kOk status `out` is not modified. @pre out != nullptr. @rt safe
[[nodiscard]] core::Status GenerateNominalPlan(const NominalParams& p, core::ContactPlan* out) noexcept;

/// Heading [rad] from the start point toward a goal point, both in W [m]; `fallback_yaw_rad` when they coincide.
/// @rt safe
double HeadingToGoal(double start_x_m, double start_y_m, double goal_x_m, double goal_y_m,
                     double fallback_yaw_rad) noexcept;

/// Smallest number of footsteps whose final stance midpoint (between footsteps steps-1 and steps, i.e.
/// (steps - 1/2) * step_length_m ahead) reaches `distance_m` ahead; -1 for non-positive or non-finite input.
/// @rt safe
int StepsToGoal(double distance_m, double step_length_m) noexcept;

}  // namespace strider::footstep
