// SPDX-License-Identifier: MIT
// Obstacles as seen by the controller: shape, size, measured position and velocity.
#pragma once

#include <array>
#include <cstdint>

#include "control/core/robot_description.hpp"
#include "control/core/robot_dims.hpp"

namespace strider::core {

struct ObstacleState {
  std::uint8_t id = 0;
  ShapeType shape = ShapeType::kSphere;
  Vec3 p_WO = Vec3::Zero();  ///< centre [m]
  Vec3 v_WO = Vec3::Zero();  ///< measured velocity [m/s]
  Vec3 size = Vec3::Zero();  ///< sphere (r); vertical cylinder (r, height); box half extents (x, y, z) [m]
};

struct ObstacleSet {
  double t = 0.0;  ///< measurement time [s]
  int count = 0;
  std::array<ObstacleState, kMaxObstacles> obstacle{};
};

}  // namespace strider::core
