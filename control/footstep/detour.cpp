// SPDX-License-Identifier: MIT
// Detour route around a standing obstacle (detour.hpp). The shortest way around a disc of radius R from P to G is
// the tangent from P, the arc, the tangent to G; the side is the one of the two with the shorter length, kept per
// obstacle id with hysteresis. Optionally, standing obstacles with overlapping discs are one: the disc enclosing
// them.
#include "control/footstep/detour.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace strider::footstep {
namespace {

using Vec2 = Eigen::Vector2d;

Vec2 OnCircle(const Vec2& c, double r, double a) { return c + r * Vec2(std::cos(a), std::sin(a)); }

// The route around disc (c, r) on side `side` (+1: clockwise around it, the obstacle on the walk's right). False
// when the goal lies inside the disc.
bool Around(const DetourParams& p, const Vec2& from, const Vec2& goal, const Vec2& c, double r, int side,
            Route* out) {
  const double sigma = -static_cast<double>(side);  // +1 counter-clockwise
  const Vec2 dp = from - c, dg = goal - c;
  const double d_p = dp.norm(), d_g = dg.norm();
  if (!(d_g > r)) return false;
  const double th_p = std::atan2(dp.y(), dp.x()), th_g = std::atan2(dg.y(), dg.x());
  const double al_p = d_p > r ? std::acos(r / d_p) : 0.0;
  const double al_g = std::acos(r / d_g);
  const double a_p = th_p + sigma * al_p;
  const double a_g = th_g - sigma * al_g;
  double sweep = std::fmod(sigma * (a_g - a_p), 2.0 * M_PI);
  if (sweep < 0.0) sweep += 2.0 * M_PI;
  *out = Route{};
  const Vec2 t_p = OnCircle(c, r, a_p);
  const Vec2 t_g = OnCircle(c, r, a_g);
  double len = (d_p > r ? (t_p - from).norm() : 0.0) + r * sweep + (goal - t_g).norm();
  if (d_p > r && (t_p - from).norm() > 1e-3) out->p[static_cast<std::size_t>(out->count++)] = t_p;
  const int room = kMaxRoutePoints - out->count;
  const int n = std::clamp(static_cast<int>(std::ceil(r * sweep / p.spacing_m)), 1, room);
  for (int i = 1; i <= n; ++i)
    out->p[static_cast<std::size_t>(out->count++)] = OnCircle(c, r, a_p + sigma * sweep * i / n);
  out->side = static_cast<std::int8_t>(side);
  out->length_m = len;
  return true;
}

}  // namespace

core::Status ValidateDetour(const DetourParams& p) noexcept {
  const bool ok = std::isfinite(p.clearance_m) && p.clearance_m >= 0.0 && std::isfinite(p.max_speed_mps) &&
                  p.max_speed_mps >= 0.0 && std::isfinite(p.spacing_m) && p.spacing_m > 0.01 &&
                  std::isfinite(p.switch_gain_m) && p.switch_gain_m >= 0.0;
  return ok ? core::Status::kOk : core::Status::kInvalidInput;
}

double FootprintRadius(const core::ObstacleState& o) noexcept {
  switch (o.shape) {
    case core::ShapeType::kBox: return std::hypot(o.size.x(), o.size.y());
    case core::ShapeType::kSphere:
    case core::ShapeType::kCylinder:
    default: return o.size.x();
  }
}

core::Status DetourRoute(const DetourParams& p, const Vec2& from, const Vec2& goal, const core::ObstacleSet& obstacles,
                         DetourMemory* memory, Route* route) noexcept {
  if (route == nullptr) return core::Status::kInvalidInput;
  *route = Route{};
  if (ValidateDetour(p) != core::Status::kOk || !from.allFinite() || !goal.allFinite() || obstacles.count < 0 ||
      obstacles.count > core::kMaxObstacles)
    return core::Status::kInvalidInput;
  // Forget the sides of obstacles no longer seen.
  if (memory != nullptr) {
    int k = 0;
    for (int i = 0; i < memory->count; ++i) {
      const DetourMemory::Entry e = memory->entry[static_cast<std::size_t>(i)];
      bool seen = false;
      for (int o = 0; o < obstacles.count; ++o) seen = seen || obstacles.obstacle[static_cast<std::size_t>(o)].id == e.id;
      if (seen) memory->entry[static_cast<std::size_t>(k++)] = e;
    }
    memory->count = k;
  }
  // The first standing obstacle the segment enters.
  const Vec2 seg = goal - from;
  const double len2 = seg.squaredNorm();
  if (!(len2 > 1e-12)) return core::Status::kOk;
  int first = -1;
  double first_s = std::numeric_limits<double>::infinity(), first_r = 0.0;
  for (int o = 0; o < obstacles.count; ++o) {
    const core::ObstacleState& ob = obstacles.obstacle[static_cast<std::size_t>(o)];
    if (!ob.p_WO.allFinite() || !ob.v_WO.allFinite() || !ob.size.allFinite()) return core::Status::kInvalidInput;
    if (ob.v_WO.head<2>().norm() > p.max_speed_mps) continue;
    const double r = FootprintRadius(ob) + p.clearance_m;
    const Vec2 c = ob.p_WO.head<2>();
    const double t = (c - from).dot(seg) / len2;
    if (!(t > 0.0)) continue;  // behind, or the walk already leaves it
    const Vec2 q = from + std::min(t, 1.0) * seg;
    const double d = (q - c).norm();
    if (!(d < r)) continue;
    const double s = t * std::sqrt(len2) - std::sqrt(r * r - d * d);  // where the segment enters the disc
    if (s < first_s) {
      first_s = s;
      first = o;
      first_r = r;
    }
  }
  if (first < 0) return core::Status::kOk;
  const core::ObstacleState& ob = obstacles.obstacle[static_cast<std::size_t>(first)];
  // Standing obstacles whose route discs overlap it leave no way between them at the route's clearance: the route
  // goes around the smallest disc that encloses them all (grown one overlapping disc at a time).
  Vec2 c = ob.p_WO.head<2>();
  double r_route = first_r;
  std::array<bool, core::kMaxObstacles> in{};
  in[static_cast<std::size_t>(first)] = true;
  for (bool grew = p.merge_overlapping; grew;) {
    grew = false;
    for (int o = 0; o < obstacles.count; ++o) {
      const core::ObstacleState& other = obstacles.obstacle[static_cast<std::size_t>(o)];
      if (in[static_cast<std::size_t>(o)] || other.v_WO.head<2>().norm() > p.max_speed_mps) continue;
      const Vec2 c2 = other.p_WO.head<2>();
      const double r2 = FootprintRadius(other) + p.clearance_m;
      const double d = (c2 - c).norm();
      if (!(d < r_route + r2)) continue;
      in[static_cast<std::size_t>(o)] = true;
      grew = true;
      if (d + r2 <= r_route) continue;  // inside already
      if (d + r_route <= r2) {
        c = c2;
        r_route = r2;
        continue;
      }
      const double r_new = 0.5 * (d + r_route + r2);
      c += (r_new - r_route) / d * (c2 - c);
      r_route = r_new;
    }
  }
  if (!((goal - c).norm() > r_route)) {  // the goal inside the enclosing disc: around the first one alone
    c = ob.p_WO.head<2>();
    r_route = first_r;
  }
  Route left, right;  // +1, -1
  const bool ok_l = Around(p, from, goal, c, r_route, +1, &left);
  const bool ok_r = Around(p, from, goal, c, r_route, -1, &right);
  if (!ok_l || !ok_r) return core::Status::kOk;  // the goal is inside the route radius
  int remembered = 0, slot = -1;
  if (memory != nullptr)
    for (int i = 0; i < memory->count; ++i)
      if (memory->entry[static_cast<std::size_t>(i)].id == ob.id) {
        remembered = memory->entry[static_cast<std::size_t>(i)].side;
        slot = i;
      }
  int side = left.length_m <= right.length_m ? +1 : -1;
  if (remembered != 0 && remembered != side) {
    const double keep = remembered > 0 ? left.length_m : right.length_m;
    const double other = remembered > 0 ? right.length_m : left.length_m;
    if (other < keep - p.switch_gain_m) {
      if (memory != nullptr) ++memory->side_switches;
    } else {
      side = remembered;
    }
  }
  *route = side > 0 ? left : right;
  route->obstacle_id = ob.id;
  if (memory != nullptr) {
    if (slot < 0 && memory->count < core::kMaxObstacles) slot = memory->count++;
    if (slot >= 0) memory->entry[static_cast<std::size_t>(slot)] = DetourMemory::Entry{ob.id, route->side};
  }
  return core::Status::kOk;
}

namespace {

// The least margin by which `q` is outside the sweeps of the moving obstacles (negative: inside one) [m].
double SweepMargin(const RetreatParams& p, const Vec2& q, const core::ObstacleSet& obstacles, double min_speed) {
  double least = std::numeric_limits<double>::infinity();
  for (int i = 0; i < obstacles.count; ++i) {
    const core::ObstacleState& o = obstacles.obstacle[static_cast<std::size_t>(i)];
    const Vec2 v = o.v_WO.head<2>();
    if (!(v.norm() > min_speed)) continue;
    const Vec2 a = o.p_WO.head<2>(), ab = v * p.horizon_s;
    const double s = std::clamp((q - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    least = std::min(least, (q - (a + s * ab)).norm() - FootprintRadius(o) - p.margin_m);
  }
  return least;
}

}  // namespace

core::Status ValidateRetreat(const RetreatParams& p) noexcept {
  const bool ok = std::isfinite(p.margin_m) && p.margin_m >= 0.0 && std::isfinite(p.horizon_s) && p.horizon_s > 0.0 &&
                  std::isfinite(p.max_m) && p.max_m > 0.0 && std::isfinite(p.min_m) && p.min_m >= 0.0 &&
                  p.min_m <= p.max_m && std::isfinite(p.max_swing_phase) &&
                  p.max_swing_phase >= 0.0 && p.max_swing_phase <= 1.0 && std::isfinite(p.step_time_s) &&
                  p.step_time_s > 0.0;
  return ok ? core::Status::kOk : core::Status::kInvalidInput;
}

double SweepRetreat(const RetreatParams& p, const Eigen::Vector2d& mid, double heading,
                    const core::ObstacleSet& obstacles, double min_speed_mps) noexcept {
  if (!p.enabled || ValidateRetreat(p) != core::Status::kOk || !mid.allFinite() || !std::isfinite(heading)) return 0.0;
  const double m0 = SweepMargin(p, mid, obstacles, min_speed_mps);
  if (!(m0 < 0.0)) return 0.0;  // outside every sweep (or none)
  const Vec2 back(-std::cos(heading), -std::sin(heading));
  constexpr double kStep = 0.01;
  const int n = static_cast<int>(std::floor(p.max_m / kStep + 1e-9));
  double best_s = 0.0, best_m = m0;
  for (int k = 1; k <= n; ++k) {
    const double s = k * kStep;
    const double m = SweepMargin(p, mid + s * back, obstacles, min_speed_mps);
    if (m >= 0.0) {
      best_s = s;
      break;
    }
    if (m > best_m + 1e-9) {
      best_m = m;
      best_s = s;
    }
  }
  return best_s < p.min_m - 1e-9 ? 0.0 : best_s;
}

}  // namespace strider::footstep
