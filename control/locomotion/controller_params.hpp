// SPDX-License-Identifier: MIT
// Every tunable of the walking pipeline (estimator, planner, MPC, WBC, standing and damping commands) in one struct;
// the defaults are the tuned values, firmware/loaders/params.hpp fills the model-derived ones and a YAML file
// overrides them.
#pragma once

#include "control/core/robot_dims.hpp"
#include "control/estimation/state_estimator.hpp"
#include "control/footstep/capture_step.hpp"
#include "control/footstep/detour.hpp"
#include "control/footstep/footstep_optimiser.hpp"
#include "control/locomotion/mpc_client.hpp"
#include "control/locomotion/planner_client.hpp"
#include "control/mpc/mpc_config.hpp"
#include "control/wbc/standing_controller.hpp"
#include "control/wbc/whole_body_controller.hpp"

namespace strider::locomotion {

/// Every tunable of the pipeline. Defaults are the tuned values; a YAML file overrides them.
struct ControllerParams {
  double rate_hz = 1000.0;
  core::ActuatedVector posture = core::ActuatedVector::Zero();  ///< nominal stance (DESIGN §4), actuated order
  double stand_ramp_s = 1.0;
  wbc::StandingConfig stand;
  core::ActuatedVector damping_kd = core::ActuatedVector::Constant(2.0);
  wbc::WbcConfig wbc;
  estimation::EstimatorConfig estimator;
  mpc::MpcConfig mpc;
  MpcLatencyModel mpc_latency;   ///< lockstep: a plan is visible L(work) after its solve starts
  double mpc_stale_s = 0.3;      ///< a plan older than this is stale: hold it, then damp
  footstep::FootstepConfig planner;
  int planner_period_ticks = 10; ///< planner request period while obstacles are present
  PlannerLatencyModel planner_latency;  ///< lockstep: a planner reply is visible L(work) after its solve starts
  double swing_height_m = 0.08;
  double swing_sink_m = 0.01;    ///< swing reference ends this far below the surface
  double swing_freeze_fraction = 0.8;  ///< the touchdown target is frozen for the last 20 % of a swing
  /// A mid-swing retarget adds at most this x-y acceleration [m/s^2] (<= 0: unbounded, the default: a bound of 20
  /// cost a held-out run and fixed none; README).
  double swing_retarget_accel_mps2 = 0.0;
  /// The MPC's foothold replaces the planner's swing target only within sqrt(2) mpc.foothold_box_m + 2 cm of it
  /// (farther, the MPC plan was solved for an earlier target; swing_tracker.hpp). false: always (the former rule).
  bool swing_mpc_foothold_check = true;
  /// The MPC's foothold is moved into the leg's reach (capture.reach: DRACO3's) of the other foot's contact before it:
  /// the MPC bounds a foothold to a box around its target only (swing_tracker.hpp).
  bool swing_clamp_to_reach = true;
  /// Push recovery: capture-point step adjustment at every MPC snapshot (capture_step.hpp); omega is derived from
  /// mpc.com_height at Init.
  bool capture_enabled = true;
  footstep::CaptureParams capture;
  /// Goal walks: route around a standing obstacle that blocks the way to the goal (detour.hpp), regenerated with
  /// the footsteps at every touchdown.
  bool detour_enabled = true;
  footstep::DetourParams detour;
  /// Goal walks: when the planner's reply for the walk's footsteps is unsafe while an obstacle within wait_near_m
  /// moves (faster than detour.max_speed_mps), the footsteps after the next touchdown are steps in place until every
  /// such obstacle has stopped, at most wait_max_steps in a row; then the walk goes on (around a standing obstacle
  /// by the detour).
  bool wait_enabled = true;  // on: seed 1 99 with 0 falls against 99 with 1 (README)
  int wait_max_steps = 8;
  double wait_near_m = 2.5;
  /// ... and, with retreat.enabled (off by default), a wait that starts inside a moving obstacle's predicted sweep
  /// steps back out of it, starting mid-swing when the planner's reply turns unsafe (detour.hpp).
  footstep::RetreatParams retreat;
  /// Goal walks: the sideways midline step of the foot stepping out (GoalGaitParams::max_sideways_out_m) [m].
  double goal_sideways_out_m = 0.06;
};

}  // namespace strider::locomotion
