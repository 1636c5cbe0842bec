// SPDX-License-Identifier: MIT
// Controller parameters: tuned defaults (some derived from the robot model), overridable from a YAML file whose
// keys are validated (unknown key or out-of-range value -> ConfigError naming it).
#pragma once

#include <string>

#include "control/core/robot_description.hpp"
#include "control/locomotion/controller_params.hpp"

namespace strider::firmware {

using locomotion::ControllerParams;

/// The nominal stance of DESIGN.md §4 in actuated order: hip_fe -0.565, knee +0.565 (jd; jp follows),
/// ankle_fe -0.565, shoulder_aa +-0.523, elbow -1.57, all else 0.
core::ActuatedVector NominalPosture();

/// Defaults, with the model-derived values filled in: MPC mass and constant centroidal inertia (the locked inertia
/// about the CoM at the nominal stance, torso axes), torque limits from the URDF efforts. @rt init-only
ControllerParams DefaultParams(const core::RobotDescription& desc);

/// Applies the overrides of a YAML parameter file (every key and its range: README, "Controller parameters").
/// @throws core::ConfigError naming the file, key and allowed range. @rt init-only
void ApplyParamsFile(const std::string& path, ControllerParams* params);
/// The --config flag's help text (strider-sim, strider-fw, strider-jitter).
inline constexpr const char* kConfigFlagHelp =
    "controller parameter overrides (YAML; the keys and their ranges: README, Controller parameters)";
void ApplyParamsYaml(const std::string& yaml, const std::string& origin, ControllerParams* params);

/// The robot as a program starts it: the model and its controller parameters.
struct RobotSetup {
  core::RobotDescription desc;
  ControllerParams params;
};

/// Loads the model file, derives the default parameters from it and applies the overrides of `params_file` ("": none).
/// @throws core::ConfigError naming the file, key and allowed range. @rt init-only
RobotSetup LoadRobotSetup(const std::string& model_file, const std::string& params_file);

}  // namespace strider::firmware
