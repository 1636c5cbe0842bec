// SPDX-License-Identifier: MIT
// Minimal fixed-size spatial algebra (Featherstone, RBDA ch. 2) used inside the rigid-body algorithms.
#pragma once

#include <Eigen/Core>

#include "control/core/robot_dims.hpp"

namespace strider::model {

using core::Mat3;
using core::Vec3;

// Conventions: every spatial quantity is expressed in ONE fixed frame A (axes of W, origin at a reference point),
// and stored linear part first, like Pinocchio (Featherstone writes [angular; linear]; only the order differs).
//   Motion {lin, ang}: ang = angular velocity w, lin = velocity of the material point at A's origin.
//   Force  {lin, ang}: lin = resultant force f, ang = moment about A's origin.
// Members are left uninitialised on purpose (workspace arrays are written before they are read).

/// Spatial motion vector (twist or spatial acceleration) in a fixed frame, linear part first.
struct Motion {
  Vec3 lin;  ///< linear part [m/s] or [m/s^2], at the frame origin
  Vec3 ang;  ///< angular part [rad/s] or [rad/s^2]
};

/// Spatial force vector (wrench or momentum) in a fixed frame, linear part first.
struct Force {
  Vec3 lin;  ///< force [N] (or linear momentum [kg m/s])
  Vec3 ang;  ///< moment about the frame origin [N m] (or angular momentum [kg m^2/s])
};

/// Rigid-body inertia about the origin of a fixed frame, in compact form (RBDA §2.13): mass m, first moment
/// h = m c (c = CoM in the frame) and rotational inertia I_o about the origin (I_o = I_c + m [c]x^T [c]x).
/// Inertias of bodies expressed in the same frame add by adding the three members.
struct Inertia {
  double m;  ///< [kg]
  Vec3 h;    ///< [kg m]
  Mat3 I_o;  ///< [kg m^2], symmetric

  void SetZero() {
    m = 0.0;
    h.setZero();
    I_o.setZero();
  }
  void Add(const Inertia& o) {
    m += o.m;
    h += o.h;
    I_o += o.I_o;
  }
};

/// v x m (RBDA eq. 2.31, reordered linear-first): derivative of a motion vector m moving with velocity v.
inline Motion CrossMotion(const Motion& v, const Motion& m) {
  return Motion{v.ang.cross(m.lin) + v.lin.cross(m.ang), v.ang.cross(m.ang)};
}

/// v x* f (RBDA eq. 2.32, reordered linear-first): derivative of a force vector f moving with velocity v.
inline Force CrossForce(const Motion& v, const Force& f) {
  return Force{v.ang.cross(f.lin), v.lin.cross(f.lin) + v.ang.cross(f.ang)};
}

/// I v: momentum of a body of inertia I moving with twist v (both about the same origin).
inline Force Apply(const Inertia& I, const Motion& v) {
  return Force{I.m * v.lin - I.h.cross(v.ang), I.h.cross(v.lin) + I.I_o * v.ang};
}

/// Power pairing m . f.
inline double Dot(const Motion& m, const Force& f) { return m.lin.dot(f.lin) + m.ang.dot(f.ang); }

/// Matrix [x]x with [x]x y = x cross y.
inline Mat3 Skew(const Vec3& x) {
  Mat3 S;
  S << 0.0, -x.z(), x.y(), x.z(), 0.0, -x.x(), -x.y(), x.x(), 0.0;
  return S;
}

}  // namespace strider::model
