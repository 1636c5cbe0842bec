// SPDX-License-Identifier: MIT
// Small closed-form helpers of the SRBD transcription: quaternion product, homogeneous rotation matrix and its
// derivatives, and the unit-preserving quaternion increment with its first and second derivatives.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>

#include "control/core/robot_dims.hpp"

namespace strider::mpc::detail {

using core::Mat3;
using core::Vec3;
using Quat4 = Eigen::Vector4d;  // (x y z w)

inline Mat3 Skew(const Vec3& v) {
  Mat3 s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

// Hamilton product p (x) q, storage (x y z w).
inline Quat4 QuatMul(const Quat4& p, const Quat4& q) {
  const Vec3 pv = p.head<3>();
  const Vec3 qv = q.head<3>();
  Quat4 r;
  r.head<3>() = p[3] * qv + q[3] * pv + pv.cross(qv);
  r[3] = p[3] * q[3] - pv.dot(qv);
  return r;
}

// Homogeneous rotation matrix R(q) = |q|^2 R(q/|q|): a pure quadratic form in q, so its second derivatives are
// constants. Equal to the rotation matrix of q on the unit sphere, where every feasible iterate lies (see
// srbd_problem.hpp).
inline Mat3 RotHom(const Quat4& q) {
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  Mat3 r;
  r << w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y),  //
      2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x),   //
      2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z;
  return r;
}

// dR/dq_c at q (linear in q). Because R is homogeneous of degree 2, d2R/dq_c dq_d = RotHomDeriv(e_d, c).
inline Mat3 RotHomDeriv(const Quat4& q, int c) {
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  Mat3 d;
  switch (c) {
    case 0:
      d << x, y, z, y, -x, -w, z, w, -x;
      break;
    case 1:
      d << -y, x, w, x, y, z, -w, z, -y;
      break;
    case 2:
      d << -z, -w, x, w, -z, y, x, y, z;
      break;
    default:
      d << w, -z, y, z, w, -x, -y, x, w;
      break;
  }
  return 2.0 * d;
}

// Unit increment h(u) = (u, 1) / sqrt(1 + |u|^2), u = (dt/2) w (w in W, so q_next = h (x) q): the rotation by
// 2 atan(|w| dt / 2) about w (a Cayley map; it differs from exp(w dt / 2) by O((|w| dt)^3) and has |h| = 1 exactly,
// so h (x) q keeps |q|).
struct Increment {
  Quat4 h;                         // h(u)
  Eigen::Matrix<double, 4, 3> dh;  // dh/du
  std::array<Mat3, 4> d2h;         // d2h_c / du du (symmetric)
};

inline void EvalIncrement(const Vec3& u, bool second, Increment* out) {
  const double n = 1.0 / std::sqrt(1.0 + u.squaredNorm());
  const double n3 = n * n * n;
  out->h.head<3>() = n * u;
  out->h[3] = n;
  // d(n u_v)/du_a = n delta_va - n^3 u_v u_a ; dn/du_a = -n^3 u_a
  out->dh.topRows<3>() = n * Mat3::Identity() - n3 * u * u.transpose();
  out->dh.row(3) = -n3 * u.transpose();
  if (!second) return;
  // d2n/du_a du_b = -n^3 delta_ab + 3 n^5 u_a u_b
  const Mat3 d2n = -n3 * Mat3::Identity() + 3.0 * n3 * n * n * u * u.transpose();
  const Vec3 dn = -n3 * u;
  for (int v = 0; v < 3; ++v) {
    Mat3 m = u[v] * d2n;
    m.row(v) += dn.transpose();
    m.col(v) += dn;
    out->d2h[static_cast<std::size_t>(v)] = m;
  }
  out->d2h[3] = d2n;
}

}  // namespace strider::mpc::detail
