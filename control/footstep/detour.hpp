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

/// The retreat of a goal walk's wait (controller `wait`): a moving obstacle is predicted at constant velocity for
/// horizon_s; the region it sweeps is that segment of its centre's path widened by its footprint radius plus
/// margin_m. A robot standing in that region when it starts to wait would be hit stepping in place (the spheres of
/// the wide campaigns stop where the robot stands), so the wait's footsteps go back, away from the walk's heading.
struct RetreatParams {
  /// Off: on the tuning campaign (obstacles_wide_tune) 95 -> 97, on the held-out obstacles_wide_seed11 95 -> 94, and
  /// held-out runs fell before any contact where the default does not (README, "the wait's retreat").
  bool enabled = false;
  /// Beyond the obstacle's footprint radius: the body's reach from the stance midline (~0.3 m: swing foot, knee,
  /// arm, as DetourParams::clearance_m) plus a margin [m].
  double margin_m = 0.4;
  /// Constant-velocity prediction of the sweep [s]. Longer, the retreat also stepped back from slow spheres more
  /// than a second away, against the walk's momentum: with 3 s (the planner's prediction_horizon_s) and with 2 s it
  /// lost runs of obstacles_wide_tune that succeed without it, each time one of them to a fall before any contact
  /// (README).
  double horizon_s = 1.5;
  double max_m = 0.6;      ///< farthest retreat from the midline where the wait starts (four backward steps) [m]
  /// A retreat shorter than this is none (steps in place, at the walk's timing): the sweep's edge is a rough
  /// estimate, and small retreats only changed the timing (obstacles_wide_tune, README) [m].
  double min_m = 0.15;
  /// The wait may start mid-swing (the planner's reply unsafe): the swing under way is moved back only while its
  /// phase is below this (the swing tracker re-plans the x-y path up to its freeze fraction, 0.8) [-].
  double max_swing_phase = 0.6;
  /// The retreat's steps are quicker than the walk's: a step of this long (double stance as the walk's), on the
  /// MPC's node grid (0.075 s: 7 nodes, a 0.375 s swing) [s].
  double step_time_s = 0.525;
};

/// Checks RetreatParams (finite; margin >= 0; horizon, max and step time > 0; 0 <= min <= max; swing phase in
/// [0, 1]). @rt safe
[[nodiscard]] core::Status ValidateRetreat(const RetreatParams& p) noexcept;

/// How far (>= 0, at most p.max_m, in steps of 1 cm) the stance midline `mid` should move back along -heading to
/// leave the sweep (RetreatParams) of every obstacle faster than `min_speed_mps`: 0 when `mid` is outside every
/// sweep or going back would not bring it nearer to leaving one; otherwise the shortest distance that leaves them
/// all, or when none within max_m does, the one that leaves the robot least deep inside; 0 when that is below
/// min_m. @rt safe
double SweepRetreat(const RetreatParams& p, const Eigen::Vector2d& mid, double heading,
                    const core::ObstacleSet& obstacles, double min_speed_mps) noexcept;

}  // namespace strider::footstep
