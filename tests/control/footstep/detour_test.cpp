// SPDX-License-Identifier: MIT
// Detour routes around a standing obstacle: the polyline stays outside the route radius, its length is the
// polyline's, the shorter side is chosen and kept with hysteresis, moving obstacles and goals inside the radius give
// no route; a goal walk regenerated with the route at every touchdown goes around the obstacle, every footstep within
// the leg's reach, and ends at the goal. The wait's retreat leaves a moving obstacle's predicted sweep.
#include "control/footstep/detour.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "control/footstep/goal_gait.hpp"

namespace strider::footstep {
namespace {

using Vec2 = Eigen::Vector2d;
using core::Vec3;

core::ObstacleSet One(double x, double y, double r, double vx = 0.0, std::uint8_t id = 3) {
  core::ObstacleSet s;
  s.count = 1;
  s.obstacle[0].id = id;
  s.obstacle[0].p_WO = Vec3(x, y, r);
  s.obstacle[0].v_WO = Vec3(vx, 0.0, 0.0);
  s.obstacle[0].size = Vec3(r, 0.0, 0.0);
  return s;
}

double SegmentDistance(const Vec2& a, const Vec2& b, const Vec2& c) {
  const Vec2 ab = b - a;
  const double t = std::clamp((c - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
  return (a + t * ab - c).norm();
}

// The polyline from -> route -> goal: its length and its closest approach to c.
struct Poly {
  double length = 0.0, closest = std::numeric_limits<double>::infinity();
};
Poly Measure(const Vec2& from, const Route& r, const Vec2& goal, const Vec2& c) {
  Poly p;
  Vec2 a = from;
  for (int i = 0; i <= r.count; ++i) {
    const Vec2 b = i < r.count ? r.p[static_cast<std::size_t>(i)] : goal;
    p.length += (b - a).norm();
    p.closest = std::min(p.closest, SegmentDistance(a, b, c));
    a = b;
  }
  return p;
}

TEST(Detour, NothingInTheWayGivesNoRoute) {
  DetourParams p;
  Route r;
  core::ObstacleSet none;
  EXPECT_EQ(DetourRoute(p, Vec2(0, 0), Vec2(3, 0), none, nullptr, &r), core::Status::kOk);
  EXPECT_EQ(r.count, 0);
  // Beside the path, farther than the route radius (0.3 + 0.6).
  EXPECT_EQ(DetourRoute(p, Vec2(0, 0), Vec2(3, 0), One(1.5, 1.0, 0.3), nullptr, &r), core::Status::kOk);
  EXPECT_EQ(r.count, 0);
  // Behind the walk.
  EXPECT_EQ(DetourRoute(p, Vec2(0, 0), Vec2(3, 0), One(-1.0, 0.0, 0.3), nullptr, &r), core::Status::kOk);
  EXPECT_EQ(r.count, 0);
}

TEST(Detour, RouteStaysOutsideTheRadiusAndItsLengthIsThePolylines) {
  DetourParams p;
  const double radius = 0.3, R = radius + p.clearance_m;
  for (double y_obs : {-0.15, -0.05, 0.0, 0.05, 0.15}) {
    SCOPED_TRACE(y_obs);
    const Vec2 from(0.0, 0.0), goal(3.2, 0.0), c(1.6, y_obs);
    Route r;
    ASSERT_EQ(DetourRoute(p, from, goal, One(c.x(), c.y(), radius), nullptr, &r), core::Status::kOk);
    ASSERT_GT(r.count, 1);
    EXPECT_LE(r.count, kMaxRoutePoints);
    for (int i = 0; i < r.count; ++i) EXPECT_NEAR((r.p[static_cast<std::size_t>(i)] - c).norm(), R, 1e-9);
    const Poly poly = Measure(from, r, goal, c);
    // Chords of at most spacing_m cut inside the circle by at most R (1 - cos(half the chord's angle)).
    const double sag = R * (1.0 - std::cos(0.5 * p.spacing_m / R));
    EXPECT_GE(poly.closest, R - sag - 1e-9);
    // The route's length is the tangent-arc-tangent length; the polyline is shorter by the chords' sag only.
    EXPECT_LE(poly.length, r.length_m + 1e-9);
    EXPECT_GT(poly.length, r.length_m - 0.02);
    // The shorter side: an obstacle left of the path (y > 0) is passed on its right, i.e. it stays on the
    // walk's left (side -1), and the other way round.
    if (y_obs > 1e-9) {
      EXPECT_EQ(r.side, -1);
    } else if (y_obs < -1e-9) {
      EXPECT_EQ(r.side, +1);
    }
  }
}

TEST(Detour, StartInsideTheRadiusGoesAlongTheCircle) {
  DetourParams p;
  const Vec2 c(1.0, 0.1), goal(3.0, 0.0);
  const Vec2 from(0.6, -0.2);  // 0.5 m from the centre, inside R = 0.9
  Route r;
  ASSERT_EQ(DetourRoute(p, from, goal, One(c.x(), c.y(), 0.3), nullptr, &r), core::Status::kOk);
  ASSERT_GT(r.count, 0);
  // The first waypoint lies on the circle, one arc spacing or less from the start's projection.
  const Vec2 proj = c + (p.clearance_m + 0.3) * (from - c).normalized();
  EXPECT_NEAR((r.p[0] - c).norm(), 0.9, 1e-9);
  EXPECT_LE((r.p[0] - proj).norm(), p.spacing_m + 1e-9);
  EXPECT_EQ(r.side, -1);  // the start is below the obstacle (y < c.y): the walk passes below, the obstacle on its left
}

// merge_overlapping: two standing spheres whose route discs overlap (no way between them at the clearance): the
// route goes around both, keeping the route radius from each; when the enclosing disc would hold the goal, around
// the first alone. Without the option (below, `first`) the route passes through the second's disc.
TEST(Detour, OverlappingObstaclesAreGoneAroundAsOne) {
  DetourParams p;
  p.merge_overlapping = true;
  core::ObstacleSet two = One(1.2, 0.05, 0.3);
  two.count = 2;
  two.obstacle[1] = two.obstacle[0];
  two.obstacle[1].id = 4;
  two.obstacle[1].p_WO = Vec3(2.0, -0.05, 0.3);  // 0.81 m apart, discs of 0.9 m
  const Vec2 from(0.0, 0.0), goal(4.0, 0.0);
  Route r;
  ASSERT_EQ(DetourRoute(p, from, goal, two, nullptr, &r), core::Status::kOk);
  ASSERT_GT(r.count, 1);
  for (int o = 0; o < 2; ++o) {
    const Poly poly = Measure(from, r, goal, two.obstacle[static_cast<std::size_t>(o)].p_WO.head<2>());
    EXPECT_GE(poly.closest, 0.9 - 0.05) << "obstacle " << o;
  }
  // The first alone, or both without the option, give a route that passes through the other's disc.
  core::ObstacleSet first = two;
  first.count = 1;
  Route r1, r0;
  ASSERT_EQ(DetourRoute(p, from, goal, first, nullptr, &r1), core::Status::kOk);
  EXPECT_LT(Measure(from, r1, goal, two.obstacle[1].p_WO.head<2>()).closest, 0.9 - 0.05);
  DetourParams off = p;
  off.merge_overlapping = false;
  ASSERT_EQ(DetourRoute(off, from, goal, two, nullptr, &r0), core::Status::kOk);
  EXPECT_NEAR(r0.length_m, r1.length_m, 1e-9);
  // A moving second sphere is not merged.
  core::ObstacleSet moving = two;
  moving.obstacle[1].v_WO = Vec3(0.0, 0.3, 0.0);
  Route rm;
  ASSERT_EQ(DetourRoute(p, from, goal, moving, nullptr, &rm), core::Status::kOk);
  EXPECT_NEAR(Measure(from, rm, goal, two.obstacle[0].p_WO.head<2>()).length, r1.length_m, 0.05);
  // The goal inside the enclosing disc (but outside each sphere's): around the first alone.
  Route rg;
  ASSERT_EQ(DetourRoute(p, from, Vec2(2.4, 0.85), two, nullptr, &rg), core::Status::kOk);
  ASSERT_GT(rg.count, 0);
  for (int i = 0; i < rg.count; ++i)
    EXPECT_NEAR((rg.p[static_cast<std::size_t>(i)] - two.obstacle[0].p_WO.head<2>()).norm(), 0.9, 1e-9);
}

TEST(Detour, MovingObstaclesAndGoalsInsideTheRadiusGiveNoRoute) {
  DetourParams p;
  Route r;
  EXPECT_EQ(DetourRoute(p, Vec2(0, 0), Vec2(3, 0), One(1.5, 0.0, 0.3, 0.2), nullptr, &r), core::Status::kOk);
  EXPECT_EQ(r.count, 0) << "a moving obstacle is the local planner's";
  EXPECT_EQ(DetourRoute(p, Vec2(0, 0), Vec2(3, 0), One(2.6, 0.0, 0.3), nullptr, &r), core::Status::kOk);
  EXPECT_EQ(r.count, 0) << "the goal is 0.4 m from the centre, inside R = 0.9";
}

TEST(Detour, SideIsKeptUntilTheOtherIsMuchShorter) {
  DetourParams p;
  DetourMemory mem;
  Route r;
  const Vec2 goal(3.2, 0.0);
  // First decision: the obstacle slightly right of the path, passed on its left (side +1).
  ASSERT_EQ(DetourRoute(p, Vec2(0, 0), goal, One(1.6, -0.02, 0.3), &mem, &r), core::Status::kOk);
  ASSERT_EQ(r.side, +1);
  // The estimate moves the obstacle slightly left of the path: the remembered side stays.
  ASSERT_EQ(DetourRoute(p, Vec2(0, 0), goal, One(1.6, 0.05, 0.3), &mem, &r), core::Status::kOk);
  EXPECT_EQ(r.side, +1);
  EXPECT_EQ(mem.side_switches, 0u);
  // The walk is far on the other side: the remembered one is longer by more than switch_gain_m.
  ASSERT_EQ(DetourRoute(p, Vec2(1.0, -1.2), goal, One(1.6, 0.05, 0.3), &mem, &r), core::Status::kOk);
  EXPECT_EQ(r.side, -1);
  EXPECT_EQ(mem.side_switches, 1u);
  // A different obstacle id is a new decision; the old id is forgotten.
  ASSERT_EQ(DetourRoute(p, Vec2(0, 0), goal, One(1.6, -0.05, 0.3, 0.0, 9), &mem, &r), core::Status::kOk);
  EXPECT_EQ(r.side, +1);
  ASSERT_EQ(mem.count, 1);
  EXPECT_EQ(mem.entry[0].id, 9);
}

TEST(Detour, BadInputIsRejected) {
  DetourParams p;
  Route r;
  r.count = 5;
  EXPECT_EQ(DetourRoute(p, Vec2(NAN, 0), Vec2(3, 0), One(1.5, 0, 0.3), nullptr, &r), core::Status::kInvalidInput);
  EXPECT_EQ(r.count, 0);
  core::ObstacleSet bad = One(1.5, 0, 0.3);
  bad.obstacle[0].p_WO.x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(DetourRoute(p, Vec2(0, 0), Vec2(3, 0), bad, nullptr, &r), core::Status::kInvalidInput);
  bad.count = core::kMaxObstacles + 1;
  EXPECT_EQ(DetourRoute(p, Vec2(0, 0), Vec2(3, 0), bad, nullptr, &r), core::Status::kInvalidInput);
  DetourParams q = p;
  q.spacing_m = 0.0;
  EXPECT_EQ(ValidateDetour(q), core::Status::kInvalidInput);
  q = p;
  q.clearance_m = -0.1;
  EXPECT_EQ(ValidateDetour(q), core::Status::kInvalidInput);
  EXPECT_EQ(DetourRoute(p, Vec2(0, 0), Vec2(3, 0), One(1.5, 0, 0.3), nullptr, nullptr), core::Status::kInvalidInput);
  // GoalPlan rejects a route with a bad count or point.
  GoalGaitParams g;
  core::Contact l, rt;
  l.foot = core::kLeft;
  l.p_WS = Vec3(0, 0.1, 0);
  rt.foot = core::kRight;
  rt.p_WS = Vec3(0, -0.1, 0);
  core::ContactPlan plan;
  GoalPlanInfo info;
  Route route;
  route.count = kMaxRoutePoints + 1;
  EXPECT_EQ(GoalPlan(g, l, rt, 0.0, Vec3(3, 0, 0), &plan, &info, &route), core::Status::kInvalidInput);
  route.count = 1;
  route.p[0] = Vec2(NAN, 0);
  EXPECT_EQ(GoalPlan(g, l, rt, 0.0, Vec3(3, 0, 0), &plan, &info, &route), core::Status::kInvalidInput);
}

// A goal walk regenerated at every touchdown, with the route recomputed from the stance midpoint as the controller
// does, the footholds landing on the plan: every midline pose stays outside the obstacle's radius + the planner's
// d_th + 0.1 m, every footstep is reachable, and the walk ends at the goal. Without the route, the straight walk
// would pass through the obstacle.
TEST(Detour, GoalWalkFollowsTheRouteAroundTheObstacle) {
  for (double y_obs : {-0.1, 0.0, 0.12}) {
    SCOPED_TRACE(y_obs);
    GoalGaitParams g;
    DetourParams p;
    DetourMemory mem;
    const double radius = 0.35;
    const core::ObstacleSet obs = One(1.6, y_obs, radius);
    const Vec3 goal(3.2, 0.0, 0.0);
    core::Contact next, other;
    next.foot = core::kLeft;
    next.p_WS = Vec3(0, 0.1, 0);
    next.t_touchdown = -std::numeric_limits<double>::infinity();
    other = next;
    other.foot = core::kRight;
    other.p_WS = Vec3(0, -0.1, 0);
    double t0 = 1.0, closest = std::numeric_limits<double>::infinity(), violation = 0.0;
    bool complete = false;
    int steps = 0, routed = 0;
    core::ContactPlan plan;
    while (steps < 120 && !complete) {
      Route r;
      const Vec2 from = 0.5 * (next.p_WS.head<2>() + other.p_WS.head<2>());
      closest = std::min(closest, (from - obs.obstacle[0].p_WO.head<2>()).norm());
      ASSERT_EQ(DetourRoute(p, from, goal.head<2>(), obs, &mem, &r), core::Status::kOk);
      routed += r.count > 0 ? 1 : 0;
      GoalPlanInfo info;
      ASSERT_EQ(GoalPlan(g, next, other, t0, goal, &plan, &info, r.count > 0 ? &r : nullptr), core::Status::kOk);
      for (int j = 2; j < plan.count; ++j)
        violation = std::max(violation, ReachViolation(g.reach, plan.contact[static_cast<std::size_t>(j - 1)],
                                                       plan.contact[static_cast<std::size_t>(j)]));
      if (info.steps == 0) {
        complete = info.complete;
        break;
      }
      next = other;
      other = plan.contact[2];
      t0 = other.t_touchdown;
      ++steps;
    }
    EXPECT_TRUE(complete);
    EXPECT_GT(routed, 5);
    EXPECT_LE(violation, 1e-9);
    EXPECT_GE(closest, radius + 0.2 + 0.1) << "the stance midpoint kept clear of the obstacle";
    EXPECT_EQ(mem.side_switches, 0u);
    const Vec2 mid = 0.5 * (next.p_WS.head<2>() + other.p_WS.head<2>());
    EXPECT_LE((mid - goal.head<2>()).norm(), g.arrive_tolerance_m + 1e-6);
    EXPECT_LT(steps, 40);
  }
}

// The wait's retreat: a robot standing in front of a sphere crossing its path (predicted at constant velocity) goes
// back just far enough to leave the sweep (footprint radius + margin from the centre's path segment); one outside
// it, next to a slow obstacle, where going back does not help (along the sweep, on a head-on path) or would be shorter than
// min_m does not move; a sweep it cannot leave within max_m gives the retreat that leaves it least deep inside; bad
// parameters give none.
TEST(Retreat, StepsBackJustOutOfTheSweep) {
  RetreatParams p;
  EXPECT_FALSE(p.enabled);  // off by default (README)
  p.enabled = true;
  p.horizon_s = 3.0;  // the sweeps below cross the walk's line
  // A sphere of r 0.3 at (1.2, -1.3) moving +y at 0.7 m/s: its 3 s sweep covers x 1.2 +- (0.3 + 0.4) up to y 0.8.
  core::ObstacleSet s = One(1.2, -1.3, 0.3);
  s.obstacle[0].v_WO = Vec3(0.0, 0.7, 0.0);
  const Vec2 mid(0.853, 0.0);
  const double back = SweepRetreat(p, mid, 0.0, s, 0.05);
  EXPECT_NEAR(back, 0.36, 1e-9);  // to x <= 0.5, the sweep's edge, on a 1 cm grid: 0.353 m rounded up
  EXPECT_GE(std::fabs(mid.x() - back - 1.2), 0.7);
  EXPECT_LT(std::fabs(mid.x() - (back - 0.01) - 1.2), 0.7);
  // Just inside the sweep's edge (x 0.55: 5 cm to go): below min_m, no retreat; with min_m 0, the 5 cm.
  EXPECT_DOUBLE_EQ(SweepRetreat(p, Vec2(0.553, 0.0), 0.0, s, 0.05), 0.0);
  RetreatParams any = p;
  any.min_m = 0.0;
  EXPECT_NEAR(SweepRetreat(any, Vec2(0.553, 0.0), 0.0, s, 0.05), 0.06, 1e-9);
  // Walking +y (heading pi/2), back is -y, along the sweep: going back leaves it no less deep inside: nothing.
  EXPECT_DOUBLE_EQ(SweepRetreat(p, mid, M_PI / 2.0, s, 0.05), 0.0);
  // Outside the sweep (x 0.4), the obstacle slower than min_speed, or standing: nothing.
  EXPECT_DOUBLE_EQ(SweepRetreat(p, Vec2(0.4, 0.0), 0.0, s, 0.05), 0.0);
  EXPECT_DOUBLE_EQ(SweepRetreat(p, mid, 0.0, s, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(SweepRetreat(p, mid, 0.0, One(1.2, -1.3, 0.3), 0.05), 0.0);
  // A sphere coming head-on along the walk at 0.7 m/s: its 3 s sweep (to x -0.1) covers every retreat within max_m,
  // going back stays on its path: nothing. Its 2 s sweep ends at x 0.6: going back cannot leave it within max_m but
  // ends least deep at max_m.
  EXPECT_DOUBLE_EQ(SweepRetreat(p, mid, 0.0, One(2.0, 0.0, 0.3, -0.7), 0.05), 0.0);
  RetreatParams shorter = p;
  shorter.horizon_s = 2.0;
  EXPECT_NEAR(SweepRetreat(shorter, mid, 0.0, One(2.0, 0.0, 0.3, -0.7), 0.05), p.max_m, 1e-9);
  // A sweep too wide to leave within max_m (margin 1 m: x <= -0.1 needed): the farthest retreat, the least deep.
  RetreatParams wide = p;
  wide.margin_m = 1.0;
  EXPECT_NEAR(SweepRetreat(wide, mid, 0.0, s, 0.05), p.max_m, 1e-9);
  // Disabled or bad parameters: nothing.
  RetreatParams off = p;
  off.enabled = false;
  EXPECT_DOUBLE_EQ(SweepRetreat(off, mid, 0.0, s, 0.05), 0.0);
  RetreatParams bad[5] = {p, p, p, p, p};
  bad[0].horizon_s = 0.0;
  bad[1].max_m = -1.0;
  bad[2].margin_m = NAN;
  bad[3].step_time_s = 0.0;
  bad[4].min_m = p.max_m + 0.1;
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(ValidateRetreat(bad[k]), core::Status::kInvalidInput) << k;
    EXPECT_DOUBLE_EQ(SweepRetreat(bad[k], mid, 0.0, s, 0.05), 0.0) << k;
  }
  EXPECT_EQ(ValidateRetreat(p), core::Status::kOk);
}

}  // namespace
}  // namespace strider::footstep
