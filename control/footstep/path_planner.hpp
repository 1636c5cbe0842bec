// SPDX-License-Identifier: MIT
// Global route of a goal walk around obstacles: the shortest polyline from the stance to the goal that keeps the
// robot's body and a clearance away from every obstacle's predicted sweep (a visibility graph over points around the
// inflated sweeps, Dijkstra), with a remembered side per obstacle so the route does not flip back and forth.
#pragma once

#include <array>
#include <cstdint>

#include "control/core/messages/obstacle.hpp"
#include "control/core/robot_dims.hpp"
#include "control/core/status.hpp"

namespace strider::footstep {

using Vec2 = Eigen::Vector2d;

inline constexpr int kPathPointsPerObstacle = 16;  ///< graph points around each inflated sweep
inline constexpr int kPathMaxNodes = 2 + core::kMaxObstacles * kPathPointsPerObstacle;
inline constexpr int kPathMaxWaypoints = 24;

/// How much room the route leaves. The robot around its path is a column of the legs' half width up to the hips and
/// of the arms' reach above (the whole-body model of the contact planner, FootstepConfig::body); an obstacle is
/// inflated by the part of the robot it can reach in height, plus the clearance.
struct PathConfig {
  double leg_radius_m = 0.25;    ///< half width of legs and feet about the path: feet at +-0.1, half a foot, a leg
  double leg_height_m = 0.75;    ///< top of the leg column [m]
  double upper_radius_m = 0.38;  ///< torso and arms (elbows 0.36 m out) [m]
  double upper_z_lo_m = 0.70;
  double upper_z_hi_m = 1.35;
  double clearance_m = 0.25;     ///< kept free beyond the robot: the planner's d_th (0.2 m) + a margin [m]
  double prediction_horizon_s = 1.5;  ///< a moving obstacle occupies its constant-velocity sweep over this [s]
  double side_hysteresis_m = 0.6;     ///< keep the remembered side unless the other one is this much shorter [m]
};

/// A route: start, the turning points, goal (W, m).
struct Path {
  bool found = false;          ///< a collision-free route exists
  bool start_blocked = false;  ///< the start lies inside an inflated sweep (the route starts from its edge)
  bool goal_blocked = false;   ///< the goal lies inside an inflated sweep: no route
  int count = 0;
  std::array<Vec2, kPathMaxWaypoints> point{};
  double length_m = 0.0;
  int nodes = 0;               ///< graph size (work: nodes^2 visibility tests at most)
};

/// Bounds of the inputs (PathPlanner::Plan rejects the rest).
bool ValidatePathConfig(const PathConfig& c) noexcept;

/// Route planner with fixed-size workspaces (no heap use). Deterministic: the same sequence of calls gives the same
/// routes and side memory.
class PathPlanner {
 public:
  /// @return kOk or kInvalidInput (a field out of range). @rt init-only
  core::Status Init(const PathConfig& config) noexcept;

  /// The shortest route from `start` to `goal` (W, m) around `obstacles` predicted from their state at
  /// obstacles.t to [t_now, t_now + horizon]. The side each obstacle near the route is passed on is remembered by id;
  /// a route on the other side replaces it only when it is side_hysteresis_m shorter. @rt safe
  Path Plan(const Vec2& start, const Vec2& goal, const core::ObstacleSet& obstacles, double t_now) noexcept;

  /// Times the remembered side of an obstacle changed (a route switched sides). @rt safe
  int side_switches() const noexcept { return side_switches_; }
  /// Remembered side of obstacle id: +1 passed on its left (seen along start -> goal), -1 right, 0 none. @rt safe
  int side(std::uint8_t id) const noexcept;
  /// Forgets the sides (a new goal). @rt safe
  void Reset() noexcept;

 private:
  struct Sweep {  // inflated capsule a -> b
    Vec2 a = Vec2::Zero(), b = Vec2::Zero();
    double radius = 0.0;
    std::uint8_t id = 0;
  };
  struct Barrier {  // a ray the route may not cross (forces a side)
    Vec2 a = Vec2::Zero(), b = Vec2::Zero();
  };
  Path Search(const Vec2& start, const Vec2& goal, int barriers) noexcept;
  bool Visible(const Vec2& p, const Vec2& q, int barriers) const noexcept;
  int SideOf(const Path& path, const Sweep& s, const Vec2& dir) const noexcept;

  PathConfig cfg_;
  bool initialised_ = false;
  int n_sweeps_ = 0;
  std::array<Sweep, core::kMaxObstacles> sweeps_{};
  std::array<Barrier, core::kMaxObstacles> barriers_{};
  std::array<Vec2, kPathMaxNodes> node_{};
  std::array<double, kPathMaxNodes> dist_{};
  std::array<int, kPathMaxNodes> prev_{};
  std::array<bool, kPathMaxNodes> done_{};
  struct SideMemory {
    std::uint8_t id = 0;
    std::int8_t side = 0;
    bool used = false;
  };
  std::array<SideMemory, core::kMaxObstacles> sides_{};
  int side_switches_ = 0;
};

}  // namespace strider::footstep
