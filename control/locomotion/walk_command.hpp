// SPDX-License-Identifier: MIT
// What the walking controller is asked for (a goal pose, a velocity, a stop) and what it reports back: the one
// interface of scenario walks and operator commands to the controller.
#pragma once

#include <cstdint>

#include "control/core/robot_dims.hpp"

namespace strider::locomotion {

/// A walk request. World frame W for goals, the robot's heading frame for velocities.
struct WalkCommand {
  enum class Kind : std::uint8_t {
    kNone = 0,
    kGoal = 1,      ///< walk to `goal` and stand there in double stance
    kVelocity = 2,  ///< walk at `velocity` until the next command (a stop, a goal, a new velocity)
    kStop = 3,      ///< finish the step under way and stand in double stance
  };
  Kind kind = Kind::kNone;
  core::Vec3 goal = core::Vec3::Zero();      ///< kGoal: base x [m], y [m] and heading [rad], W
  core::Vec3 velocity = core::Vec3::Zero();  ///< kVelocity: vx [m/s], vy [m/s] (heading frame), wz [rad/s]
  double step_time_s = 0.75;                 ///< one step (double stance + swing) [s]
  double max_step_length_m = 0.25;           ///< forward distance between consecutive footsteps, at most [m]
  /// kGoal: give up (goal_unreachable) after this many steps; 0: derived from the distance (twice the steps of
  /// turning to face the goal, walking there and turning to its heading, plus 16).
  int max_steps = 0;
  double timeout_s = 0.0;                    ///< kGoal: give up after this long [s]; 0: none
};

/// Where the walk stands.
enum class WalkPhase : std::uint8_t {
  kIdle = 0,      ///< both feet on the ground, no step planned
  kWalking = 1,   ///< a step sequence under way
  kStopping = 2,  ///< the step under way is the last one
};

/// The controller's account of the walk (telemetry, summary.json, the mode machine).
struct WalkStatus {
  WalkPhase phase = WalkPhase::kIdle;
  WalkCommand::Kind active = WalkCommand::Kind::kNone;  ///< the command being executed (kNone when idle)
  std::uint32_t commands = 0;          ///< commands accepted so far
  bool goal_reached = false;           ///< the last goal was reached: idle in double stance within the tolerance
  bool goal_unreachable = false;       ///< the last goal was given up (no safe way, step or time limit)
  core::Vec3 goal = core::Vec3::Zero();  ///< the last goal (x, y, yaw), W
  double goal_distance_m = 0.0;        ///< base (estimated) to the goal, x-y [m]
  double goal_yaw_error_rad = 0.0;     ///< heading error at the goal, wrapped to [-pi, pi] [rad]
  int steps_taken = 0;                 ///< footsteps completed (touchdowns) since start-up
  int goal_steps = 0;                  ///< footsteps of the current / last goal walk
  double walk_end_s = 0.0;             ///< touchdown time of the last planned footstep [s] (inf: none planned)
};

/// Goal tolerance: reached when the estimated base is this close to the goal (x-y) and to its heading.
inline constexpr double kGoalTolerance_m = 0.05;
inline constexpr double kGoalTolerance_rad = 0.1;

}  // namespace strider::locomotion
