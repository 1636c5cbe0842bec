// SPDX-License-Identifier: MIT
// Small forward kinematics over a RobotDescription, used by the simulator to place its bodies (not the
// controller's model library).
#pragma once

#include <array>

#include "control/core/robot_description.hpp"
#include "control/core/robot_dims.hpp"

namespace strider::sim {

/// Pose and velocity of one body's link frame.
struct LinkState {
  core::Transform X_WL;                 ///< link frame L in world
  core::Vec3 w_W = core::Vec3::Zero();  ///< angular velocity, world frame [rad/s]
  core::Vec3 v_W = core::Vec3::Zero();  ///< velocity of L's origin, world frame [m/s]
};

using LinkStates = std::array<LinkState, core::kNumBodies>;

/// Forward kinematics of every body for generalised coordinates in the Pinocchio free-flyer convention
/// (core/frames.hpp). The quaternion in q must be normalised.
/// @param q (dim kNq) configuration; @param v (dim kNv) velocity; @param out link states of the kNumBodies bodies.
/// @rt safe
void ComputeLinkStates(const core::RobotDescription& desc, const core::ConfigVector& q, const core::VelocityVector& v,
                       LinkStates* out) noexcept;

/// Index in desc.collisions of the foot box of each foot (the box on the l/r_ankle_ie body), or -1.
std::array<int, core::kNumFeet> FindFootBoxes(const core::RobotDescription& desc) noexcept;

/// A configuration with the given joint angles, the base upright (identity orientation) above (x, y) and at the
/// height where the lowest corner of the two foot boxes touches z = 0. The knee jp entries are set to jd.
/// @pre both foot boxes exist (FindFootBoxes), else the base is put at z = 1 m.
core::ConfigVector PlaceOnGround(const core::RobotDescription& desc, const core::JointVector& joints, double x = 0.0,
                                 double y = 0.0) noexcept;

/// DESIGN.md §4 nominal stance (hip_fe -0.565, knee jp/jd +0.565, ankle_fe -0.565, shoulder_aa +-0.523,
/// elbow -1.57, all others 0), in joint order.
core::JointVector NominalStanceJoints() noexcept;

}  // namespace strider::sim
