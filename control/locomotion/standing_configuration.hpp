// SPDX-License-Identifier: MIT
// The nominal standing configuration: the robot in its nominal posture with both soles flat on z = 0 and their
// midpoint at the world origin (where the simulators place the robot, and what Controller::Start assumes).
#pragma once

#include "control/core/robot_dims.hpp"
#include "control/model/robot_model.hpp"

namespace strider::locomotion {

/// The robot standing in `posture` (dim kNumActuated) with both soles flat on z = 0 and their midpoint at the world
/// origin: where strider-sim, strider-busim and strider-jitter place it, and what Controller::Start assumes.
/// Computed in a workspace of its own on the program's model. @throws core::ConfigError when the model is not
/// initialised or has no l_foot_contact / r_foot_contact frame. @rt init-only
core::ConfigVector NominalStandingConfiguration(const model::RobotModel& model, const core::ActuatedVector& posture);

}  // namespace strider::locomotion
