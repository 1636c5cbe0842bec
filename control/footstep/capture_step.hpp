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
  // ---- Step-timing adaptation: when the reach leaves DCM error over, the first movable touchdown and everything
  // after it may come earlier by whole MPC nodes (the contact switches stay on the MPC's node grid), so the error
  // grows for less time and the next foot (often the outer one) steps sooner.
  int max_advance_nodes = 3;     ///< at most this many nodes earlier (0: timing fixed) [-]
  double node_s = 0.075;         ///< MPC node length (the controller sets it from the MPC's dt) [s]
  double min_swing_s = 0.3;      ///< no swing shorter than this (liftoff to touchdown) [s]
  double min_double_stance_s = 0.075;  ///< no double stance shorter than this [s]
  /// A swing under way is advanced only while its new phase (t - liftoff) / (touchdown - liftoff) stays below this
  /// (the swing tracker re-plans the x-y path only up to its freeze fraction, 0.8) [-].
  double max_swing_phase = 0.7;
  double min_gain_m = 0.01;      ///< an advance is taken when it lowers the DCM error left over by at least this [m]
  // ---- Lateral DCM margin: the DCM the MPC plan predicts at a foot's touchdown (up to lateral_horizon_s ahead)
  // should not lie far outside that foot. Walking undisturbed the true DCM is 1.0-1.1 cm inside the landing foot
  // (walk scenario), but the plan's prediction half a second ahead is looser: with a trigger of 0 / 2 / 4 cm the
  // undisturbed walk moved footholds 14 / 13 / 10 times (up to 7.7 cm), with 6 cm once. Measured on the push map
  // (the only push campaign, so tuned on it): smallest cell 3.8 -> 5.0 N s, cells >= 8 N s 44 -> 50 of 64. Off by
  // default: in strider-fw over the CAN bus simulation the 4-step walk fell with it (README, push map).
  bool lateral_margin = false;
  double lateral_trigger_m = 0.06;  ///< a foothold moves when the predicted DCM is further out than this [m]
  double lateral_margin_m = 0.02;  ///< ... to this far outside the predicted DCM [m]
  double lateral_horizon_s = 0.5;  ///< only touchdowns this close (the plan's prediction further out is weak) [s]
  // ---- DCM viability (with obstacles around, where the planner owns the footholds and the rules above are off; on
  // the open floor too with viability_open_floor):
  // the DCM the next swing foot meets at its touchdown, predicted by the pendulum from the measured DCM (a double
  // stance: the centre of pressure anywhere between the soles until the liftoff; then on the stance sole, within
  // cop_x_m / cop_y_m of its centre, each chosen to bring the DCM nearest the landing sole), must lie in a box
  // around the landing sole. Walking past obstacles unpushed (obstacles_wide_tune, successful runs, 3 000
  // touchdowns) the measured DCM at touchdown lies 0.074 m behind to 0.028 m ahead of the landing sole and 0.102 m
  // inside to 0.019 m outside it (0.1 / 99.9 %); the pendulum's prediction is looser across the sole than along it
  // (for the undisturbed walk's first steps it puts the DCM up to 0.25 m inside), so the lateral bounds are wide. A
  // foothold whose best-case DCM lies outside moves (with every contact after it) until that DCM is on the box's
  // edge, within `reach` of the contact before it.
  bool viability = true;
  /// Also on the open floor (no obstacles: the capture-footholds rule above acts there). Off: measured on, the push
  /// map rose from 45 to 50 cells >= 8 N s, but the goal walk 4 m behind the robot ended 0.057 m from its goal (README).
  bool viability_open_floor = false;
  /// On the open floor, at every MPC snapshot: step timing for viability (AdjustTimingForViability), an earlier
  /// touchdown when the reach leaves the DCM predicted at the next one beyond the landing sole's outer side.
  bool viability_timing = true;
  /// The timing check's box and centre of pressure differ from the foothold rule's in two fields, and it looks at
  /// the box's outer side only (the DCM away from the other foot: a push the reach cannot follow; the inner side is
  /// loose for the pendulum, and the undisturbed walk's first step crosses it). Across the sole the centre of
  /// pressure stays on the sole's centre line, as in the MPC's line contact (two points along the sole): the
  /// foothold rule's 5 cm either side, grown by the pendulum over half a second, would take 0.2 m off a lateral
  /// error. Chosen on the push map's 8 weakest cells at 8 N s (the tuning grid; none survives without the rule).
  double timing_outside_m = 0.03;  ///< the DCM may be this far outside the landing sole [m]
  double timing_cop_y_m = 0.0;     ///< centre-of-pressure range across the stance sole [m]
  double viability_back_m = 0.10;     ///< the DCM may be this far behind the landing sole's centre [m]
  double viability_front_m = 0.06;    ///< ... this far ahead [m]
  double viability_inside_m = 0.30;   ///< ... this far toward the other foot [m]
  double viability_outside_m = 0.15;  ///< ... this far away from it [m]
  double cop_x_m = 0.08;              ///< centre-of-pressure range along the stance sole (its line-contact points) [m]
  double cop_y_m = 0.05;              ///< ... across it (half the sole's width) [m]
};

/// Result of AdjustForViability.
struct ViabilityResult {
  int contact = -1;                                 ///< the contact moved (-1: none)
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();  ///< its shift (the contacts after it moved by the same) [m]
  double advance_s = 0.0;  ///< AdjustTimingForViability: how much earlier the events from now on come [s]
};

/// DCM viability: when the next contact of `plan` to touch down lands after t + min_lead_s, predicts the DCM at its
/// touchdown from `xi` (measured, x-y, W) by the pendulum: in double stance the centre of pressure anywhere between
/// the soles until the swing foot lifts off, then on the stance sole within cop_x_m / cop_y_m of its centre, each
/// chosen to bring the DCM nearest the landing sole. When even that prediction lies outside the landing sole's
/// viability box, the foothold and every contact after it move so that it lies on the box's edge, clamped into
/// `reach` of the contact before (the heading is kept). plan->seq is bumped when anything moved. @rt safe
ViabilityResult AdjustForViability(const CaptureParams& p, double t, const Eigen::Vector2d& xi,
                                   core::ContactPlan* plan) noexcept;

/// Step timing for DCM viability: when AdjustForViability's foothold, clamped into `reach`, still leaves the DCM
/// predicted at the next touchdown beyond the landing sole's outer side (timing_outside_m away from the other foot)
/// by more than min_gain_m, every contact event after t comes earlier by k = 1 .. max_advance_nodes nodes (the
/// bounds of AdjustForCapture's advance) and the k leaving the DCM nearest that side is taken when it beats no
/// advance by min_gain_m, with its foothold shift (the contacts after it moved by the same). The earlier touchdown
/// meets a smaller DCM error. The centre of pressure's range across the sole is timing_cop_y_m (the other bounds are
/// the foothold rule's); p.viability is not consulted. plan->seq is bumped when anything moved. @rt safe
ViabilityResult AdjustTimingForViability(const CaptureParams& p, double t, const Eigen::Vector2d& xi,
                                         core::ContactPlan* plan) noexcept;

/// The DCM (x-y, W) an MPC plan predicts at the touchdown of contact `contact` of the contact plan.
struct PredictedDcm {
  int contact = -1;
  double t_touchdown = 0.0;  ///< the contact's touchdown when predicted (a moved one is not matched)
  Eigen::Vector2d xi = Eigen::Vector2d::Zero();
};

struct CaptureResult {
  int adjusted = 0;                                  ///< footholds moved (0: error inside the deadband)
  Eigen::Vector2d first_shift = Eigen::Vector2d::Zero();  ///< shift of the first adjusted foothold [m]
  Eigen::Vector2d residual = Eigen::Vector2d::Zero();     ///< DCM error left at the last adjusted touchdown [m]
  double advance_s = 0.0;  ///< how much earlier the movable touchdowns come (step-timing adaptation) [s]
};

/// Moves the footholds of `plan` touching down after t + min_lead_s by the DCM error `dxi` (measured - reference,
/// at t, x-y in W) as the pendulum grows it to each touchdown, each clamped into `reach` of the contact before it;
/// the remainder carries to the next. Step timing: of the advances 0, 1, ..., max_advance_nodes nodes of every
/// contact event after the first movable touchdown's freeze (swings >= min_swing_s, double stances >=
/// min_double_stance_s, a swing under way below max_swing_phase), the one leaving the least error is taken when it
/// beats no advance by min_gain_m. Contacts with t_touchdown <= t are never moved. plan->seq is bumped when anything
/// moved. @rt safe
CaptureResult AdjustForCapture(const CaptureParams& p, double t, const Eigen::Vector2d& dxi,
                               core::ContactPlan* plan) noexcept;

/// Lateral DCM margin: for the first of `pred` (in order) whose DCM lies further out than lateral_trigger_m across
/// its foot's heading (left foot: to the left), moves that foothold out to lateral_margin_m beyond the DCM, clamped
/// into `reach` of the contact before it, and every later contact by the same shift (the later predictions were made
/// for the old foothold: they wait for the next plan). Returns the foothold shift (zero: nothing moved; plan->seq is
/// bumped otherwise). @rt safe
Eigen::Vector2d AdjustForLateralMargin(const CaptureParams& p, const PredictedDcm* pred, int n,
                                       core::ContactPlan* plan) noexcept;

}  // namespace strider::footstep
