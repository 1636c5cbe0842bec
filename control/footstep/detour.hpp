// SPDX-License-Identifier: MIT
// Detour route for a goal walk: when a standing obstacle blocks the straight line from the walk's midline to the
// goal, the way around it as a polyline of waypoints (the tangent from the robot, an arc at the detour radius, the
// tangent to the goal). The goal gait (goal_gait.hpp) walks the polyline facing each waypoint, so a blocked walk
// turns and walks around the obstacle at a distance where the local planner's collision rows stay inactive,
// instead of side-stepping along the planner's d_th boundary (optionally, standing obstacles too close together to
// pass between are gone around as one). Moving obstacles are left to the local planner: their
// stopping place is not known, and the planner predicts their sweep.
#pragma once

#include <array>
#include <cstdint>

#include <Eigen/Core>

#include "control/core/messages/obstacle.hpp"
#include "control/core/status.hpp"

namespace strider::footstep {

inline constexpr int kMaxRoutePoints = 12;

/// A polyline the goal gait walks before heading for the goal (count 0: straight to the goal).
struct Route {
  int count = 0;
  std::array<Eigen::Vector2d, kMaxRoutePoints> p{};
  std::uint8_t obstacle_id = 0;  ///< the obstacle it goes around (count > 0)
  std::int8_t side = 0;          ///< +1: the obstacle stays on the walk's right (clockwise around it); -1: left
  double length_m = 0.0;         ///< from the start to the goal along the route [m]
};

struct DetourParams {
  /// Route radius = the obstacle's horizontal radius + this [m]: the planner's d_th (0.2 m) + the body's reach
  /// from the stance midline toward the obstacle (~0.3 m: swing foot, knee, arm) + a margin, so that the planner's
  /// collision rows stay inactive along the route.
  double clearance_m = 0.6;
  /// Obstacles slower than this are routed around (the others are the local planner's) [m/s].
  double max_speed_mps = 0.05;
  /// Arc waypoint spacing [m] (about one step).
  double spacing_m = 0.25;
  /// The side chosen for an obstacle is kept until the other is shorter by more than this [m].
  double switch_gain_m = 0.5;
  /// Go around standing obstacles whose route discs overlap as one (their enclosing disc). Off: measured no better
  /// on the tuning campaign (seed 1 99 either way), worse on the wide one (README).
  bool merge_overlapping = false;
};

/// Checks DetourParams (finite, positive). @rt safe
[[nodiscard]] core::Status ValidateDetour(const DetourParams& p) noexcept;

/// The side chosen per obstacle id, so that the route does not change sides with the estimate's noise.
struct DetourMemory {
  struct Entry {
    std::uint8_t id = 0;
    std::int8_t side = 0;
  };
  std::array<Entry, core::kMaxObstacles> entry{};
  int count = 0;
  std::uint32_t side_switches = 0;  ///< times a remembered side was given up for the other one
  void Clear() noexcept { *this = DetourMemory{}; }
};

/// Horizontal radius of an obstacle's footprint (sphere, cylinder: r; box: the half-diagonal) [m]. @rt safe
double FootprintRadius(const core::ObstacleState& o) noexcept;

/// The route from `from` to `goal` around the first standing obstacle that blocks the segment between them (the
/// nearest along it) — with `merge_overlapping`, with every standing obstacle whose route disc overlaps it, around
/// the disc enclosing them — on the remembered side or, for a new obstacle, the shorter one. `route->count` 0: nothing
/// blocks, or the goal itself lies inside an obstacle's route radius (the planner and the gait's own give-up rules
/// decide then). `memory` (may be null) keeps the sides; obstacles no longer seen are forgotten. @rt safe
[[nodiscard]] core::Status DetourRoute(const DetourParams& p, const Eigen::Vector2d& from, const Eigen::Vector2d& goal,
                                       const core::ObstacleSet& obstacles, DetourMemory* memory, Route* route) noexcept;

}  // namespace strider::footstep
