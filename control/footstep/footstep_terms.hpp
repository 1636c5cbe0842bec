// SPDX-License-Identifier: MIT
// Configuration and residual blocks of the contact-space local planner (paper Sec. III, eq. 3-7), shared by the
// fixed-size optimiser and by reference solvers (the Ceres cross-check in the tests).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "control/core/robot_dims.hpp"
#include "control/footstep/footstep_geometry.hpp"

namespace strider::footstep {

using Vec2 = geom::Vec2;
using Mat2 = Eigen::Matrix2d;

/// Whole-body footprint of one step (vertical columns over capsules = segment ⊕ disk), from DRACO3's collision
/// primitives (../shared/robots/draco3/FACTS.md §9) at the nominal stance (hip pitch axes 0.683 m above the soles).
/// Heights are above the sole of the contact; radii are horizontal [m].
struct BodyModel {
  /// Foot + leg column over the landing foot: a capsule along the foot heading with core half-length 0.06 and radius
  /// 0.08 contains the 0.22 x 0.10 sole box (corner at 0.0707 from the core end) and, laterally, the shank and knee
  /// spheres (r <= 0.065 about the leg axis).
  double foot_half_length_m = 0.06;
  double foot_radius_m = 0.08;
  /// Swing column: the swing foot and its leg travel from the foot's previous contact to the new one (half foot width
  /// 0.05 + leg margin). The foot's length at both ends is covered by the two foot columns.
  double swing_radius_m = 0.08;
  /// Top of the leg columns: hip pitch axis 0.683 m + hip sphere 0.055 m, rounded up.
  double leg_height_m = 0.75;
  /// Legs and pelvis in double stance: a capsule on the segment between the stance foot and the new contact.
  double body_radius_m = 0.08;
  /// Torso and arms above the pelvis: a disk around the midpoint of the two feet (the torso is over it in double
  /// stance) between these heights. The elbows hang 0.36 m out from the torso centre with shoulder_aa = +-0.523 and
  /// the forearms point forward (elbow = -1.57): radius 0.36 + 0.02.
  double upper_radius_m = 0.38;
  double upper_z_lo_m = 0.70;
  double upper_z_hi_m = 1.35;  ///< robot height h_r (paper Sec. VI)
};

/// Constants of the planner. Defaults and their reasons are in footstep_optimiser.cpp ("Constants").
struct FootstepConfig {
  // ---- eq. 4-5: relative distance of contact i+1 in the frame of contact i (x forward, y left) [m].
  double rd_x_min_m = -0.25;       ///< longest backward step
  double rd_x_max_m = 0.40;        ///< longest forward step
  double rd_y_min_m = 0.12;        ///< inner bound on |y|: foot width 0.10 + 0.02 gap (the walking controller: 0.16)
  double rd_y_max_m = 0.45;        ///< outer bound on |y|: reach (the walking controller uses 0.35, for balance)
  double rd_margin_m = 0.01;       ///< the barrier starts this far inside the bounds so the hard bounds hold
  double rd_sharpness_per_m = 10.0;  ///< S of eq. 4 (paper: S = 10)
  double rd_sigma_m = 1e-3;        ///< barrier slope at its start is 1/rd_sigma_m
  // ---- eq. 6: collision.
  double d_th_m = 0.2;             ///< activation threshold d_th (paper: 0.2 m)
  double collision_margin_m = 0.01;  ///< internal margin: active below d_th + margin so d >= d_th at the optimum
  double collision_sigma_m = 0.01;   ///< S of eq. 6 (muvt: 0.01 m), exponent n = 1
  // ---- prior toward the input positions (not in the paper; makes the problem well posed away from obstacles),
  // in the frame of each contact: stiffer along the heading than across it, so side-stepping is preferred over
  // changing the step length (the gait's progress, which the MPC timing assumes).
  double prior_sigma_along_m = 0.15;   ///< along the contact's heading [m]
  double prior_sigma_across_m = 0.5;   ///< across it [m]
  // ---- beyond the paper (each on by default).
  bool whole_body = true;          ///< false: distance from the contact point only (paper)
  BodyModel body{};
  bool predict_motion = true;      ///< false: obstacles frozen at their measured position (paper)
  double prediction_horizon_s = 3.0;  ///< constant-velocity prediction stops this long after t_now [s]
  bool side_choice = true;         ///< false: plain local solve from the initial guess
  // ---- variables and solver.
  /// Contacts landing within this time of t_now are fixed [s]: a swing foot cannot be redirected much later than
  /// this (0.25 s is the second half of the 0.6 s swings of the default gait; at 0.1 s the campaign's late
  /// re-plans sent the foot 0.13 m sideways in its last 0.12 s and the robot fell).
  double freeze_margin_s = 0.25;
  bool warm_start = true;
  int max_iterations = 30;         ///< LM iterations per candidate (accepted + rejected steps)
  double function_tolerance = 3e-4;   ///< stop when the relative cost decrease of a step is below this
  double gradient_tolerance = 1e-8;   ///< stop when max |J^T e| is below this
  double parameter_tolerance = 1e-8;  ///< stop when |step| <= tol (|x| + tol)
  double initial_trust_radius = 1e4;  ///< 1 / initial LM damping
  double lookahead_m = 0.05;       ///< rows within this distance of activation enter the step model [m]
  int max_inner_iterations = 6;    ///< semismooth Newton steps per LM step model
};

/// Returns true when every field of `c` is finite and in range (bounds ordered, positive scales, max_iterations in
/// [1, 1000]). @rt safe
bool ValidateConfig(const FootstepConfig& c) noexcept;

/// Per-contact constants of one solve.
struct ContactGeom {
  Vec2 p_ref = Vec2::Zero();  ///< prior target / fixed position, W [m]
  double z = 0.0;             ///< support plane height [m]
  double cos_yaw = 1.0;
  double sin_yaw = 0.0;
  std::uint8_t foot = core::kLeft;
  bool free = false;
  double t_a = 0.0;           ///< the step occupies the footprint during [t_a, t_b] (for the prediction) [s]
  double t_b = 0.0;
};

/// An obstacle as seen by one contact: its horizontal core swept over that contact's interval, and its extent.
struct ObstacleFootprint {
  geom::Polygon poly{};       ///< horizontal core (sphere/cylinder: centre track; box: swept rectangle), W [m]
  double radius = 0.0;        ///< sphere/cylinder radius [m] (0 for a box)
  bool sphere = false;        ///< the radius is subtracted after combining with the vertical gap
  double z_lo = 0.0;          ///< vertical extent (sphere: of its centre track) [m]
  double z_hi = 0.0;
  Vec2 bound_c = Vec2::Zero();  ///< bounding circle of the horizontal set (radius included) [m]
  double bound_r = 0.0;
  std::uint8_t id = 0;
};

/// Robot primitives of a step (whole-body footprint). kFoot depends on contact j, kSwing on j-2 and j, kBody and
/// kUpper (midpoint of the two) on j-1 and j.
enum class Primitive : std::uint8_t { kFoot = 0, kSwing = 1, kBody = 2, kUpper = 3 };
inline constexpr int kNumPrimitives = 4;

/// Number of primitives evaluated per (contact, obstacle) under `c` (1 without the whole-body model).
inline int NumPrimitives(const FootstepConfig& c) { return c.whole_body ? kNumPrimitives : 1; }

/// Robot column of primitive k of step j: the core segment [a, b], its radius and vertical extent [m]. @rt safe
inline void PrimitiveColumn(Primitive k, const FootstepConfig& c, const ContactGeom& gj, const ContactGeom& gjm1,
                            const ContactGeom& gjm2, const Vec2& pj, const Vec2& pjm1, const Vec2& pjm2, Vec2* a,
                            Vec2* b, double* radius, double* z_lo, double* z_hi) noexcept {
  const BodyModel& m = c.body;
  switch (k) {
    case Primitive::kFoot: {
      const double l = c.whole_body ? m.foot_half_length_m : 0.0;
      const Vec2 h(l * gj.cos_yaw, l * gj.sin_yaw);
      *a = pj - h;
      *b = pj + h;
      *radius = c.whole_body ? m.foot_radius_m : 0.0;
      *z_lo = gj.z;
      *z_hi = c.whole_body ? gj.z + m.leg_height_m : gj.z;
      return;
    }
    case Primitive::kSwing:
      *a = pjm2;
      *b = pj;
      *radius = m.swing_radius_m;
      *z_lo = geom::Min(gj.z, gjm2.z);
      *z_hi = geom::Max(gj.z, gjm2.z) + m.leg_height_m;
      return;
    case Primitive::kBody:
      *a = pjm1;
      *b = pj;
      *radius = m.body_radius_m;
      *z_lo = geom::Min(gj.z, gjm1.z);
      *z_hi = geom::Max(gj.z, gjm1.z) + m.leg_height_m;
      return;
    case Primitive::kUpper:
      // A point core at the midpoint; a and b coincide, so the distance gradient is split half to each contact,
      // which is exactly d(midpoint)/d(contact).
      *a = 0.5 * (pjm1 + pj);
      *b = *a;
      *radius = m.upper_radius_m;
      *z_lo = geom::Min(gj.z, gjm1.z) + m.upper_z_lo_m;
      *z_hi = geom::Max(gj.z, gjm1.z) + m.upper_z_hi_m;
      return;
  }
}

/// Whole-body signed distance [m] between primitive `k` of step j and obstacle `f` (exact for the column model),
/// with its gradient with respect to the horizontal positions of contacts j, j-1, j-2 (W). @rt safe
inline double PrimitiveDistance(Primitive k, const FootstepConfig& c, const ContactGeom& gj, const ContactGeom& gjm1,
                                const ContactGeom& gjm2, const Vec2& pj, const Vec2& pjm1, const Vec2& pjm2,
                                const ObstacleFootprint& f, Vec2* d_pj, Vec2* d_pjm1, Vec2* d_pjm2) noexcept {
  Vec2 a = pj, b = pj;
  double radius = 0.0, z_lo = gj.z, z_hi = gj.z;
  PrimitiveColumn(k, c, gj, gjm1, gjm2, pj, pjm1, pjm2, &a, &b, &radius, &z_lo, &z_hi);
  d_pj->setZero();
  d_pjm1->setZero();
  d_pjm2->setZero();
  const geom::SegmentDistance s = geom::SegmentPolygonSignedDistance(a, b, f.poly);
  const double h = s.d - radius - (f.sphere ? 0.0 : f.radius);
  const double g = geom::IntervalGap(z_lo, z_hi, f.z_lo, f.z_hi);
  double dd_dh = 0.0;
  double d = geom::CombineHorizontalVertical(h, g, &dd_dh);
  if (f.sphere) d -= f.radius;
  if (dd_dh != 0.0) {
    // a belongs to contact j (foot), j-2 (swing) or j-1 (body, upper); b to contact j.
    Vec2* da = k == Primitive::kFoot ? d_pj : (k == Primitive::kSwing ? d_pjm2 : d_pjm1);
    *da += dd_dh * s.grad_a;
    *d_pj += dd_dh * s.grad_b;
  }
  return d;
}

/// Coarsest lower bound of PrimitiveDistance's horizontal part: bounding circle of the primitive against the
/// obstacle's bounding circle (valid where positive). @rt safe
inline double PrimitiveCircleBound(Primitive k, const FootstepConfig& c, const ContactGeom& gj, const Vec2& pj,
                                   const Vec2& pjm1, const Vec2& pjm2, const ObstacleFootprint& f) noexcept {
  const BodyModel& m = c.body;
  Vec2 mid;
  double reach;
  switch (k) {
    case Primitive::kSwing:
      mid = 0.5 * (pj + pjm2);
      reach = 0.5 * (pj - pjm2).norm() + m.swing_radius_m;
      break;
    case Primitive::kBody:
      mid = 0.5 * (pj + pjm1);
      reach = 0.5 * (pj - pjm1).norm() + m.body_radius_m;
      break;
    case Primitive::kUpper:
      mid = 0.5 * (pj + pjm1);
      reach = m.upper_radius_m;
      break;
    default:
      mid = pj;
      reach = c.whole_body ? m.foot_half_length_m + m.foot_radius_m : 0.0;
      break;
  }
  (void)gj;
  return (mid - f.bound_c).norm() - reach - f.bound_r;
}

/// Cheap lower bound of PrimitiveDistance (the obstacle's bounding circle against the core segment, and the
/// vertical gap); when it is at or above the activation distance the collision residual is exactly zero. Valid as a
/// bound where it is positive. @rt safe
inline double PrimitiveDistanceLowerBound(Primitive k, const FootstepConfig& c, const ContactGeom& gj,
                                          const ContactGeom& gjm1, const ContactGeom& gjm2, const Vec2& pj,
                                          const Vec2& pjm1, const Vec2& pjm2, const ObstacleFootprint& f) noexcept {
  Vec2 a = pj, b = pj, q;
  double radius = 0.0, z_lo = gj.z, z_hi = gj.z, t = 0.0;
  PrimitiveColumn(k, c, gj, gjm1, gjm2, pj, pjm1, pjm2, &a, &b, &radius, &z_lo, &z_hi);
  const double h = geom::PointSegmentDistance(f.bound_c, a, b, &t, &q) - radius - f.bound_r;
  // The sphere's radius is in bound_r; its z extent is that of the centre, so widen it by the radius here.
  const double r_z = f.sphere ? f.radius : 0.0;
  const double g = geom::IntervalGap(z_lo, z_hi, f.z_lo - r_z, f.z_hi + r_z);
  return h > g ? h : g;
}

/// Collision residual (eq. 6 with n = 1): e = (d_act - d) / sigma_c when d < d_act = d_th + margin, else 0; writes
/// de/dp for contacts j, j-1, j-2 (zero when inactive). @rt safe
inline double CollisionResidual(Primitive k, const FootstepConfig& c, const ContactGeom& gj, const ContactGeom& gjm1,
                                const ContactGeom& gjm2, const Vec2& pj, const Vec2& pjm1, const Vec2& pjm2,
                                const ObstacleFootprint& f, Vec2* e_pj, Vec2* e_pjm1, Vec2* e_pjm2) noexcept {
  const double d_act = c.d_th_m + c.collision_margin_m;
  if (PrimitiveDistanceLowerBound(k, c, gj, gjm1, gjm2, pj, pjm1, pjm2, f) >= d_act) {
    e_pj->setZero();
    e_pjm1->setZero();
    e_pjm2->setZero();
    return 0.0;
  }
  const double d = PrimitiveDistance(k, c, gj, gjm1, gjm2, pj, pjm1, pjm2, f, e_pj, e_pjm1, e_pjm2);
  if (!(d < d_act)) {
    e_pj->setZero();
    e_pjm1->setZero();
    e_pjm2->setZero();
    return 0.0;
  }
  const double w = -1.0 / c.collision_sigma_m;
  *e_pj *= w;
  *e_pjm1 *= w;
  *e_pjm2 *= w;
  return (d_act - d) / c.collision_sigma_m;
}

/// One-sided exponential barrier of eq. 4 (dead zone): phi(v) = (exp(S v) - 1) / (S sigma) for a violation v > 0
/// of the (margin-shrunk) bound, continued linearly beyond v = 2 m so it never overflows; writes phi'(v). @rt safe
inline double Barrier(double v, double S, double sigma, double* dphi) noexcept {
  constexpr double kLinearFrom = 2.0;
  const double vv = v < kLinearFrom ? v : kLinearFrom;
  const double ex = std::exp(S * vv);
  *dphi = ex / sigma;
  double phi = (ex - 1.0) / (S * sigma);
  if (v > kLinearFrom) phi += *dphi * (v - kLinearFrom);
  return phi;
}

/// Relative-distance residual (eq. 4-5) of the pair (i, i+1): d = R_i^T (p_{i+1} - p_i) in the frame of contact i,
/// bounds x in [x_min, x_max], y in [y_min, y_max] if contact i is the right foot and in [-y_max, -y_min] if it is
/// the left foot. e_a = phi(d_a - hi_a) above, -phi(lo_a - d_a) below, 0 inside (bounds shrunk by rd_margin_m).
/// Writes de/dp_i and de/dp_{i+1} (2 x 2). @rt safe
inline Vec2 RelativeDistanceResidual(const FootstepConfig& c, const ContactGeom& gi, const Vec2& pi, const Vec2& pn,
                                     Mat2* e_pi, Mat2* e_pn) noexcept {
  const Vec2 dp = pn - pi;
  const double dx = gi.cos_yaw * dp.x() + gi.sin_yaw * dp.y();
  const double dy = -gi.sin_yaw * dp.x() + gi.cos_yaw * dp.y();
  const double mg = c.rd_margin_m;
  const bool left = gi.foot == core::kLeft;
  const double lo[2] = {c.rd_x_min_m + mg, left ? -c.rd_y_max_m + mg : c.rd_y_min_m + mg};
  const double hi[2] = {c.rd_x_max_m - mg, left ? -c.rd_y_min_m - mg : c.rd_y_max_m - mg};
  const double d[2] = {dx, dy};
  // Rows of R_i^T: x = (cos, sin), y = (-sin, cos).
  const Vec2 row[2] = {Vec2(gi.cos_yaw, gi.sin_yaw), Vec2(-gi.sin_yaw, gi.cos_yaw)};
  Vec2 e = Vec2::Zero();
  for (int a = 0; a < 2; ++a) {
    double de_dd = 0.0;
    if (d[a] > hi[a]) {
      e[a] = Barrier(d[a] - hi[a], c.rd_sharpness_per_m, c.rd_sigma_m, &de_dd);
    } else if (d[a] < lo[a]) {
      e[a] = -Barrier(lo[a] - d[a], c.rd_sharpness_per_m, c.rd_sigma_m, &de_dd);
    }
    e_pn->row(a) = de_dd * row[a].transpose();
    e_pi->row(a) = -de_dd * row[a].transpose();
  }
  return e;
}

/// Violation [m] of the relative-distance bounds of the pair (i, i+1), shrunk by `margin` (0: the hard bounds);
/// 0 when they hold. @rt safe
inline double RelativeDistanceViolation(const FootstepConfig& c, const ContactGeom& gi, const Vec2& pi,
                                        const Vec2& pn, double margin = 0.0) noexcept {
  const Vec2 dp = pn - pi;
  const double dx = gi.cos_yaw * dp.x() + gi.sin_yaw * dp.y();
  const double dy = -gi.sin_yaw * dp.x() + gi.cos_yaw * dp.y();
  const bool left = gi.foot == core::kLeft;
  const double ylo = (left ? -c.rd_y_max_m : c.rd_y_min_m) + margin;
  const double yhi = (left ? -c.rd_y_min_m : c.rd_y_max_m) - margin;
  double v = 0.0;
  v = geom::Max(v, dx - (c.rd_x_max_m - margin));
  v = geom::Max(v, (c.rd_x_min_m + margin) - dx);
  v = geom::Max(v, dy - yhi);
  v = geom::Max(v, ylo - dy);
  return v;
}

/// Prior residual in the frame of the contact: e = (t.(p - p_ref) / sigma_along, n.(p - p_ref) / sigma_across) with
/// t = (cos yaw, sin yaw), n = (-sin yaw, cos yaw); writes de/dp (2 x 2). @rt safe
inline Vec2 PriorResidual(const FootstepConfig& c, const ContactGeom& g, const Vec2& p, Mat2* e_p = nullptr) noexcept {
  const Vec2 d = p - g.p_ref;
  const double ia = 1.0 / c.prior_sigma_along_m, ic = 1.0 / c.prior_sigma_across_m;
  if (e_p != nullptr) *e_p << ia * g.cos_yaw, ia * g.sin_yaw, -ic * g.sin_yaw, ic * g.cos_yaw;
  return Vec2(ia * (g.cos_yaw * d.x() + g.sin_yaw * d.y()), ic * (-g.sin_yaw * d.x() + g.cos_yaw * d.y()));
}

}  // namespace strider::footstep
