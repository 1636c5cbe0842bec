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

}  // namespace strider::wbc
