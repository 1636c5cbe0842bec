// SPDX-License-Identifier: MIT
// Loads the robot model file (URDF) into the fixed-size RobotDescription, validating it against the compiled
// joint table. Init-time only.
#pragma once

#include <string>

#include "control/core/robot_description.hpp"

namespace strider::config {

/// Parses `path` and fills a RobotDescription: fixed links are merged into the moving body they hang from (exact
/// composite inertia), every link becomes a named frame, collision primitives are kept.
/// @throws core::ConfigError naming the file and the link or joint when the file cannot be parsed, a compiled
///         joint is missing or not revolute, the URDF has a movable joint the compiled model does not know, the tree
///         order contradicts the joint table, a mass is not positive, an inertia is not positive definite, a limit
///         is inconsistent, an axis is zero, a geometry is a mesh, or a capacity is exceeded.
/// @rt init-only
core::RobotDescription LoadUrdf(const std::string& path);

/// Same, from URDF text; `origin` names the source in messages.
core::RobotDescription ParseUrdf(const std::string& xml, const std::string& origin);

}  // namespace strider::config
