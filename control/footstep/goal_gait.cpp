// SPDX-License-Identifier: MIT
// Goal-directed contact sequence (goal_gait.hpp). A walk is a chain of midline poses P_i; each footstep stands half
// a step width beside its pose. Per step the midline turns by at most max_turn_rad toward its target heading and
// advances by at most max_forward_m / max_backward_m / max_sideways_m toward the goal point, in the new heading's
// frame; the footstep is then kept inside the leg's reach of the previous contact. Two strategies, chosen per step
// by their step counts (backward and sideways steps weighted 1.5): face the goal (turn to the bearing, walk forward, turn to the goal heading) or keep the
// goal heading and step omnidirectionally. Face is chosen only when it is shorter by more than one step, so that a
// step count that alternates by rounding cannot make the choice oscillate.
#include "control/footstep/goal_gait.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace strider::footstep {
namespace {

using core::Vec3;
constexpr double kInf = std::numeric_limits<double>::infinity();

bool Finite(double v) { return std::isfinite(v); }
double Clamp(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

struct Pose {
  double x = 0.0, y = 0.0, yaw = 0.0;
};

double Side(std::uint8_t foot) { return foot == core::kLeft ? 1.0 : -1.0; }

// The footstep of `foot` beside midline pose P.
Vec3 FootAt(const Pose& P, std::uint8_t foot, double width, double z) {
  const double h = 0.5 * width * Side(foot);
  return Vec3(P.x - std::sin(P.yaw) * h, P.y + std::cos(P.yaw) * h, z);
}

// The midline pose a footstep stands beside (the inverse of FootAt).
Pose MidlineOf(const core::Contact& c, double width) {
  const double h = 0.5 * width * Side(c.foot);
  return Pose{c.p_WS.x() + std::sin(c.yaw) * h, c.p_WS.y() - std::cos(c.yaw) * h, c.yaw};
}

// The sideways midline step of the foot moving to its own side (never below the other one's).
double SidewaysOut(const GoalGaitParams& p) { return std::max(p.max_sideways_m, p.max_sideways_out_m); }

// Steps needed from P to the goal by either strategy.
double StepsOmni(const GoalGaitParams& p, const Pose& P, const Vec3& goal) {
  const double c = std::cos(goal.z()), s = std::sin(goal.z());
  const double dx = goal.x() - P.x, dy = goal.y() - P.y;
  const double f = c * dx + s * dy, l = -s * dx + c * dy;
  // Backward and sideways steps count 1.5 times: shorter and slower to execute than forward ones, and the leg
  // odometry drifts more on them (measured in simulation: 3 % of the distance against 0.5 % walking forward).
  const double n_f = f >= 0.0 ? f / p.max_forward_m : -1.5 * f / p.max_backward_m;
  const double n_l = 1.5 * std::fabs(l) / (0.5 * (p.max_sideways_m + SidewaysOut(p)));  // out and in alternate
  const double n_t = std::fabs(WrapAngle(goal.z() - P.yaw)) / p.max_turn_rad;
  return std::max(n_f, std::max(n_l, n_t));
}
double StepsFace(const GoalGaitParams& p, const Pose& P, const Vec3& goal) {
  const double dx = goal.x() - P.x, dy = goal.y() - P.y;
  const double d = std::hypot(dx, dy);
  const double bearing = std::atan2(dy, dx);
  return std::fabs(WrapAngle(bearing - P.yaw)) / p.max_turn_rad + d / p.max_forward_m +
         std::fabs(WrapAngle(goal.z() - bearing)) / p.max_turn_rad;
}

// Liftoffs of a plan [stance_next, stance_other, n footsteps] whose step i occupies [t0 + (i-1) T, t0 + i T]:
// contact j (>= 2, footstep i = j - 1) swings again in step i + 2, the stance ones in steps 1 and 2; the last two
// stay. Clears the contacts after them and sets the count.
void SetLiftoffs(const GoalGaitParams& p, double t0, int n, core::ContactPlan* out) {
  const int count = n + 2;
  for (int j = 0; j < count; ++j) {
    core::Contact& ct = out->contact[static_cast<std::size_t>(j)];
    const int next_swing = j + 1;  // the step in which this contact's foot swings next (footstep i = j - 1: i + 2)
    ct.t_liftoff = next_swing <= n ? t0 + static_cast<double>(next_swing - 1) * p.step_time_s + p.double_stance_s
                                   : kInf;
    if (j >= 2) ct.p_WS.z() = p.ground_z_m;
  }
  for (int j = count; j < core::kMaxContacts; ++j) out->contact[static_cast<std::size_t>(j)] = core::Contact{};
  out->count = count;
}

// Two stance contacts a plan can start from: finite, one per foot.
bool ValidStance(const core::Contact& a, const core::Contact& b) {
  return a.p_WS.allFinite() && b.p_WS.allFinite() && Finite(a.yaw) && Finite(b.yaw) && a.foot != b.foot &&
         a.foot <= core::kRight && b.foot <= core::kRight;
}

// The reach box is a box: backward and forward ends on either side of the foot, a positive stance width range, a
// positive heading change (NaN fails every comparison).
bool ValidReach(const StepReach& r) {
  return r.x_min_m < 0.0 && r.x_max_m > 0.0 && r.y_min_m > 0.0 && r.y_max_m > r.y_min_m && r.yaw_max_rad > 0.0;
}

bool AtGoal(const Pose& P, const Vec3& goal) {
  return std::hypot(P.x - goal.x(), P.y - goal.y()) <= 1e-6 && std::fabs(WrapAngle(P.yaw - goal.z())) <= 1e-6;
}

}  // namespace

double WrapAngle(double a) noexcept { return std::remainder(a, 2.0 * M_PI); }

core::Status ValidateGoalGait(const GoalGaitParams& p) noexcept {
  const double v[] = {p.step_time_s, p.double_stance_s, p.step_width_m, p.max_forward_m, p.max_backward_m,
                      p.max_sideways_m, p.max_sideways_out_m, p.max_turn_rad, p.face_goal_within_m, p.ground_z_m,
                      p.arrive_tolerance_m, p.arrive_tolerance_rad, p.reach.x_min_m, p.reach.x_max_m, p.reach.y_min_m,
                      p.reach.y_max_m, p.reach.yaw_max_rad};
  for (double x : v)
    if (!Finite(x)) return core::Status::kInvalidInput;
  if (!(p.step_time_s > 0.0) || p.double_stance_s < 0.0 || !(p.double_stance_s < p.step_time_s))
    return core::Status::kInvalidInput;
  if (!(p.max_forward_m > 0.0) || !(p.max_backward_m > 0.0) || !(p.max_sideways_m > 0.0) || !(p.max_turn_rad > 0.0) ||
      p.face_goal_within_m < 0.0 || p.arrive_tolerance_m < 0.0 || p.arrive_tolerance_rad < 0.0)
    return core::Status::kInvalidInput;
  const StepReach& r = p.reach;
  if (!ValidReach(r)) return core::Status::kInvalidInput;
  // The nominal pattern must fit the reach: every step of the midline, at the widest, stays inside the box.
  if (p.step_width_m - p.max_sideways_m < r.y_min_m - 1e-9 || p.step_width_m + SidewaysOut(p) > r.y_max_m + 1e-9 ||
      p.max_forward_m > r.x_max_m + 1e-9 || p.max_backward_m > -r.x_min_m + 1e-9 ||
      p.max_turn_rad > r.yaw_max_rad + 1e-9)
    return core::Status::kInvalidInput;
  return core::Status::kOk;
}

bool ClampToReach(const StepReach& r, const core::Contact& prev, core::Contact* c) noexcept {
  const double cy = std::cos(prev.yaw), sy = std::sin(prev.yaw);
  const double dx = c->p_WS.x() - prev.p_WS.x(), dy = c->p_WS.y() - prev.p_WS.y();
  const double rx = cy * dx + sy * dy;
  const double ry = -sy * dx + cy * dy;
  const double s = Side(c->foot);  // a left contact lies to the left of the right one before it
  const double dyaw = WrapAngle(c->yaw - prev.yaw);
  const double cx = Clamp(rx, r.x_min_m, r.x_max_m);
  const double cl = Clamp(s * ry, r.y_min_m, r.y_max_m);
  const double cyaw = Clamp(dyaw, -r.yaw_max_rad, r.yaw_max_rad);
  const bool changed = cx != rx || cl != s * ry || cyaw != dyaw;
  if (changed) {
    const double ly = s * cl;
    c->p_WS.x() = prev.p_WS.x() + cy * cx - sy * ly;
    c->p_WS.y() = prev.p_WS.y() + sy * cx + cy * ly;
    c->yaw = prev.yaw + cyaw;
  }
  return changed;
}

double ReachViolation(const StepReach& r, const core::Contact& prev, const core::Contact& c) noexcept {
  const double cy = std::cos(prev.yaw), sy = std::sin(prev.yaw);
  const double dx = c.p_WS.x() - prev.p_WS.x(), dy = c.p_WS.y() - prev.p_WS.y();
  const double rx = cy * dx + sy * dy;
  const double ly = Side(c.foot) * (-sy * dx + cy * dy);
  const double dyaw = std::fabs(WrapAngle(c.yaw - prev.yaw));
  double v = 0.0;
  v = std::max(v, rx - r.x_max_m);
  v = std::max(v, r.x_min_m - rx);
  v = std::max(v, ly - r.y_max_m);
  v = std::max(v, r.y_min_m - ly);
  v = std::max(v, dyaw - r.yaw_max_rad);
  return v;
}

double MidlineYaw(const core::Contact& a, const core::Contact& b) noexcept {
  return std::atan2(std::sin(a.yaw) + std::sin(b.yaw), std::cos(a.yaw) + std::cos(b.yaw));
}

std::uint8_t FirstSwingFoot(const core::Contact& left, const core::Contact& right, const Vec3& goal) noexcept {
  const double x = 0.5 * (left.p_WS.x() + right.p_WS.x()), y = 0.5 * (left.p_WS.y() + right.p_WS.y());
  const double yaw = MidlineYaw(left, right);
  const double dx = goal.x() - x, dy = goal.y() - y;
  const double lateral = -std::sin(yaw) * dx + std::cos(yaw) * dy;
  const double d = std::hypot(dx, dy);
  // The turn the walk starts with: toward the bearing when it faces the goal, else toward the goal heading.
  const double turn = d > 1e-6 && std::fabs(WrapAngle(std::atan2(dy, dx) - yaw)) < M_PI_2 + 0.5
                          ? WrapAngle(std::atan2(dy, dx) - yaw)
                          : WrapAngle(goal.z() - yaw);
  if (std::fabs(turn) > 0.05) return turn > 0.0 ? core::kLeft : core::kRight;
  if (std::fabs(lateral) > 0.02) return lateral > 0.0 ? core::kLeft : core::kRight;
  return core::kLeft;
}

core::Status GoalPlan(const GoalGaitParams& p, const core::Contact& stance_next, const core::Contact& stance_other,
                      double t0, const Vec3& goal, core::ContactPlan* out, GoalPlanInfo* info,
                      const Route* route) noexcept {
  if (out == nullptr || info == nullptr) return core::Status::kInvalidInput;
  const int n_route = route != nullptr ? route->count : 0;
  if (n_route < 0 || n_route > kMaxRoutePoints) return core::Status::kInvalidInput;
  for (int i = 0; i < n_route; ++i)
    if (!route->p[static_cast<std::size_t>(i)].allFinite()) return core::Status::kInvalidInput;
  if (ValidateGoalGait(p) != core::Status::kOk || !Finite(t0) || !goal.allFinite() ||
      !ValidStance(stance_next, stance_other))
    return core::Status::kInvalidInput;
  *info = GoalPlanInfo{};
  const double T = p.step_time_s;
  out->contact[0] = stance_next;
  out->contact[1] = stance_other;
  // The chain continues from the midline pose of the contact that landed last (half a step width beside it): the
  // stance midpoint lags it by half a step.
  Pose P = MidlineOf(stance_other, p.step_width_m);
  // The stance already at the goal: both soles beside the goal pose.
  Pose G{goal.x(), goal.y(), goal.z()};
  auto beside_goal = [&](const core::Contact& c) {
    return (c.p_WS.head<2>() - FootAt(G, c.foot, p.step_width_m, 0.0).head<2>()).norm() <= p.arrive_tolerance_m &&
           std::fabs(WrapAngle(c.yaw - goal.z())) <= p.arrive_tolerance_rad;
  };
  bool prev_at_goal = beside_goal(stance_other);
  int n = 0;  // footsteps generated
  bool complete = prev_at_goal && beside_goal(stance_next);
  bool facing = false;
  std::uint8_t foot = stance_next.foot;
  int wp = 0;  // the route's next waypoint
  while (!complete && n + 2 < core::kMaxContacts) {
    // The route's waypoints first (facing each); one within a forward step counts as passed.
    while (wp < n_route && std::hypot(route->p[static_cast<std::size_t>(wp)].x() - P.x,
                                      route->p[static_cast<std::size_t>(wp)].y() - P.y) < p.max_forward_m)
      ++wp;
    const bool via = wp < n_route;
    // Strategy and target heading.
    const double ax = via ? route->p[static_cast<std::size_t>(wp)].x() : goal.x();
    const double ay = via ? route->p[static_cast<std::size_t>(wp)].y() : goal.y();
    const double dx = ax - P.x, dy = ay - P.y;
    if (via) {
      facing = true;
    } else if (std::hypot(goal.x() - P.x, goal.y() - P.y) <= p.face_goal_within_m) {
      facing = false;
    } else {
      const double n_face = StepsFace(p, P, goal), n_omni = StepsOmni(p, P, goal);
      if (!facing && n_face < n_omni - 1.0) facing = true;
      else if (facing && n_face > n_omni + 1.0) facing = false;
    }
    const double target = facing ? std::atan2(dy, dx) : goal.z();
    const double turn = Clamp(WrapAngle(target - P.yaw), -p.max_turn_rad, p.max_turn_rad);
    Pose Q = P;
    Q.yaw = WrapAngle(P.yaw + turn);
    const double c = std::cos(Q.yaw), s = std::sin(Q.yaw);
    const double f = Clamp(c * dx + s * dy, -p.max_backward_m, p.max_forward_m);
    const double l_to = -s * dx + c * dy;
    const double l_max = Side(foot) * l_to > 0.0 ? SidewaysOut(p) : p.max_sideways_m;  // stepping out: wider
    const double l = Clamp(l_to, -l_max, l_max);
    Q.x += c * f - s * l;
    Q.y += s * f + c * l;
    core::Contact& ct = out->contact[static_cast<std::size_t>(n + 2)];
    ct = core::Contact{};
    ct.foot = foot;
    ct.p_WS = FootAt(Q, foot, p.step_width_m, p.ground_z_m);
    ct.yaw = Q.yaw;
    const core::Contact& prev = out->contact[static_cast<std::size_t>(n + 1)];
    if (ClampToReach(p.reach, prev, &ct)) {
      ++info->clamped;
      Q = MidlineOf(ct, p.step_width_m);  // the midline follows the clamped footstep
    }
    ++n;
    ct.t_touchdown = t0 + static_cast<double>(n) * T;
    const bool at_goal = AtGoal(Q, goal) && beside_goal(ct);
    complete = at_goal && prev_at_goal;
    prev_at_goal = at_goal;
    P = Q;
    foot = foot == core::kLeft ? core::kRight : core::kLeft;
  }
  SetLiftoffs(p, t0, n, out);
  info->steps = n;
  info->complete = complete;
  return core::Status::kOk;
}

core::Status StepInPlacePlan(const GoalGaitParams& p, const core::Contact& stance_next,
                             const core::Contact& stance_other, double t0, int steps,
                             core::ContactPlan* out) noexcept {
  if (out == nullptr || ValidateGoalGait(p) != core::Status::kOk || !Finite(t0) || steps < 2 ||
      steps > core::kMaxContacts - 2 || !ValidStance(stance_next, stance_other))
    return core::Status::kInvalidInput;
  out->contact[0] = stance_next;
  out->contact[1] = stance_other;
  for (int i = 1; i <= steps; ++i) {
    core::Contact& ct = out->contact[static_cast<std::size_t>(i + 1)];
    ct = (i % 2 == 1) ? stance_next : stance_other;
    ct.t_touchdown = t0 + static_cast<double>(i) * p.step_time_s;
  }
  SetLiftoffs(p, t0, steps, out);
  return core::Status::kOk;
}

core::Status RetreatPlan(const GoalGaitParams& p, const StepReach& reach, const core::Contact& stance_next,
                         const core::Contact& stance_other, double t0, const Eigen::Vector2d& back, int steps,
                         core::ContactPlan* out) noexcept {
  if (!back.allFinite() || !ValidReach(reach)) return core::Status::kInvalidInput;
  const core::Status s = StepInPlacePlan(p, stance_next, stance_other, t0, steps, out);
  if (s != core::Status::kOk) return s;
  const double len = back.norm();
  if (!(len > 0.0)) return s;
  const double per_step = std::fabs(reach.x_min_m);
  for (int i = 1; i <= steps; ++i) {
    core::Contact& ct = out->contact[static_cast<std::size_t>(i + 1)];
    const core::Contact stands = ct;  // where the foot stands
    ct.p_WS.head<2>() += back * std::min(1.0, i * per_step / len);
    (void)ClampToReach(reach, out->contact[static_cast<std::size_t>(i)], &ct);
    // A stance outside the reach (staggered) would be clamped forward, against the retreat: the foot steps in place.
    if ((ct.p_WS.head<2>() - stands.p_WS.head<2>()).dot(back) < 0.0) ct = stands;
  }
  return s;
}

}  // namespace strider::footstep
