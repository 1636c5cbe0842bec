// SPDX-License-Identifier: MIT
// Configuration-space operations of the free-flyer coordinates (q = [p_WB, quat_WB (x y z w), joints]).
#pragma once

#include "control/core/robot_dims.hpp"

namespace strider::model {

/// q (+) dq: moves the base along the constant body twist dq.head<6>() = [v_B, w_B] for unit time (the SE(3)
/// exponential, Lynch & Park "Modern Robotics" §3.3.3) and adds the joint displacements dq.tail<kNumJoints>().
/// Pass dq = v dt to integrate a velocity over dt. The result's quaternion is normalised.
/// @param q configuration (dim kNq, unit quaternion). @param dq displacement (dim kNv, base part in B).
/// @rt safe
core::ConfigVector Integrate(const core::ConfigVector& q, const core::VelocityVector& dq) noexcept;

/// Configuration with the base at p_WB with orientation quat_WB and the given joint angles [rad]. @rt safe
core::ConfigVector MakeConfiguration(const core::Vec3& p_WB, const core::Quat& quat_WB,
                                     const core::JointVector& joints) noexcept;

}  // namespace strider::model
