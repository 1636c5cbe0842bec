// SPDX-License-Identifier: MIT
// Swing-foot reference between liftoff and touchdown: minimum-jerk blend in x-y and a sin^2 bump in z (zero
// vertical velocity at both ends), ending slightly below the surface so the foot is sure to touch down on time.
#pragma once

#include <cmath>

#include "control/core/robot_dims.hpp"

namespace strider::wbc {

struct SwingPoint {
  core::Vec3 p = core::Vec3::Zero();
  core::Vec3 v = core::Vec3::Zero();
  core::Vec3 a = core::Vec3::Zero();
};

/// @param p0 sole position at liftoff [m]; @param p1 touchdown target (on the surface) [m]
/// @param t0 liftoff time, @param t1 touchdown time [s] (t1 > t0); @param height apex above the higher end [m]
/// @param sink how far below the surface the reference ends [m]; @param t query time [s] (clamped to [t0, t1])
/// @rt safe
inline SwingPoint EvalSwing(const core::Vec3& p0, const core::Vec3& p1, double t0, double t1, double height,
                            double sink, double t) noexcept {
  SwingPoint out;
  const double T = t1 - t0 > 1e-3 ? t1 - t0 : 1e-3;
  double s = (t - t0) / T;
  s = s < 0.0 ? 0.0 : (s > 1.0 ? 1.0 : s);
  // Minimum-jerk blend b(s) = 10 s^3 - 15 s^4 + 6 s^5 and its derivatives.
  const double s2 = s * s, s3 = s2 * s;
  const double b = s3 * (10.0 - 15.0 * s + 6.0 * s2);
  const double db = 30.0 * s2 * (1.0 - s) * (1.0 - s);
  const double ddb = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s);
  const core::Vec3 d = p1 - p0;
  out.p.head<2>() = p0.head<2>() + d.head<2>() * b;
  out.v.head<2>() = d.head<2>() * (db / T);
  out.a.head<2>() = d.head<2>() * (ddb / (T * T));
  // Vertical: blend of the end heights (p1.z - sink at the end), plus the bump.
  const double z0 = p0.z(), z1 = p1.z() - sink;
  const double top = (p0.z() > p1.z() ? p0.z() : p1.z()) + height;
  const double sp = std::sin(M_PI * s), cp = std::cos(M_PI * s);
  const double bump = sp * sp, dbump = 2.0 * M_PI * sp * cp, ddbump = 2.0 * M_PI * M_PI * (cp * cp - sp * sp);
  const double base = z0 + (z1 - z0) * b;
  const double amp = top - 0.5 * (z0 + z1);
  out.p.z() = base + amp * bump;
  out.v.z() = ((z1 - z0) * db + amp * dbump) / T;
  out.a.z() = ((z1 - z0) * ddb + amp * ddbump) / (T * T);
  if (t >= t1 || t <= t0) {
    out.v.setZero();
    out.a.setZero();
  }
  return out;
}

/// x-y swing path that can be retargeted mid-swing without a jump: a quintic from the state (p, v, a) at its start
/// to (target, 0, 0) at touchdown. Started at liftoff from rest it is exactly EvalSwing's minimum-jerk blend; when
/// the target moves, Retarget() starts a new quintic from the current reference state, so position, velocity and
/// acceleration stay continuous (re-evaluating EvalSwing with the new end point instead would jump by
/// (new - old) b(s): 13 cm at s = 0.75 for a 15 cm change). @rt safe
class SwingPathXY {
 public:
  using Vec2 = Eigen::Vector2d;

  /// From rest at `p0` at time t0 toward `target`, landing at t1 (> t0).
  void Start(const Vec2& p0, const Vec2& target, double t0, double t1) noexcept {
    Anchor(p0, Vec2::Zero(), Vec2::Zero(), target, t0, t1);
  }
  /// Moves the end point to `target` (and the touchdown time to t1) from the reference state at time t.
  void Retarget(const Vec2& target, double t, double t1) noexcept {
    Vec2 p, v, a;
    Eval(t, &p, &v, &a);
    Anchor(p, v, a, target, t, t1);
  }
  /// The reference at time t (held at the end point after t1, at the start state before the start time).
  void Eval(double t, Vec2* p, Vec2* v, Vec2* a) const noexcept {
    const double tau = t < ts_ ? 0.0 : (t > t1_ ? t1_ - ts_ : t - ts_);
    const double t2 = tau * tau, t3 = t2 * tau, t4 = t3 * tau, t5 = t4 * tau;
    *p = p0_ + v0_ * tau + 0.5 * a0_ * t2 + c3_ * t3 + c4_ * t4 + c5_ * t5;
    *v = v0_ + a0_ * tau + 3.0 * c3_ * t2 + 4.0 * c4_ * t3 + 5.0 * c5_ * t4;
    *a = a0_ + 6.0 * c3_ * tau + 12.0 * c4_ * t2 + 20.0 * c5_ * t3;
    if (t >= t1_) {
      v->setZero();
      a->setZero();
    }
  }
  const Vec2& target() const noexcept { return p1_; }
  double touchdown_time() const noexcept { return t1_; }

 private:
  void Anchor(const Vec2& p0, const Vec2& v0, const Vec2& a0, const Vec2& p1, double ts, double t1) noexcept {
    const double T = t1 - ts > 1e-3 ? t1 - ts : 1e-3;
    const Vec2 h = p1 - p0;
    p0_ = p0;
    v0_ = v0;
    a0_ = a0;
    p1_ = p1;
    ts_ = ts;
    t1_ = ts + T;
    // End velocity and acceleration zero: the standard quintic boundary-value coefficients.
    c3_ = (20.0 * h - 12.0 * v0 * T - 3.0 * a0 * T * T) / (2.0 * T * T * T);
    c4_ = (-30.0 * h + 16.0 * v0 * T + 3.0 * a0 * T * T) / (2.0 * T * T * T * T);
    c5_ = (12.0 * h - 6.0 * v0 * T - a0 * T * T) / (2.0 * T * T * T * T * T);
  }
  Vec2 p0_ = Vec2::Zero(), v0_ = Vec2::Zero(), a0_ = Vec2::Zero(), p1_ = Vec2::Zero();
  Vec2 c3_ = Vec2::Zero(), c4_ = Vec2::Zero(), c5_ = Vec2::Zero();
  double ts_ = 0.0, t1_ = 1.0;
};

}  // namespace strider::wbc
