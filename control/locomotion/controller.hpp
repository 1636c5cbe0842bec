// SPDX-License-Identifier: MIT
// The per-tick control pipeline, backend-agnostic: estimator -> footstep planner -> MPC snapshot / newest plan ->
// reference interpolation -> whole-body QP -> joint impedance command. Also the damping and standing commands.
#pragma once

#include <array>
#include <cstdint>

#include "control/core/messages/contact_plan.hpp"
#include "control/core/messages/joint_io.hpp"
#include "control/core/messages/mpc_plan.hpp"
#include "control/core/messages/obstacle.hpp"
#include "control/core/messages/robot_state.hpp"
#include "control/core/robot_description.hpp"
#include "control/estimation/state_estimator.hpp"
#include "control/footstep/footstep_optimiser.hpp"
#include "control/footstep/goal_gait.hpp"
#include "control/footstep/nominal_plan.hpp"
#include "control/model/robot_model.hpp"
#include "control/mpc/mpc_config.hpp"
#include "control/mpc/mpc_input.hpp"
#include "control/wbc/standing_controller.hpp"
#include "control/wbc/whole_body_controller.hpp"
#include "control/locomotion/controller_params.hpp"
#include "control/locomotion/mpc_client.hpp"
#include "control/locomotion/planner_client.hpp"
#include "control/locomotion/swing_tracker.hpp"
#include "control/locomotion/walk_command.hpp"

namespace strider::locomotion {

/// One tick of measurements.
struct TickInput {
  double t = 0.0;
  const core::JointSample* joints = nullptr;
  const core::ImuSample* imu = nullptr;
  const core::ObstacleSet* obstacles = nullptr;
  const core::RobotState* truth = nullptr;  ///< when set, replaces the estimator (comparison runs only)
};

/// What the last tick did, for the log and the safety supervisor.
struct Telemetry {
  core::RobotState state;  ///< estimated (or ground truth) state used by the controller
  core::Vec3 com = core::Vec3::Zero();
  core::Vec3 com_ref = core::Vec3::Zero();
  std::array<core::Vec3, core::kNumFeet> foot{};
  std::array<core::Vec3, core::kNumFeet> foot_ref{};
  std::array<bool, core::kNumFeet> stance{true, true};
  std::array<core::Vec3, core::kNumFeet> foot_force{};
  std::uint64_t mpc_seq = 0;
  double mpc_age_s = 0.0;
  int wbc_iterations = 0;
  core::Status wbc_status = core::Status::kNotInitialised;
  core::Status planner_status = core::Status::kNotInitialised;
  bool planner_ran = false;
  bool planner_safe = true;
  std::uint32_t planner_side_switches = 0;  ///< the planner's side switches so far (FootstepResult::side_switches)
  std::uint32_t detour_routes = 0;          ///< goal-walk touchdowns whose footsteps follow a detour route
  std::uint32_t detour_side_switches = 0;   ///< the detour gave up a remembered side (DetourMemory::side_switches)
  std::uint32_t wait_steps = 0;             ///< goal-walk touchdowns after which the footsteps were steps in place
  std::uint32_t retreats = 0;               ///< ... of those (a retreat may also start mid-swing), steps back
  double retreat_max_m = 0.0;               ///< the largest retreat planned (SweepRetreat) [m]
  double planner_clearance_m = 0.0;
  int planner_iterations = 0;
  bool mpc_submitted = false;  ///< a snapshot was handed to the MPC this tick
  bool mpc_completed = false;  ///< a solve's result arrived this tick (lockstep: a solve ran): mpc_solve_ms is new
  std::uint32_t plan_seq = 0;
  // Wall-clock figures of the last tick (not deterministic).
  double planner_us = 0.0;    ///< footstep planner: Submit + Latest (inline: the whole solve when one ran)
  bool planner_reply = false;    ///< a planner reply arrived this tick
  bool planner_stale_reply = false;  ///< ... and was for an earlier walk (dropped)
  double planner_solve_us = 0.0;     ///< that reply's solve time (wall clock, in whichever thread solved it)
  double mpc_call_us = 0.0;   ///< MpcClient::Submit + Latest (lockstep: the whole solve when one ran)
  double mpc_inline_us = 0.0;   ///< of which solving in this thread (lockstep's stand-in for the MPC thread)
  double planner_inline_us = 0.0;  ///< of planner_us, solving in this thread (lockstep's stand-in for its thread)
  double mpc_inline_cpu_us = 0.0;      ///< mpc_inline_us as thread CPU time
  double planner_inline_cpu_us = 0.0;  ///< planner_inline_us as thread CPU time
  double mpc_solve_ms = 0.0;  ///< wall-clock time of the solve whose result arrived this tick (mpc_completed)
  int mpc_iterations = 0;     ///< its Ipopt iterations
  std::uint32_t capture_adjustments = 0;  ///< snapshots at which the capture-point adjustment moved footholds
  double capture_shift_max_m = 0.0;       ///< largest first-foothold shift so far [m]
  std::uint32_t capture_advances = 0;     ///< of those, snapshots that also brought the touchdowns earlier
  double capture_advance_max_s = 0.0;     ///< largest touchdown advance so far [s]
  std::uint32_t capture_lateral = 0;      ///< snapshots at which the lateral DCM margin moved a foothold out
  double capture_lateral_max_m = 0.0;     ///< its largest shift [m]
  std::uint32_t capture_viability = 0;    ///< MPC snapshots at whose tick the DCM viability rule moved a foothold
  double capture_viability_max_m = 0.0;   ///< its largest shift [m]
  std::uint32_t capture_viability_advances = 0;  ///< snapshots whose touchdowns came earlier for viability
};

class Controller {
 public:
  using Planner = footstep::FootstepOptimiser<core::kMaxContacts, core::kMaxObstacles>;

  /// Sizes everything and validates. `planner`: where the footstep planner runs (nullptr: an InlinePlanner owned by
  /// the controller, solved inside the tick). @throws core::ConfigError naming the parameter. @rt init-only
  void Init(const core::RobotDescription& desc, const ControllerParams& params, MpcClient* mpc,
            PlannerClient* planner = nullptr);

  /// Initialises the estimator from the first measurement: the robot stands with both soles on z = 0, the world
  /// origin is below the midpoint of the soles, x along the heading. @rt init-only
  core::Status Start(const TickInput& in);

  /// Builds the nominal walk (footsteps from the current stance) to be executed from `walk.start_s`. @rt init-only
  core::Status SetWalk(const footstep::NominalParams& walk);
  /// Same, deferred to Start() (the stance is measured there). Validates the parameters now.
  /// @throws core::ConfigError naming the walk parameter. @rt init-only
  void ScheduleWalk(const footstep::NominalParams& walk);

  /// A goal walk to be commanded at `start_s` (a scenario's `walk: {goal: ...}`): Command(walk, t) at the first
  /// Walk() tick with t >= start_s. Validated when commanded. @rt init-only
  void ScheduleGoal(const WalkCommand& walk, double start_s);

  /// A walk request from the operator or a scenario's timed commands, at time t [s]. kGoal and kVelocity start
  /// from double stance; kStop ends the walk at the next touchdown. Returns kOk (accepted), kInvalidInput (a field
  /// out of range: non-finite, step time without a single-stance node, goal farther than the plan can hold) or
  /// kWouldBlock (not now: a velocity command while walking, a goal during a velocity walk). A goal during a goal
  /// walk replaces the goal from the next touchdown on. @rt safe
  core::Status Command(const WalkCommand& command, double t) noexcept;
  /// The walk as the controller sees it (updated every Walk() tick). @rt safe
  const WalkStatus& walk_status() const noexcept { return walk_status_; }

  /// Estimation only (every tick, every mode). @rt safe
  core::Status Estimate(const TickInput& in) noexcept;

  /// kp = 0, kd > 0, tau_ff = 0. @rt safe
  void Damping(core::JointCommandSet* cmd) const noexcept;
  /// Standing controller, posture ramped from `from` to the nominal posture by alpha in [0, 1]. @rt safe
  core::Status Stand(double alpha, const core::ActuatedVector& from, core::JointCommandSet* cmd) noexcept;
  /// Planner + MPC + WBC. @rt safe
  core::Status Walk(const TickInput& in, core::JointCommandSet* cmd) noexcept;

  const Telemetry& telemetry() const noexcept { return tel_; }
  const core::ContactPlan& nominal_plan() const noexcept { return nominal_; }
  const core::ContactPlan& planned_plan() const noexcept { return planned_; }
  const footstep::FootstepResult& planner_result() const noexcept { return planner_result_; }
  const ControllerParams& params() const noexcept { return p_; }
  const core::ActuatedVector& measured_q() const noexcept { return q_meas_; }
  /// The robot model (constant after Init). @rt safe
  const model::RobotModel& model() const noexcept { return model_; }
  const SwingTracker& swing() const noexcept { return swing_; }
  const wbc::WholeBodyController& wbc() const noexcept { return wbc_; }
  /// Time of the last footstep touchdown of the walk (inf when not walking).
  double walk_end_s() const noexcept;

 private:
  core::Status UpdateModelFromState() noexcept;
  void UpdateWalkStatus(double t) noexcept;
  void KinematicInput(const TickInput& in, estimation::EstimatorInput* est_in) noexcept;
  void FillReference(double t, const core::MpcPlan* plan, wbc::WbcReference* ref) noexcept;
  mpc::SrbdState SnapshotState(double t) noexcept;
  void CommitFoothold(int foot, double t, const core::Vec3& p_WS) noexcept;
  /// The stance-midpoint pose that puts the base at `base_goal` (x, y, yaw). @rt safe
  core::Vec3 StanceGoal(const core::Vec3& base_goal) const noexcept;
  /// Rebuilds nominal_ as the two-contact standing plan [left, right] at the measured soles (their last headings).
  void ResetStance() noexcept;
  /// Goal walk: regenerates the footsteps after the touchdown of `foot` at t toward the goal (goal_gait.hpp).
  void ContinueGoalWalk(int foot, double t) noexcept;
  /// Makes `plan` (from the stance that just landed) the nominal and planned sequence of the goal walk. @rt safe
  void AdoptGoalPlan(core::ContactPlan plan) noexcept;
  /// Mid-swing, when the planner finds no safe plan and the stance stands in a moving obstacle's sweep: the wait
  /// starts now, its steps (the swing under way first) going back out of the sweep (RetreatPlan). @rt safe
  void RetreatMidSwing(double t) noexcept;
  /// The wait's retreat from the stance midline `mid` between contacts a and b (SweepRetreat along their midline
  /// heading): the distance back (0: none), and *d the midline's whole move. @rt safe
  double SweepBack(const core::Contact& a, const core::Contact& b, const Eigen::Vector2d& mid,
                   Eigen::Vector2d* d) const noexcept;
  /// A wait's plan begins (at a touchdown or, retreating, mid-swing): counts it, adopts `plan`. @rt safe
  void BeginWaitStep(const core::ContactPlan& plan, double back) noexcept;
  /// The goal gait for a wait's steps: the retreat's step time when going back (back > 0). @rt safe
  footstep::GoalGaitParams RetreatGait(double back) const noexcept;
  /// An obstacle moving faster than detour.max_speed_mps within wait_near_m of p (its footprint's edge). @rt safe
  bool MovingObstacleNear(const Eigen::Vector2d& p) const noexcept;
  /// Ends the walk at the first touchdown after t (kStop, heartbeat loss, goal given up).
  void StopAtNextTouchdown(double t) noexcept;
  /// Push recovery: moves the next footholds by the DCM error against the MPC's reference (capture_step.hpp).
  void AdjustForCapture(double t) noexcept;
  /// DCM viability (capture_step.hpp AdjustForViability) on planned_ while the footstep planner is in force (and on
  /// the open floor with capture.viability_open_floor); true when a foothold moved. Re-derived from planned_ at every
  /// tick, so a planner reply cannot undo it, except within capture.min_lead_s of touchdown, where the rule no longer
  /// acts: a reply then gives the MPC the planner's position again, while the swing target is already frozen (the
  /// swing tracker's last 20 % of the swing).
  bool ApplyViability(double t) noexcept;

  ControllerParams p_;
  MpcClient* mpc_ = nullptr;
  std::uint64_t mpc_completed_ = 0;  ///< mpc_->completed() at the last tick
  model::RobotModel model_;
  model::RobotData kin_{model_};   // the estimator's leg kinematics (base at the origin, at rest)
  model::RobotData data_{model_};  // the estimated state: standing and whole-body control, MPC snapshots, references
  wbc::StandingController stand_;
  wbc::WholeBodyController wbc_;
  estimation::StateEstimator estimator_;
  InlinePlanner inline_planner_;
  PlannerClient* planner_ = nullptr;
  footstep::FootstepResult planner_result_{};
  PlannerRequest planner_request_{};      ///< filled in place (a few kB)
  std::uint64_t planner_request_id_ = 0;  ///< last request submitted
  std::uint64_t planner_reply_id_ = 0;    ///< last reply taken
  std::uint32_t walk_seq_ = 0;            ///< bumped by every new walk or stop: older planner replies are void
  int left_sole_ = -1, right_sole_ = -1, torso_ = -1;

  bool walk_scheduled_ = false;
  footstep::NominalParams scheduled_walk_{};
  core::ContactPlan nominal_{};
  core::ContactPlan planned_{};
  bool walking_ = false;
  WalkStatus walk_status_;
  // Goal walk (WalkCommand::Kind::kGoal): regenerated at every touchdown until the goal, the step or time limit.
  bool planner_in_force_ = false;  ///< obstacles present: planned_ is the planner's, not a copy of nominal_
  bool have_ref_xi_ = false;
  Eigen::Vector2d ref_xi_ = Eigen::Vector2d::Zero();  ///< the MPC reference's DCM at the last tick [m]
  /// The last tick's MPC plan evaluated at the next two movable touchdowns (lateral DCM margin).
  std::array<footstep::PredictedDcm, 2> td_dcm_{};
  int td_dcm_count_ = 0;
  bool goal_walk_ = false;
  core::Vec3 stance_goal_ = core::Vec3::Zero();  ///< the goal as a stance-midpoint pose (base goal + base offset)
  Eigen::Vector2d base_to_stance_B_ = Eigen::Vector2d::Zero();  ///< standing: stance midpoint - base, base frame
  footstep::GoalGaitParams goal_gait_{};
  core::ObstacleSet obstacles_{};          ///< the last tick's obstacles while walking (the detour's input)
  footstep::DetourMemory detour_memory_{};  ///< the detour's side per obstacle, kept over one goal walk
  int waits_in_row_ = 0;                    ///< consecutive step-in-place plans (ContinueGoalWalk)
  bool waiting_ = false;                    ///< the footsteps are steps in place
  bool walk_plan_unsafe_ = false;           ///< the planner's last reply for the current sequence was unsafe
  WalkCommand goal_cmd_{};
  double goal_t0_ = 0.0;          ///< time the goal was accepted [s]
  int goal_steps_at_start_ = 0;   ///< walk_status_.steps_taken then
  int goal_max_steps_ = 0;        ///< the step limit in force (the command's, or derived from the distance)
  bool goal_scheduled_ = false;
  WalkCommand scheduled_goal_{};
  double scheduled_goal_s_ = 0.0;
  double next_mpc_t_ = 0.0;
  std::uint64_t tick_ = 0;

  core::ActuatedVector q_meas_ = core::ActuatedVector::Zero();
  core::ActuatedVector qd_meas_ = core::ActuatedVector::Zero();
  core::RobotState state_;
  SwingTracker swing_;
  core::JointCommandSet last_cmd_{};
  bool have_last_cmd_ = false;
  wbc::WbcOutput wbc_out_;
  bool wbc_force_valid_ = false;  ///< wbc_out_.foot_force is last tick's commanded contact force
  Telemetry tel_;
};

}  // namespace strider::locomotion
