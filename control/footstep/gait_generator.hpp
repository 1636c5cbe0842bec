// SPDX-License-Identifier: MIT
// Goal-directed nominal contact sequences: from the contacts already fixed, the footsteps toward a goal pose (along a
// route around obstacles, turning where that is shorter than side-stepping) or at a commanded velocity, with the
// gait timing of the MPC (paper Fig. 4), each step checked against the leg's kinematic limits.
#pragma once

#include <cstdint>

#include "control/core/messages/contact_plan.hpp"
#include "control/core/robot_dims.hpp"
#include "control/core/status.hpp"
#include "control/footstep/path_planner.hpp"

namespace strider::footstep {

/// Per-step limits of the gait (a step moves the stance centre and heading; a foot lands at the centre +- half the
/// width across the heading) and the kinematic box a step must stay in (in the frame of the stance foot).
struct GaitConfig {
  double step_width_m = 0.2;       ///< lateral distance between the feet [m]
  double max_forward_m = 0.25;     ///< centre advance per step, forward [m] (the walk's max_step_length_m caps it)
  double max_backward_m = 0.10;    ///< per step, backward [m]
  double max_lateral_m = 0.07;     ///< per step, sideways [m]
  double max_turn_rad = 0.30;      ///< heading change per step [rad]
  double turn_in_place_rad = 0.6;  ///< a heading error this large leaves no forward progress in the step [rad]
  double lookahead_m = 0.6;        ///< steer toward the route point this far ahead [m]
  double strategy_hysteresis_steps = 2.0;  ///< keep turning-and-walking or side-stepping unless the other saves this
  double step_time_s = 0.75;       ///< one step: double stance + swing [s]
  double double_stance_s = 0.15;   ///< [s]
  // ---- the kinematic check of every step (StepFeasible), in the frame of the stance foot (x forward, y left).
  double rd_x_min_m = -0.25;       ///< longest backward step [m]
  double rd_x_max_m = 0.40;        ///< longest forward step [m]
  double rd_y_min_m = 0.12;        ///< |y| at least (the soles never overlap: width 0.10 + 0.02) [m]
  double rd_y_max_m = 0.35;        ///< |y| at most (reach used by the walking controller) [m]
  double max_relative_yaw_rad = 0.45;  ///< between the stance foot and the step (hip yaw range +-0.87 rad) [rad]
  double max_swing_m = 0.70;       ///< a foot travels at most this far in one swing (0.6 s) [m]
  double foot_length_m = 0.22;     ///< sole (self-collision check) [m]
  double foot_width_m = 0.10;
  double min_foot_gap_m = 0.02;    ///< the soles stay this far apart [m]
};

/// Returns true when every field is finite and consistent (positive limits, step time above the double stance).
bool ValidateGaitConfig(const GaitConfig& c) noexcept;

/// Why a step fails the kinematic check (kOk: feasible).
enum class StepCheck : std::uint8_t {
  kOk = 0,
  kTooFarForward = 1,
  kTooFarBackward = 2,
  kTooNarrow = 3,     ///< |y| below rd_y_min, or the foot on the wrong side (legs crossed)
  kTooWide = 4,
  kYawChange = 5,
  kSolesOverlap = 6,  ///< the soles are closer than min_foot_gap_m
  kSwingTooLong = 7,
};
const char* ToString(StepCheck c) noexcept;

/// Kinematic check of `step` landing while the other foot stands at `stance`, the step's foot having lifted off from
/// `previous` (its own last contact; nullptr: not checked). @rt safe
StepCheck CheckStep(const GaitConfig& c, const core::Contact& stance, const core::Contact& step,
                    const core::Contact* previous) noexcept;

/// Every contact from index `from` on, against the contact of the other foot before it and its own previous one;
/// returns the first failure and its index (-1 when all pass). @rt safe
StepCheck CheckPlan(const GaitConfig& c, const core::ContactPlan& plan, int from, int* failed_index) noexcept;

/// What the generator is asked for.
struct GaitRequest {
  enum class Kind : std::uint8_t { kGoal = 0, kVelocity = 1, kHold = 2 };
  Kind kind = Kind::kGoal;
  core::Vec3 goal = core::Vec3::Zero();      ///< kGoal: centre x, y [m] and heading [rad], W
  core::Vec3 velocity = core::Vec3::Zero();  ///< kVelocity: vx, vy [m/s] (heading frame), wz [rad/s]
  double max_step_length_m = 0.25;           ///< caps GaitConfig::max_forward_m [m]
  const Path* route = nullptr;               ///< kGoal: the route to follow (nullptr or not found: straight)
  int velocity_horizon_steps = 6;            ///< kVelocity: footsteps planned ahead
  bool wait = false;                         ///< step in place (the way ahead is blocked for now)
  bool starts_left = false;                  ///< from a standstill: which foot steps first
};

/// What the generator did.
struct GaitOutcome {
  core::Status status = core::Status::kOk;
  int new_steps = 0;        ///< footsteps appended after the kept contacts
  bool ends_at_goal = false;  ///< kGoal: the sequence ends in double stance at the goal
  int steps_to_goal = 0;    ///< kGoal: the footsteps the sequence has until the goal (ends_at_goal) or a lower bound
  bool side_stepping = false;  ///< kGoal: the strategy of the first new step (false: turning and walking)
  int shrunk_steps = 0;     ///< steps made shorter (or in place) to pass the kinematic check
};

/// Goal-directed footstep generation. Holds the strategy between calls (hysteresis); otherwise stateless.
class GaitGenerator {
 public:
  /// @rt init-only
  core::Status Init(const GaitConfig& config) noexcept;
  const GaitConfig& config() const noexcept { return cfg_; }

  /// Keeps the contacts [0, keep) of `plan` and appends footsteps from the stance they end in, the first one
  /// touching down at `first_touchdown_s` (on the gait's grid; the caller chooses it: the current plan's time for
  /// contact `keep`, or the start of a new walk). Liftoff times follow from the touchdowns (a foot lifts off one
  /// swing before its next touchdown; the last contact of each foot stays). Contacts that both feet have moved on
  /// from before `t_now` are dropped from the front (the plan is a window). @pre 2 <= keep <= plan->count. @rt safe
  GaitOutcome Generate(const GaitRequest& request, int keep, double first_touchdown_s, double t_now,
                       core::ContactPlan* plan) noexcept;

  /// Forgets the strategy (a new command). @rt safe
  void Reset() noexcept { side_stepping_ = false; have_strategy_ = false; }

 private:
  struct Pose {
    double x = 0.0, y = 0.0, yaw = 0.0;
  };
  Pose Centre(const core::Contact& c) const noexcept;
  core::Contact Place(const Pose& centre, std::uint8_t foot, double t_touchdown) const noexcept;
  bool GoalStep(const GaitRequest& r, const Pose& c, Pose* next, int* remaining) noexcept;
  Pose VelocityStep(const GaitRequest& r, const Pose& c) const noexcept;
  Vec2 Lookahead(const Path& route, const Pose& c) const noexcept;

  GaitConfig cfg_;
  bool initialised_ = false;
  bool side_stepping_ = false;
  bool have_strategy_ = false;
};

/// Drops from the front of `plan` every contact whose foot has a later contact that touched down by t_now (both the
/// first two contacts left are then each foot's current or last contact). @rt safe
void DropPastContacts(double t_now, core::ContactPlan* plan) noexcept;

/// Sets every contact's liftoff from the next touchdown of the same foot (one swing earlier); the last contact of
/// each foot stays down (+inf). @rt safe
void RetimeLiftoffs(double swing_s, core::ContactPlan* plan) noexcept;

}  // namespace strider::footstep
