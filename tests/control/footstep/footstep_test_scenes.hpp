// SPDX-License-Identifier: MIT
// Scenes for the footstep tests and benchmarks, and an independent, sampled whole-body clearance oracle.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "control/core/messages/contact_plan.hpp"
#include "control/core/messages/obstacle.hpp"
#include "control/footstep/footstep_geometry.hpp"
#include "control/footstep/footstep_terms.hpp"
#include "control/footstep/nominal_plan.hpp"

namespace strider::footstep::testing {

/// The paper's walk (DESIGN §6 `obstacle` scenario): `steps` footsteps of 0.2 m, width 0.2 m, 0.75 s, from t = 1 s.
inline core::ContactPlan PaperWalk(int steps, double yaw = 0.0, double x0 = 0.0, double y0 = 0.0) {
  NominalParams p;
  p.steps = steps;
  p.start_yaw_rad = yaw;
  p.start_x_m = x0;
  p.start_y_m = y0;
  core::ContactPlan plan;
  if (GenerateNominalPlan(p, &plan) != core::Status::kOk) plan.count = 0;
  plan.seq = 1;
  return plan;
}

inline core::ObstacleState Sphere(std::uint8_t id, double x, double y, double r, double vx = 0.0, double vy = 0.0) {
  core::ObstacleState o;
  o.id = id;
  o.shape = core::ShapeType::kSphere;
  o.p_WO = core::Vec3(x, y, r);  // resting on the ground
  o.v_WO = core::Vec3(vx, vy, 0.0);
  o.size = core::Vec3(r, 0.0, 0.0);
  return o;
}

/// Vertical cylinder standing on the ground.
inline core::ObstacleState Cylinder(std::uint8_t id, double x, double y, double r, double height) {
  core::ObstacleState o;
  o.id = id;
  o.shape = core::ShapeType::kCylinder;
  o.p_WO = core::Vec3(x, y, 0.5 * height);
  o.size = core::Vec3(r, height, 0.0);
  return o;
}

/// Box (axes of W) standing on the ground, half extents (hx, hy, hz).
inline core::ObstacleState Box(std::uint8_t id, double x, double y, double hx, double hy, double hz) {
  core::ObstacleState o;
  o.id = id;
  o.shape = core::ShapeType::kBox;
  o.p_WO = core::Vec3(x, y, hz);
  o.size = core::Vec3(hx, hy, hz);
  return o;
}

inline core::ObstacleSet Obstacles(std::initializer_list<core::ObstacleState> list, double t = 0.0) {
  core::ObstacleSet s;
  s.t = t;
  for (const auto& o : list) s.obstacle[static_cast<std::size_t>(s.count++)] = o;
  return s;
}

/// Exact distance from a point to an obstacle shape at centre c (positive outside, <= 0 inside) [m].
inline double PointShapeDistance(const core::Vec3& q, const core::ObstacleState& o, const core::Vec3& c) {
  switch (o.shape) {
    case core::ShapeType::kSphere:
      return (q - c).norm() - o.size.x();
    case core::ShapeType::kCylinder: {
      const double h = std::hypot(q.x() - c.x(), q.y() - c.y()) - o.size.x();
      const double v = std::abs(q.z() - c.z()) - 0.5 * o.size.y();
      if (h > 0.0 && v > 0.0) return std::hypot(h, v);
      return std::max(h, v);
    }
    case core::ShapeType::kBox: {
      const core::Vec3 d = (q - c).cwiseAbs() - o.size;
      const core::Vec3 dp = d.cwiseMax(0.0);
      if (dp.squaredNorm() > 0.0) return dp.norm();
      return d.maxCoeff();
    }
  }
  return std::numeric_limits<double>::infinity();
}

/// Independent whole-body clearance of step j of `plan` against obstacle `o` over the step's interval (the same
/// body model and interval as the optimiser, but by brute force): the column of every primitive is sampled
/// (core segment x horizontal disk rim x heights) and the obstacle's constant-velocity motion in time, and the exact
/// point-to-shape distance is minimised. Over-estimates the true distance by at most the sampling spacing.
inline double SampledClearance(const FootstepConfig& cfg, const core::ContactPlan& plan, int j,
                               const core::ObstacleState& o, double t_now, double t_meas, int n_seg = 24,
                               int n_rim = 24, int n_z = 28, int n_t = 12) {
  auto geom_of = [&](int i) {
    ContactGeom g;
    const core::Contact& c = plan.contact[static_cast<std::size_t>(i)];
    g.foot = c.foot;
    g.z = c.p_WS.z();
    g.cos_yaw = std::cos(c.yaw);
    g.sin_yaw = std::sin(c.yaw);
    return g;
  };
  auto pos = [&](int i) { return Vec2(plan.contact[static_cast<std::size_t>(i)].p_WS.head<2>()); };
  const double t_hi = t_now + cfg.prediction_horizon_s;
  auto clamp_t = [&](double t) { return std::min(std::max(t, t_now), t_hi); };
  const double ta = clamp_t(plan.contact[static_cast<std::size_t>(j - 2)].t_liftoff);
  const double tb = clamp_t(plan.contact[static_cast<std::size_t>(j)].t_liftoff);
  double best = std::numeric_limits<double>::infinity();
  {
    // Far pairs are skipped: every primitive lies within 0.5 m of the segments between contacts j-2, j-1, j, and
    // the obstacle within its bounding radius of its centre track; report a value that is certainly clear.
    const double r_obs = o.shape == core::ShapeType::kBox ? o.size.head<2>().norm() : o.size.x();
    const core::Vec3 c0 = cfg.predict_motion ? core::Vec3(o.p_WO + o.v_WO * std::max(0.0, ta - t_meas)) : o.p_WO;
    const core::Vec3 c1 = cfg.predict_motion ? core::Vec3(o.p_WO + o.v_WO * std::max(0.0, tb - t_meas)) : o.p_WO;
    double rough = std::numeric_limits<double>::infinity();
    for (int s = 0; s <= 20; ++s) {
      const Vec2 q = c0.head<2>() + (c1.head<2>() - c0.head<2>()) * (s / 20.0);
      for (const auto& seg : {std::pair<int, int>{j - 2, j}, std::pair<int, int>{j - 1, j}}) {
        double t;
        Vec2 cl;
        rough = std::min(rough, geom::PointSegmentDistance(q, pos(seg.first), pos(seg.second), &t, &cl));
      }
    }
    if (rough - r_obs - 0.5 - 0.05 > 1.0) return 1.0 + rough;
  }
  const int nprim = NumPrimitives(cfg);
  for (int k = 0; k < nprim; ++k) {
    Vec2 a, b;
    double rad, zlo, zhi;
    PrimitiveColumn(static_cast<Primitive>(k), cfg, geom_of(j), geom_of(j - 1), geom_of(j - 2), pos(j), pos(j - 1),
                    pos(j - 2), &a, &b, &rad, &zlo, &zhi);
    for (int it = 0; it < n_t; ++it) {
      const double t = n_t == 1 ? ta : ta + (tb - ta) * it / (n_t - 1);
      const core::Vec3 c = cfg.predict_motion ? core::Vec3(o.p_WO + o.v_WO * std::max(0.0, t - t_meas)) : o.p_WO;
      for (int is = 0; is < n_seg; ++is) {
        const Vec2 core_pt = a + (b - a) * (static_cast<double>(is) / (n_seg - 1));
        for (int ir = 0; ir <= 2 * n_rim; ++ir) {
          // The core point itself, then points on the rim of the horizontal disk and on its half-radius circle
          // (the caps matter for obstacles above or below the column).
          Vec2 pxy = core_pt;
          if (ir < 2 * n_rim) {
            if (!(rad > 0.0)) continue;
            const double ang = 2.0 * M_PI * (ir % n_rim) / n_rim;
            pxy += (ir < n_rim ? rad : 0.5 * rad) * Vec2(std::cos(ang), std::sin(ang));
          }
          for (int iz = 0; iz < n_z; ++iz) {
            const double z = n_z == 1 ? zlo : zlo + (zhi - zlo) * iz / (n_z - 1);
            best = std::min(best, PointShapeDistance(core::Vec3(pxy.x(), pxy.y(), z), o, c));
          }
        }
      }
    }
  }
  return best;
}

/// Min SampledClearance over the free contacts (t_touchdown > t_now + freeze margin) and all obstacles.
inline double SampledPlanClearance(const FootstepConfig& cfg, const core::ContactPlan& plan,
                                   const core::ObstacleSet& obs, double t_now) {
  double best = std::numeric_limits<double>::infinity();
  for (int j = 2; j < plan.count; ++j) {
    if (!(plan.contact[static_cast<std::size_t>(j)].t_touchdown > t_now + cfg.freeze_margin_s)) continue;
    for (int o = 0; o < obs.count; ++o)
      best = std::min(best, SampledClearance(cfg, plan, j, obs.obstacle[static_cast<std::size_t>(o)], t_now, obs.t));
  }
  return best;
}

/// Max violation of the hard relative-distance bounds over consecutive pairs with the later contact free [m].
inline double PlanBoundViolation(const FootstepConfig& cfg, const core::ContactPlan& plan, double t_now) {
  double v = 0.0;
  for (int j = 2; j < plan.count; ++j) {
    const core::Contact& c = plan.contact[static_cast<std::size_t>(j)];
    if (!(c.t_touchdown > t_now + cfg.freeze_margin_s)) continue;
    const core::Contact& p = plan.contact[static_cast<std::size_t>(j - 1)];
    ContactGeom g;
    g.foot = p.foot;
    g.cos_yaw = std::cos(p.yaw);
    g.sin_yaw = std::sin(p.yaw);
    v = std::max(v, RelativeDistanceViolation(cfg, g, p.p_WS.head<2>(), c.p_WS.head<2>()));
  }
  return v;
}

}  // namespace strider::footstep::testing
