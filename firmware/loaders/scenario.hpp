// SPDX-License-Identifier: MIT
// Scenario files (YAML, ../shared/DESIGN.md §6): duration, walk, pushes, moving obstacles, goal. Built-ins ship as
// files in firmware/scenarios/.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "control/core/robot_description.hpp"
#include "control/core/robot_dims.hpp"
#include "hal/scripted_operator_link.hpp"

namespace strider::firmware {

struct WalkSpec {
  bool enabled = false;
  int steps = 0;                ///< footsteps
  double step_length_m = 0.2;   ///< forward distance from one footstep to the next (left to right)
  double step_width_m = 0.2;    ///< lateral distance between the feet
  double step_time_s = 0.75;    ///< one step: swing + double stance
  double start_s = 1.0;         ///< when walking starts
  double heading_rad = 0.0;     ///< walking direction in the world (extension; 0 = +x)
  /// Goal form (`walk: {goal: [x, y, yaw], ...}`): walk to this stance pose (W) instead of a step count; the
  /// sequence is regenerated at every touchdown (control/footstep/goal_gait.hpp).
  std::optional<core::Vec3> goal;
  double max_step_length_m = 0.2;  ///< goal form: midline advance per step, at most [m]
  int max_steps = 0;               ///< goal form: give up (goal_unreachable) after this many steps; 0: derived
  double timeout_s = 0.0;          ///< goal form: give up after this long [s]; 0: none
};

struct PushSpec {
  double at_s = 0.0;
  core::Vec3 force_n = core::Vec3::Zero();  ///< world frame, on the torso
  double duration_s = 0.1;
};

/// A shape moving in a straight line from start_xyz to stop_xyz during [move_start_s, move_start_s +
/// move_duration_s], then at rest.
struct ObstacleSpec {
  core::ShapeType shape = core::ShapeType::kSphere;
  core::Vec3 size = core::Vec3::Zero();  ///< sphere (r); vertical cylinder (r, height); box half extents
  core::Vec3 start_xyz = core::Vec3::Zero();
  core::Vec3 stop_xyz = core::Vec3::Zero();
  double move_start_s = 0.0;
  double move_duration_s = 0.0;
};

struct Scenario {
  std::string name;
  std::string source;  ///< file it was read from
  double duration_s = 10.0;
  WalkSpec walk;
  std::vector<PushSpec> pushes;
  std::vector<ObstacleSpec> obstacles;
  std::optional<double> goal_x_m;  ///< goal_reached when the base passes it (along the walking heading)
  /// `end_when_settled_s`: the run ends this long after the walk is over (the robot stands at its goal, or stopped
  /// with goal_unreachable, or is in damping after a fault) with every obstacle at rest; duration_s stays the cap.
  /// Lockstep scenario runs only (no operator commands). Absent: the run lasts duration_s.
  std::optional<double> end_when_settled_s;
  /// Timed operator commands (`commands:`), played in loop time through hal::ScriptedOperatorLink: each entry has
  /// `at_s` and exactly one of `goal: [x, y, yaw]`, `velocity: [vx, vy, wz]`, `stop: true`, `stand: true`,
  /// `estop: true`, `link: lost|restored` (heartbeats stop / resume). Sorted by at_s, at most 64; the bounds of
  /// hal::OperatorLimits. Empty: no operator link (the run is exactly as without the key).
  std::vector<hal::ScriptStep> commands;
};

/// Directory of the built-in scenario files.
std::string BuiltinScenarioDir();

/// Loads a scenario by built-in name ("stand", "walk", "push", "obstacle") or by file path.
/// @throws core::ConfigError naming the file, the key and the allowed range. @rt init-only
Scenario LoadScenario(const std::string& name_or_path);

/// Parses scenario YAML text; `origin` names it in messages.
Scenario ParseScenario(const std::string& yaml, const std::string& origin);

/// Writes a scenario as YAML that ParseScenario reads back to the same values (campaign failure files).
std::string ScenarioToYaml(const Scenario& s);

}  // namespace strider::firmware
