// SPDX-License-Identifier: MIT
#include "control/footstep/path_planner.hpp"

#include <cmath>
#include <limits>

namespace strider::footstep {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double Cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Distance from p to the segment [a, b].
double PointSegment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0.0 ? std::fmin(1.0, std::fmax(0.0, (p - a).dot(ab) / l2)) : 0.0;
  return (p - (a + t * ab)).norm();
}

// Whether the segments [p, q] and [a, b] cross (touching counts).
bool SegmentsIntersect(const Vec2& p, const Vec2& q, const Vec2& a, const Vec2& b) {
  const double d1 = Cross(q - p, a - p), d2 = Cross(q - p, b - p);
  const double d3 = Cross(b - a, p - a), d4 = Cross(b - a, q - a);
  return ((d1 > 0.0) != (d2 > 0.0)) && ((d3 > 0.0) != (d4 > 0.0));
}

// Distance between the segments [p, q] and [a, b].
double SegmentSegment(const Vec2& p, const Vec2& q, const Vec2& a, const Vec2& b) {
  if (SegmentsIntersect(p, q, a, b)) return 0.0;
  return std::fmin(std::fmin(PointSegment(p, a, b), PointSegment(q, a, b)),
                   std::fmin(PointSegment(a, p, q), PointSegment(b, p, q)));
}

// Horizontal radius of an obstacle within the height band [lo, hi] (0: it does not reach the band).
double RadiusInBand(const core::ObstacleState& o, double lo, double hi) {
  const double zc = o.p_WO.z();
  switch (o.shape) {
    case core::ShapeType::kSphere: {
      const double r = o.size.x();
      const double gap = zc < lo ? lo - zc : (zc > hi ? zc - hi : 0.0);
      return gap < r ? std::sqrt(r * r - gap * gap) : 0.0;
    }
    case core::ShapeType::kCylinder: {
      const double h = 0.5 * o.size.y();
      return (zc - h <= hi && zc + h >= lo) ? o.size.x() : 0.0;
    }
    case core::ShapeType::kBox: {
      const double h = o.size.z();
      return (zc - h <= hi && zc + h >= lo) ? std::hypot(o.size.x(), o.size.y()) : 0.0;
    }
  }
  return 0.0;
}

}  // namespace

bool ValidatePathConfig(const PathConfig& c) noexcept {
  auto nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  return nonneg(c.leg_radius_m) && nonneg(c.leg_height_m) && nonneg(c.upper_radius_m) && nonneg(c.upper_z_lo_m) &&
         std::isfinite(c.upper_z_hi_m) && c.upper_z_hi_m >= c.upper_z_lo_m && nonneg(c.clearance_m) &&
         nonneg(c.prediction_horizon_s) && c.prediction_horizon_s <= 10.0 && nonneg(c.side_hysteresis_m);
}

core::Status PathPlanner::Init(const PathConfig& config) noexcept {
  initialised_ = false;
  if (!ValidatePathConfig(config)) return core::Status::kInvalidInput;
  cfg_ = config;
  Reset();
  initialised_ = true;
  return core::Status::kOk;
}

void PathPlanner::Reset() noexcept {
  for (auto& s : sides_) s = SideMemory{};
  side_switches_ = 0;
}

int PathPlanner::side(std::uint8_t id) const noexcept {
  for (const auto& s : sides_)
    if (s.used && s.id == id) return s.side;
  return 0;
}

bool PathPlanner::Visible(const Vec2& p, const Vec2& q, int barriers) const noexcept {
  for (int i = 0; i < n_sweeps_; ++i) {
    const Sweep& s = sweeps_[static_cast<std::size_t>(i)];
    if (SegmentSegment(p, q, s.a, s.b) < s.radius) return false;
  }
  for (int i = 0; i < barriers; ++i) {
    const Barrier& b = barriers_[static_cast<std::size_t>(i)];
    if (SegmentsIntersect(p, q, b.a, b.b)) return false;
  }
  return true;
}

Path PathPlanner::Search(const Vec2& start, const Vec2& goal, int barriers) noexcept {
  Path out;
  // Nodes: 0 = start, 1 = goal, then points around each sweep, just outside it: two half circles of
  // kPathPointsPerObstacle / 2 points, pushed out so the chords between neighbours clear the inflated radius.
  int n = 2;
  node_[0] = start;
  node_[1] = goal;
  constexpr int kHalf = kPathPointsPerObstacle / 2;
  const double step = M_PI / (kHalf - 1);
  const double push = 1.0 / std::cos(0.5 * step);
  for (int i = 0; i < n_sweeps_; ++i) {
    const Sweep& s = sweeps_[static_cast<std::size_t>(i)];
    const Vec2 ab = s.b - s.a;
    const Vec2 u = ab.norm() > 1e-9 ? Vec2(ab / ab.norm()) : Vec2(1.0, 0.0);
    const double base = std::atan2(u.y(), u.x());
    const double r = s.radius * push + 0.005;
    for (int k = 0; k < kHalf; ++k) {
      const double a1 = base - 0.5 * M_PI + k * step;  // around b, from its right to its left
      const double a0 = base + 0.5 * M_PI + k * step;  // around a, from its left to its right
      node_[static_cast<std::size_t>(n++)] = s.b + r * Vec2(std::cos(a1), std::sin(a1));
      node_[static_cast<std::size_t>(n++)] = s.a + r * Vec2(std::cos(a0), std::sin(a0));
    }
  }
  out.nodes = n;
  for (int i = 0; i < n; ++i) {
    dist_[static_cast<std::size_t>(i)] = kInf;
    prev_[static_cast<std::size_t>(i)] = -1;
    done_[static_cast<std::size_t>(i)] = false;
  }
  dist_[0] = 0.0;
  for (;;) {
    int u = -1;
    double best = kInf;
    for (int i = 0; i < n; ++i)
      if (!done_[static_cast<std::size_t>(i)] && dist_[static_cast<std::size_t>(i)] < best) {
        best = dist_[static_cast<std::size_t>(i)];
        u = i;
      }
    if (u < 0 || u == 1) break;
    done_[static_cast<std::size_t>(u)] = true;
    for (int v = 1; v < n; ++v) {
      if (done_[static_cast<std::size_t>(v)]) continue;
      const double d = best + (node_[static_cast<std::size_t>(v)] - node_[static_cast<std::size_t>(u)]).norm();
      if (d >= dist_[static_cast<std::size_t>(v)]) continue;
      if (!Visible(node_[static_cast<std::size_t>(u)], node_[static_cast<std::size_t>(v)], barriers)) continue;
      dist_[static_cast<std::size_t>(v)] = d;
      prev_[static_cast<std::size_t>(v)] = u;
    }
  }
  if (!std::isfinite(dist_[1])) return out;
  // Walk back from the goal; then reverse into the output.
  std::array<int, kPathMaxWaypoints> rev{};
  int m = 0;
  for (int v = 1; v >= 0 && m < kPathMaxWaypoints; v = prev_[static_cast<std::size_t>(v)]) rev[static_cast<std::size_t>(m++)] = v;
  if (rev[static_cast<std::size_t>(m - 1)] != 0) return out;  // longer than the waypoint capacity
  out.found = true;
  out.count = m;
  for (int k = 0; k < m; ++k) out.point[static_cast<std::size_t>(k)] = node_[static_cast<std::size_t>(rev[static_cast<std::size_t>(m - 1 - k)])];
  out.length_m = dist_[1];
  return out;
}

int PathPlanner::SideOf(const Path& path, const Sweep& s, const Vec2& dir) const noexcept {
  // Passed on the obstacle's left (+1) when it lies to the right of the route at the route's closest point.
  const Vec2 c = 0.5 * (s.a + s.b);
  double best = kInf;
  Vec2 closest = path.point[0];
  for (int k = 0; k + 1 < path.count; ++k) {
    const Vec2& a = path.point[static_cast<std::size_t>(k)];
    const Vec2& b = path.point[static_cast<std::size_t>(k + 1)];
    const Vec2 ab = b - a;
    const double l2 = ab.squaredNorm();
    const double t = l2 > 0.0 ? std::fmin(1.0, std::fmax(0.0, (c - a).dot(ab) / l2)) : 0.0;
    const Vec2 p = a + t * ab;
    const double d = (c - p).norm();
    if (d < best) {
      best = d;
      closest = p;
    }
  }
  // Only obstacles the route goes around count (the route passes within a metre of their inflated edge).
  if (best > s.radius + 1.0) return 0;
  return Cross(dir, c - closest) < 0.0 ? +1 : -1;
}

Path PathPlanner::Plan(const Vec2& start, const Vec2& goal, const core::ObstacleSet& obstacles,
                       double t_now) noexcept {
  Path out;
  if (!initialised_ || !start.allFinite() || !goal.allFinite() || obstacles.count < 0 ||
      obstacles.count > core::kMaxObstacles)
    return out;
  // Inflated sweeps, predicted to now and over the horizon (constant velocity).
  n_sweeps_ = 0;
  const double dt_now = std::fmax(0.0, t_now - obstacles.t);
  for (int i = 0; i < obstacles.count; ++i) {
    const core::ObstacleState& o = obstacles.obstacle[static_cast<std::size_t>(i)];
    const double r_leg = RadiusInBand(o, 0.0, cfg_.leg_height_m);
    const double r_up = RadiusInBand(o, cfg_.upper_z_lo_m, cfg_.upper_z_hi_m);
    double r = 0.0;
    if (r_leg > 0.0) r = r_leg + cfg_.leg_radius_m;
    if (r_up > 0.0) r = std::fmax(r, r_up + cfg_.upper_radius_m);
    if (!(r > 0.0)) continue;  // above or below the robot
    Sweep& s = sweeps_[static_cast<std::size_t>(n_sweeps_++)];
    const Vec2 p = o.p_WO.head<2>() + o.v_WO.head<2>() * dt_now;
    s.a = p;
    s.b = p + o.v_WO.head<2>() * cfg_.prediction_horizon_s;
    s.radius = r + cfg_.clearance_m;
    s.id = o.id;
  }
  // A start inside a sweep (the obstacle came to the robot) starts the route from the sweep's edge; a goal inside
  // one has no route.
  Vec2 from = start;
  for (int i = 0; i < n_sweeps_; ++i) {
    const Sweep& s = sweeps_[static_cast<std::size_t>(i)];
    if (PointSegment(goal, s.a, s.b) < s.radius) out.goal_blocked = true;
    const Vec2 ab = s.b - s.a;
    const double l2 = ab.squaredNorm();
    const double t = l2 > 0.0 ? std::fmin(1.0, std::fmax(0.0, (from - s.a).dot(ab) / l2)) : 0.0;
    const Vec2 c = s.a + t * ab;
    const double d = (from - c).norm();
    if (d < s.radius) {
      out.start_blocked = true;
      const Vec2 away = d > 1e-9 ? Vec2((from - c) / d) : Vec2(-(goal - start).normalized());
      from = c + (s.radius + 0.01) * away;
    }
  }
  if (out.goal_blocked) return out;
  const Vec2 dir = (goal - start).norm() > 1e-9 ? Vec2((goal - start).normalized()) : Vec2(1.0, 0.0);
  Path best = Search(from, goal, 0);
  // Sides: keep each remembered side unless the free route is side_hysteresis_m shorter.
  int nb = 0;
  bool disagree = false;
  if (best.found) {
    for (int i = 0; i < n_sweeps_; ++i) {
      const Sweep& s = sweeps_[static_cast<std::size_t>(i)];
      const int mem = side(s.id);
      if (mem == 0) continue;
      const int now = SideOf(best, s, dir);
      if (now != 0 && now != mem) disagree = true;
      // Pass on side `mem`: no crossing of the ray from the obstacle toward the other side.
      const Vec2 normal = mem > 0 ? Vec2(dir.y(), -dir.x()) : Vec2(-dir.y(), dir.x());
      const Vec2 c = 0.5 * (s.a + s.b);
      barriers_[static_cast<std::size_t>(nb++)] = Barrier{c, c + 50.0 * normal};
    }
  }
  if (disagree) {
    const Path kept = Search(from, goal, nb);
    if (kept.found && kept.length_m <= best.length_m + cfg_.side_hysteresis_m) best = kept;
  }
  if (!best.found) {
    out.found = false;
    out.nodes = best.nodes;
    return out;
  }
  best.start_blocked = out.start_blocked;
  if (out.start_blocked && best.count < kPathMaxWaypoints) {  // the route starts at the robot
    for (int k = best.count; k > 0; --k) best.point[static_cast<std::size_t>(k)] = best.point[static_cast<std::size_t>(k - 1)];
    best.point[0] = start;
    ++best.count;
    best.length_m += (best.point[1] - start).norm();
  }
  // Remember the sides of the obstacles the route goes around; forget the ones that are gone.
  for (auto& m : sides_) {
    if (!m.used) continue;
    bool present = false;
    for (int i = 0; i < n_sweeps_; ++i) present = present || sweeps_[static_cast<std::size_t>(i)].id == m.id;
    if (!present) m = SideMemory{};
  }
  for (int i = 0; i < n_sweeps_; ++i) {
    const Sweep& s = sweeps_[static_cast<std::size_t>(i)];
    const int now = SideOf(best, s, dir);
    if (now == 0) continue;
    SideMemory* slot = nullptr;
    for (auto& m : sides_)
      if (m.used && m.id == s.id) slot = &m;
    if (slot == nullptr)
      for (auto& m : sides_)
        if (!m.used && slot == nullptr) slot = &m;
    if (slot == nullptr) continue;
    if (slot->used && slot->side != now) ++side_switches_;
    *slot = SideMemory{s.id, static_cast<std::int8_t>(now), true};
  }
  return best;
}

}  // namespace strider::footstep
