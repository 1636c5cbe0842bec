// SPDX-License-Identifier: MIT
// Rolling-knee reduction: the constant map G from the 31 reduced coordinates to the 33 model velocities.
#pragma once

#include <array>

#include "control/core/robot_dims.hpp"

namespace strider::model {

// The model keeps both URDF knee hinges (knee_fe_jp, knee_fe_jd). The controller reduces each knee to ONE
// coordinate theta = q_jd = q_jp (the 1:1 rolling constraint of ../shared/robots/draco3/FACTS.md §4), so
//     v = G v_r,   G = d v / d v_r  (kNv x kNvReduced, constant, entries 0/1),
// with v_r = [base (6), the 25 actuated joints in core::kActuatedJoint order]; a knee column of G has a 1 in the
// jd row AND in the jp row. Reduced dynamics: M_r = G^T M G, h_r = G^T h, J_r = J G, and the generalised force
// on the reduced coordinates is G^T tau. On a knee coordinate that is tau_jp + tau_jd = tau_jd, because jp is
// passive (no actuator torque); the constraint force that keeps q_jp = q_jd does no work along G and drops out.
// (The hardware actuator then sees the total knee angle 2 theta and the torque tau_jd / 2: that scaling lives in
// the joint I/O layer, not here.)
//
// Every function below is index arithmetic on fixed-size types: allocation-free, bounded, @rt safe.

/// Reduced configuration: [p_WB (3), quat_WB (x y z w), the 25 actuated joint angles in kActuatedJoint order].
using ReducedConfigVector = Eigen::Matrix<double, 7 + core::kNumActuated, 1>;
using MatrixNr = Eigen::Matrix<double, core::kNvReduced, core::kNvReduced>;  ///< reduced mass matrix
using MatrixNvxNr = Eigen::Matrix<double, core::kNv, core::kNvReduced>;      ///< G
using Matrix6xNr = Eigen::Matrix<double, 6, core::kNvReduced>;               ///< reduced frame Jacobian
using Matrix3xNr = Eigen::Matrix<double, 3, core::kNvReduced>;               ///< reduced CoM Jacobian

namespace knee_detail {
constexpr std::array<int, core::kNvReduced> MakeReducedToFull() {
  std::array<int, core::kNvReduced> m{};
  for (int i = 0; i < core::kNumBaseDofs; ++i) m[static_cast<std::size_t>(i)] = i;
  for (int a = 0; a < core::kNumActuated; ++a)
    m[static_cast<std::size_t>(core::kNumBaseDofs + a)] =
        core::kNumBaseDofs + core::kActuatedJoint[static_cast<std::size_t>(a)];
  return m;
}
}  // namespace knee_detail

/// Full velocity index (0..kNv-1) of each reduced coordinate (0..kNvReduced-1); knees map to their jd.
inline constexpr std::array<int, core::kNvReduced> kReducedToFull = knee_detail::MakeReducedToFull();
/// Reduced index of each knee coordinate (index 0 = left, 1 = right).
inline constexpr std::array<int, 2> kReducedKnee = {
    core::kNumBaseDofs + core::kJointToActuated[static_cast<std::size_t>(core::kKneeJd[0])],
    core::kNumBaseDofs + core::kJointToActuated[static_cast<std::size_t>(core::kKneeJd[1])]};
/// Full velocity index of each passive knee_fe_jp (follows the knee coordinate of the same leg).
inline constexpr std::array<int, 2> kFullKneeJp = {core::kNumBaseDofs + core::kKneeJp[0],
                                                   core::kNumBaseDofs + core::kKneeJp[1]};

/// The coupling matrix G (kNv x kNvReduced), for tests and offline use; prefer the index functions below.
/// @rt safe
inline MatrixNvxNr KneeCouplingMatrix() noexcept {
  MatrixNvxNr G = MatrixNvxNr::Zero();
  for (int r = 0; r < core::kNvReduced; ++r) G(kReducedToFull[static_cast<std::size_t>(r)], r) = 1.0;
  for (int leg = 0; leg < 2; ++leg)
    G(kFullKneeJp[static_cast<std::size_t>(leg)], kReducedKnee[static_cast<std::size_t>(leg)]) = 1.0;
  return G;
}

/// v_r from v (dim kNv): keeps the base and the actuated rates; a knee takes qd_jd (jp is assumed equal).
/// @rt safe
inline core::ReducedVector ReduceVelocity(const core::VelocityVector& v) noexcept {
  core::ReducedVector vr;
  for (int r = 0; r < core::kNvReduced; ++r) vr(r) = v(kReducedToFull[static_cast<std::size_t>(r)]);
  return vr;
}

/// v = G v_r (dim kNv): the knee rate is copied to jp and jd. Also for accelerations. @rt safe
inline core::VelocityVector ExpandVelocity(const core::ReducedVector& vr) noexcept {
  core::VelocityVector v;
  for (int r = 0; r < core::kNvReduced; ++r) v(kReducedToFull[static_cast<std::size_t>(r)]) = vr(r);
  for (int leg = 0; leg < 2; ++leg)
    v(kFullKneeJp[static_cast<std::size_t>(leg)]) = vr(kReducedKnee[static_cast<std::size_t>(leg)]);
  return v;
}

/// Full configuration (dim kNq) from a reduced one: base copied, knee angle copied to jp and jd. @rt safe
inline core::ConfigVector ExpandConfiguration(const ReducedConfigVector& qr) noexcept {
  core::ConfigVector q;
  q.head<7>() = qr.head<7>();
  for (int a = 0; a < core::kNumActuated; ++a) q(7 + core::kActuatedJoint[static_cast<std::size_t>(a)]) = qr(7 + a);
  for (int leg = 0; leg < 2; ++leg)
    q(7 + core::kKneeJp[static_cast<std::size_t>(leg)]) = q(7 + core::kKneeJd[static_cast<std::size_t>(leg)]);
  return q;
}

/// Reduced configuration from a full one: the knee takes q_jd. @rt safe
inline ReducedConfigVector ReduceConfiguration(const core::ConfigVector& q) noexcept {
  ReducedConfigVector qr;
  qr.head<7>() = q.head<7>();
  for (int a = 0; a < core::kNumActuated; ++a) qr(7 + a) = q(7 + core::kActuatedJoint[static_cast<std::size_t>(a)]);
  return qr;
}

/// h_r = G^T h (dim kNvReduced): generalised forces on the reduced coordinates; a knee gets h_jd + h_jp.
/// @rt safe
inline core::ReducedVector ReduceForce(const core::VelocityVector& h) noexcept {
  core::ReducedVector hr;
  for (int r = 0; r < core::kNvReduced; ++r) hr(r) = h(kReducedToFull[static_cast<std::size_t>(r)]);
  for (int leg = 0; leg < 2; ++leg)
    hr(kReducedKnee[static_cast<std::size_t>(leg)]) += h(kFullKneeJp[static_cast<std::size_t>(leg)]);
  return hr;
}

/// Full torque vector (dim kNv) from reduced generalised forces tau_r (base entries copied, normally zero): the
/// knee's force goes to jd and the passive jp gets 0 (so that G^T tau == tau_r). @rt safe
inline core::VelocityVector ExpandTorque(const core::ReducedVector& tau_r) noexcept {
  core::VelocityVector tau;
  for (int r = 0; r < core::kNvReduced; ++r) tau(kReducedToFull[static_cast<std::size_t>(r)]) = tau_r(r);
  for (int leg = 0; leg < 2; ++leg) tau(kFullKneeJp[static_cast<std::size_t>(leg)]) = 0.0;
  return tau;
}

/// J_r = J G for any row count (Jacobians: Rows = 3 or 6): knee column = column jd + column jp. @rt safe
template <int Rows>
void ReduceJacobian(const Eigen::Matrix<double, Rows, core::kNv>& J,
                    Eigen::Matrix<double, Rows, core::kNvReduced>* J_r) noexcept {
  for (int r = 0; r < core::kNvReduced; ++r) J_r->col(r) = J.col(kReducedToFull[static_cast<std::size_t>(r)]);
  for (int leg = 0; leg < 2; ++leg)
    J_r->col(kReducedKnee[static_cast<std::size_t>(leg)]) += J.col(kFullKneeJp[static_cast<std::size_t>(leg)]);
}

/// M_r = G^T M G (kNvReduced x kNvReduced, symmetric) from the full mass matrix M (kNv x kNv). @rt safe
inline void ReduceMassMatrix(const Eigen::Matrix<double, core::kNv, core::kNv>& M, MatrixNr* M_r) noexcept {
  // T = M G gathers columns (a knee column is column jd + column jp), then G^T T gathers rows the same way.
  Eigen::Matrix<double, core::kNv, core::kNvReduced> T;
  ReduceJacobian<core::kNv>(M, &T);
  for (int r = 0; r < core::kNvReduced; ++r) M_r->row(r) = T.row(kReducedToFull[static_cast<std::size_t>(r)]);
  for (int leg = 0; leg < 2; ++leg)
    M_r->row(kReducedKnee[static_cast<std::size_t>(leg)]) += T.row(kFullKneeJp[static_cast<std::size_t>(leg)]);
  // The knee-knee entries were summed in different orders on the two sides of the diagonal: mirror the knee
  // rows so that M_r == M_r^T holds exactly (every other entry is a copy or the same sum).
  for (int leg = 0; leg < 2; ++leg) {
    const int k = kReducedKnee[static_cast<std::size_t>(leg)];
    M_r->col(k) = M_r->row(k).transpose();
  }
}

}  // namespace strider::model
