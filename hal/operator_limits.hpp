// SPDX-License-Identifier: MIT
// What an accepted operator command or obstacle set satisfies, whatever link it came over (LCM, a scenario's
// scripted commands): the bounds of every field and the time window of the stamps, as pure checks.
#pragma once

#include <cmath>

#include "control/core/messages/obstacle.hpp"
#include "control/core/messages/operator.hpp"

namespace strider::hal {

/// Acceptance bounds. Stamps are compared on the robot's CLOCK_REALTIME: the operator station and perception must
/// be synchronised to it well within the window (same host, or NTP/PTP).
struct OperatorLimits {
  double max_age_s = 0.5;          ///< a command stamped earlier than now - max_age_s is stale [s]
  double max_future_s = 0.25;      ///< a stamp later than now + max_future_s is rejected [s]
  double goal_range_m = 20.0;      ///< |goal x|, |goal y| from the world origin (where the robot started) [m]
  double max_vx_mps = 0.4;         ///< |vx| [m/s]
  double max_vy_mps = 0.2;         ///< |vy| [m/s]
  double max_wz_radps = 0.5;       ///< |wz| [rad/s]
  double obstacle_max_age_s = 0.5; ///< obstacle data older than this (from its measurement stamp) is stale [s]
  double obstacle_range_m = 50.0;  ///< |position| per axis [m]
  double obstacle_max_speed_mps = 5.0;  ///< |velocity| per axis [m/s]
  double obstacle_max_size_m = 5.0;     ///< each size value (radius, height, half extent) in (0, this] [m]
};

namespace detail {
inline constexpr double kPi = 3.14159265358979323846;
inline bool Finite3(double a, double b, double c) noexcept {
  return std::isfinite(a) && std::isfinite(b) && std::isfinite(c);
}
inline bool Zero3(double a, double b, double c) noexcept { return a == 0.0 && b == 0.0 && c == 0.0; }
}  // namespace detail

/// Bounds of a decoded command: kind known, every field finite and inside the limits, the fields its kind does not
/// use exactly 0. kNone when acceptable. @rt safe
inline core::RejectReason CheckCommandFields(const core::OperatorCommand& c, const OperatorLimits& l) noexcept {
  using core::RejectReason;
  using K = core::OperatorCommandKind;
  if (!detail::Finite3(c.goal_x_m, c.goal_y_m, c.goal_yaw_rad) || !detail::Finite3(c.vx_mps, c.vy_mps, c.wz_radps))
    return RejectReason::kNonFinite;
  const bool no_goal = detail::Zero3(c.goal_x_m, c.goal_y_m, c.goal_yaw_rad);
  const bool no_vel = detail::Zero3(c.vx_mps, c.vy_mps, c.wz_radps);
  switch (c.kind) {
    case K::kWalkToGoal:
      return std::fabs(c.goal_x_m) > l.goal_range_m || std::fabs(c.goal_y_m) > l.goal_range_m ||
                     std::fabs(c.goal_yaw_rad) > detail::kPi || !no_vel
                 ? RejectReason::kOutOfRange
                 : RejectReason::kNone;
    case K::kVelocity:
      return std::fabs(c.vx_mps) > l.max_vx_mps || std::fabs(c.vy_mps) > l.max_vy_mps ||
                     std::fabs(c.wz_radps) > l.max_wz_radps || !no_goal
                 ? RejectReason::kOutOfRange
                 : RejectReason::kNone;
    case K::kStop:
    case K::kStand:
    case K::kEstop:
    case K::kHeartbeat:
      return no_goal && no_vel ? RejectReason::kNone : RejectReason::kOutOfRange;
    case K::kNone:
      break;
  }
  return RejectReason::kBadKind;
}

/// Bounds of a decoded obstacle set: count, shapes, finite values, positions, velocities, sizes (the used entries
/// of each shape in (0, max], the unused ones exactly 0). kNone when acceptable. @rt safe
inline core::RejectReason CheckObstacleFields(const core::ObstacleSet& set, const OperatorLimits& l) noexcept {
  using core::RejectReason;
  if (set.count < 0 || set.count > core::kMaxObstacles) return RejectReason::kOutOfRange;
  for (int i = 0; i < set.count; ++i) {
    const core::ObstacleState& o = set.obstacle[static_cast<std::size_t>(i)];
    if (!o.p_WO.allFinite() || !o.v_WO.allFinite() || !o.size.allFinite()) return RejectReason::kNonFinite;
    if (o.p_WO.cwiseAbs().maxCoeff() > l.obstacle_range_m || o.v_WO.cwiseAbs().maxCoeff() > l.obstacle_max_speed_mps)
      return RejectReason::kOutOfRange;
    int used = 0;
    switch (o.shape) {
      case core::ShapeType::kSphere: used = 1; break;
      case core::ShapeType::kCylinder: used = 2; break;
      case core::ShapeType::kBox: used = 3; break;
      default: return RejectReason::kBadKind;
    }
    for (int k = 0; k < 3; ++k) {
      const double s = o.size(k);
      if (k < used ? !(s > 0.0 && s <= l.obstacle_max_size_m) : s != 0.0) return RejectReason::kOutOfRange;
    }
  }
  return RejectReason::kNone;
}

}  // namespace strider::hal
