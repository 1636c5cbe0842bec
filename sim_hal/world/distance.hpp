// SPDX-License-Identifier: MIT
// Exact distance between convex primitives (sphere, cylinder, box): closed forms where a sphere is involved,
// GJK on the Minkowski difference otherwise. Used for the robot-obstacle clearance.
#pragma once

#include <cstdint>

#include "control/core/robot_description.hpp"

namespace strider::sim {

/// A convex primitive placed in the world.
struct Primitive {
  core::ShapeType type = core::ShapeType::kSphere;
  core::Transform X_WG;                          ///< pose in the world; a cylinder's axis is the local z axis
  double radius = 0.0;                           ///< sphere / cylinder radius [m]
  double half_length = 0.0;                      ///< cylinder half length along local z [m]
  core::Vec3 half_extents = core::Vec3::Zero();  ///< box half extents along local x, y, z [m]

  static Primitive Sphere(const core::Vec3& p_WC, double r);
  static Primitive Cylinder(const core::Transform& X_WG, double r, double length);
  /// @param size full edge lengths along local x, y, z [m]
  static Primitive Box(const core::Transform& X_WG, const core::Vec3& size);
  /// From a robot collision primitive (CollisionDesc convention: box sizes are full lengths) on a body at X_WB.
  static Primitive FromCollision(const core::CollisionDesc& c, const core::Transform& X_WB);

  /// Radius of a sphere about X_WG.p that contains the primitive [m].
  double bounding_radius() const;
};

/// Euclidean distance between the two primitives [m]; 0 when they touch or overlap (no penetration depth).
/// Sphere pairs and sphere-box / sphere-cylinder are closed form (exact); box/cylinder pairs use GJK to a relative
/// tolerance of 1e-10 (polytope pairs converge exactly). @rt safe
double Distance(const Primitive& a, const Primitive& b) noexcept;

/// The GJK path alone (spheres as a point with a radius margin), for any pair; exposed so tests can check it against
/// the closed forms. Same result convention as Distance(). @rt safe
double GjkDistance(const Primitive& a, const Primitive& b) noexcept;

}  // namespace strider::sim
