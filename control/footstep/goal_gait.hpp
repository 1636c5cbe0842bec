// SPDX-License-Identifier: MIT
// Goal-directed contact sequence: footsteps from the current stance to a goal pose (x, y, heading), regenerated at
// every touchdown so that the sequence grows or shrinks with the detours the local planner makes, and every step
// within the leg's reach (kinematic box in the previous contact's frame, bounded yaw change).
#pragma once

#include "control/core/messages/contact_plan.hpp"
#include "control/core/status.hpp"
#include "control/footstep/detour.hpp"

namespace strider::footstep {

/// The leg's reach between consecutive contacts, in the frame of the previous contact (x along its heading, y to
/// its left; mirrored for a right foot after a left one). DRACO3: 0.10 m wide feet, legs 0.9 m long.
struct StepReach {
  double x_min_m = -0.15;   ///< longest backward step
  double x_max_m = 0.30;    ///< longest forward step
  double y_min_m = 0.14;    ///< narrowest stance (|y|): feet 0.10 m wide + 0.04 m gap, so the legs never cross
  double y_max_m = 0.32;    ///< widest stance (|y|)
  double yaw_max_rad = 0.25;  ///< largest heading change between consecutive contacts
};

/// Shape of a goal walk. The walk is a sequence of midline poses P_i (x, y, heading); footstep i stands at P_i,
/// half the step width to its side, with P_i's heading. Far from the goal the midline turns toward the goal point
/// and walks forward (turning is shorter than side-stepping); within `face_goal_within_m` it turns to the goal
/// heading and steps omnidirectionally. The walk ends with both feet beside the goal pose.
struct GoalGaitParams {
  double step_time_s = 0.75;      ///< one step = double stance + swing [s]
  double double_stance_s = 0.15;  ///< [s], in [0, step_time_s)
  double step_width_m = 0.2;      ///< nominal lateral distance between the soles [m]
  double max_forward_m = 0.2;     ///< midline advance per step, forward [m]
  double max_backward_m = 0.1;    ///< ... backward [m]
  double max_sideways_m = 0.06;   ///< ... sideways [m]
  /// ... sideways for the foot on the side it moves to (the left foot, moving left: it steps out, the stance widens;
  /// the other foot's step after it narrows the stance again, by at most max_sideways_m); below max_sideways_m:
  /// max_sideways_m [m].
  double max_sideways_out_m = 0.06;
  double max_turn_rad = 0.2;      ///< midline heading change per step [rad]
  double face_goal_within_m = 0.5;  ///< nearer than this: the goal heading, omnidirectional steps [m]
  double ground_z_m = 0.0;
  /// A stance sole this close to its place beside the goal pose counts as there (the feet land within a few cm of
  /// their targets: without a tolerance the walk would step in place forever) [m], [rad].
  double arrive_tolerance_m = 0.02;
  double arrive_tolerance_rad = 0.03;
  StepReach reach{};
};

/// Checks GoalGaitParams (finite, positive sizes, the nominal step inside the reach). @rt safe
[[nodiscard]] core::Status ValidateGoalGait(const GoalGaitParams& p) noexcept;

/// Result of GoalPlan.
struct GoalPlanInfo {
  int steps = 0;           ///< footsteps generated after the stance
  bool complete = false;   ///< the plan ends at the goal (false: capacity reached; regenerate at a later touchdown)
  int clamped = 0;         ///< footsteps pulled back into the reach box
};

/// Writes to `out` the plan [stance_next, stance_other, footsteps...]: `stance_next` is the contact of the foot that
/// swings first, `stance_other` the other stance contact (their positions and touchdown times are kept, their
/// liftoffs set). Step i (i = 1..) occupies [t0 + (i-1) T, t0 + i T]: a double stance, then the swing; footstep i
/// touches down at t0 + i T. The footsteps go to `goal` = (x, y, heading) in W. At most core::kMaxContacts contacts;
/// the last two have t_liftoff = +inf. Every footstep is inside `reach` of the contact before it (clamped when the
/// stance itself lies outside the nominal pattern, counted in info->clamped). With a `route` (detour.hpp) the
/// midline first walks its waypoints, facing each (a waypoint within one forward step counts as passed), then to
/// the goal as without one. @rt safe
[[nodiscard]] core::Status GoalPlan(const GoalGaitParams& p, const core::Contact& stance_next,
                                    const core::Contact& stance_other, double t0, const core::Vec3& goal,
                                    core::ContactPlan* out, GoalPlanInfo* info, const Route* route = nullptr) noexcept;

/// Writes the plan [stance_next, stance_other, `steps` footsteps in place]: every footstep lands where its foot
/// stands (a step in place, to wait without stopping the walk), with GoalPlan's timing. steps in [2, kMaxContacts -
/// 2]. @rt safe
[[nodiscard]] core::Status StepInPlacePlan(const GoalGaitParams& p, const core::Contact& stance_next,
                                           const core::Contact& stance_other, double t0, int steps,
                                           core::ContactPlan* out) noexcept;

/// StepInPlacePlan's footsteps moved back: footstep i stands where its foot stands, moved by back * min(1, i *
/// |reach.x_min_m| / |back|) (`back`: x-y in W, the midline's whole retreat), each then clamped into `reach` of the
/// contact before it; a footstep the clamp would put ahead of where its foot stands (along -back: a staggered stance
/// outside the reach) steps in place instead. steps and timing as StepInPlacePlan. @rt safe
[[nodiscard]] core::Status RetreatPlan(const GoalGaitParams& p, const StepReach& reach, const core::Contact& stance_next,
                                       const core::Contact& stance_other, double t0, const Eigen::Vector2d& back,
                                       int steps, core::ContactPlan* out) noexcept;

/// Which foot should swing first from a double stance toward `goal`: the foot on the side the walk turns or moves
/// to (left for a goal straight ahead, as the nominal walk). @rt safe
std::uint8_t FirstSwingFoot(const core::Contact& left, const core::Contact& right, const core::Vec3& goal) noexcept;

/// The stance midline's heading between contacts a and b: the mean of their yaws (on the circle). @rt safe
double MidlineYaw(const core::Contact& a, const core::Contact& b) noexcept;

/// How far contact `c` is outside the reach of `prev` (0 inside) [m or rad, the largest excess]. @rt safe
double ReachViolation(const StepReach& r, const core::Contact& prev, const core::Contact& c) noexcept;

/// Moves contact `c` (x-y and yaw) to the nearest point of the reach box of `prev`; true when it had to. @rt safe
bool ClampToReach(const StepReach& r, const core::Contact& prev, core::Contact* c) noexcept;

/// Wraps an angle to [-pi, pi]. @rt safe
double WrapAngle(double a) noexcept;

}  // namespace strider::footstep
