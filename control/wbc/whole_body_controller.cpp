// SPDX-License-Identifier: MIT
// Weighted whole-body QP (in the spirit of the IHWBC/TSID family): variables x = [qdd_r (31), f (12 per stance
// foot: 4 sole corners x 3, world frame)].
//   equalities:   floating-base rows of  M_r qdd + h_r = S^T tau + sum J_c^T f   (6)
//                 stance sole: J_s qdd + Jdot_s v = -D v_s                        (6 per stance foot)
//   inequalities: friction pyramid |f_x|, |f_y| <= mu f_z (flat ground), fz_min <= f_z <= fz_max per corner;
//                 |tau_a| <= tau_max with tau_a = M_a qdd + h_a - sum J_c,a^T f   (25)
//   objective:    CoM, torso orientation, swing-foot pose, per-foot force/moment from the MPC, joint posture,
//                 angular-momentum damping, regularisation.
#include "control/wbc/whole_body_controller.hpp"

#include <algorithm>
#include <cmath>

#include "control/wbc/qp_solver_impl.hpp"

namespace strider::wbc {

// The controller's QP size (declared extern in whole_body_controller.hpp).
template class QpSolver<kWbcMaxVars, kWbcMaxEq, kWbcMaxIneq>;

namespace {

using core::Vec3;

Eigen::Matrix3d Skew(const Vec3& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

// Rotation error as a world-frame rotation vector taking R_cur to R_des.
Vec3 RotationError(const Eigen::Matrix3d& R_des, const Eigen::Matrix3d& R_cur) {
  const Eigen::AngleAxisd aa(R_des * R_cur.transpose());
  Vec3 e = aa.axis() * aa.angle();
  if (!e.allFinite()) e.setZero();
  return e;
}

bool Finite(const WbcReference& r) {
  bool ok = r.com_pos.allFinite() && r.com_vel.allFinite() && r.com_acc.allFinite() &&
            r.base_ori.coeffs().allFinite() && r.base_w.allFinite() && r.base_wdot.allFinite() &&
            r.posture.allFinite() && std::isfinite(r.force_weight_scale);
  for (int f = 0; f < core::kNumFeet; ++f) {
    const auto i = static_cast<std::size_t>(f);
    ok = ok && r.foot_pos[i].allFinite() && r.foot_vel[i].allFinite() && r.foot_acc[i].allFinite() &&
         std::isfinite(r.foot_yaw[i]) && r.force[i].allFinite() && r.moment[i].allFinite();
  }
  return ok && std::abs(r.base_ori.norm() - 1.0) < 1e-3;
}

}  // namespace

core::Status WholeBodyController::Init(const WbcConfig& config) {
  const bool ok = config.left_sole_frame >= 0 && config.right_sole_frame >= 0 && config.torso_frame >= 0 &&
                  config.mu > 0.0 && config.fz_min >= 0.0 && config.fz_max > config.fz_min &&
                  config.tau_limit.allFinite() && (config.tau_limit.array() > 0.0).all() && config.dt > 0.0 &&
                  config.qd_limit.allFinite() && (config.qd_limit.array() > 0.0).all() &&
                  config.velocity_limit_fraction > 0.0 && config.velocity_limit_fraction <= 1.0 &&
                  config.velocity_horizon_s >= config.dt &&
                  config.reg_qdd > 0.0 && config.reg_force > 0.0 && (config.kd_stance.array() > 0.0).all() &&
                  (config.kd_swing.array() > 0.0).all() && (config.kp_stance.array() >= 0.0).all() &&
                  (config.kp_swing.array() >= 0.0).all();
  if (!ok) return core::Status::kInvalidInput;
  if (!(config.qp.max_iterations >= 0) || !(config.capped_accept_violation >= 0.0)) return core::Status::kInvalidInput;
  cfg_ = config;
  qp_.set_config(config.qp);
  qp_.ResetWarmStart();
  stats_ = WbcStats{};
  ok_ = true;
  integrator_ok_ = false;
  return core::Status::kOk;
}

void WholeBodyController::ResetIntegrator(const core::ActuatedVector& q, const core::ActuatedVector& qd) noexcept {
  q_des_ = q;
  qd_des_ = qd;
  integrator_ok_ = true;
}

template <int Rows>
void WholeBodyController::AddAccelerationTask(const Eigen::Matrix<double, Rows, core::kNvReduced>& A,
                                              const Eigen::Matrix<double, Rows, 1>& b,
                                              const Eigen::Matrix<double, Rows, 1>& w) noexcept {
  constexpr int n = core::kNvReduced;
  const Eigen::Matrix<double, Rows, core::kNvReduced> WA = w.asDiagonal() * A;
  prob_.H.template topLeftCorner<n, n>().noalias() += A.transpose() * WA;
  prob_.g.template head<n>().noalias() -= WA.transpose() * b;
}

core::Status WholeBodyController::Step(model::RobotData& data, const WbcReference& ref,
                                       const core::ActuatedVector& q, const core::ActuatedVector& qd,
                                       WbcOutput* out) noexcept {
  if (!ok_ || !data.state_valid()) return core::Status::kNotInitialised;
  if (!Finite(ref) || !q.allFinite() || !qd.allFinite()) return core::Status::kInvalidInput;
  if (!integrator_ok_) ResetIntegrator(q, qd);
  constexpr int nq = core::kNvReduced;
  constexpr int kCorners = core::kWbcPointsPerFoot;

  // Which feet carry force this tick, and where their force variables start.
  int ns = 0;
  std::array<int, core::kNumFeet> f0{-1, -1};
  for (int f = 0; f < core::kNumFeet; ++f)
    if (ref.stance[static_cast<std::size_t>(f)]) f0[static_cast<std::size_t>(f)] = nq + 3 * kCorners * ns++;
  if (ns == 0) return core::Status::kInvalidInput;  // no contact: nothing can hold the robot
  const int n = nq + 3 * kCorners * ns;
  const int m_eq = 6 + 6 * ns;
  const int m_in = 5 * kCorners * ns + core::kNumActuated;
  if (prob_.Resize(n, m_eq, m_in, /*with_bounds=*/true) != core::Status::kOk) return core::Status::kCapacityExceeded;
  // Joint velocity limits as bounds on the accelerations: |qd + qdd h| <= fraction x limit (a joint already beyond
  // it is made to decelerate).
  for (int a = 0; a < core::kNumActuated; ++a) {
    const double vmax = cfg_.velocity_limit_fraction * cfg_.qd_limit(a);
    prob_.x_lower(6 + a) = (-vmax - qd(a)) / cfg_.velocity_horizon_s;
    prob_.x_upper(6 + a) = (vmax - qd(a)) / cfg_.velocity_horizon_s;
  }

  // ---- Model terms in reduced coordinates.
  data.ComputeMassMatrix(&M_);
  model::ReduceMassMatrix(M_, &M_r_);
  core::VelocityVector h;
  data.ComputeNonlinearEffects(&h);
  const core::ReducedVector h_r = model::ReduceForce(h);
  const std::array<int, core::kNumFeet> sole{cfg_.left_sole_frame, cfg_.right_sole_frame};
  std::array<Eigen::Matrix<double, 6, 1>, core::kNumFeet> sole_bias;
  std::array<Eigen::Matrix<double, 6, 1>, core::kNumFeet> sole_vel;
  std::array<core::Transform, core::kNumFeet> X_WS;
  for (int f = 0; f < core::kNumFeet; ++f) {
    const auto i = static_cast<std::size_t>(f);
    data.ComputeFrameJacobian(sole[i], &J_);
    model::ReduceJacobian<6>(J_, &J_sole_[i]);
    sole_bias[i] = data.FrameBias(sole[i], Vec3::Zero());
    sole_vel[i] = data.FrameVelocity(sole[i], Vec3::Zero());
    X_WS[i] = data.FramePose(sole[i]);
    for (int c = 0; c < kCorners; ++c) {
      const Vec3 r = X_WS[i].R * cfg_.corners[static_cast<std::size_t>(c)];
      J_corner_[i][static_cast<std::size_t>(c)] = J_sole_[i].topRows<3>() - Skew(r) * J_sole_[i].bottomRows<3>();
    }
  }
  data.ComputeFrameJacobian(cfg_.torso_frame, &J_);
  model::ReduceJacobian<6>(J_, &J_torso_);
  const Eigen::Matrix<double, 6, 1> torso_bias = data.FrameBias(cfg_.torso_frame, Vec3::Zero());
  const Eigen::Matrix<double, 6, 1> torso_vel = data.FrameVelocity(cfg_.torso_frame, Vec3::Zero());
  const core::Transform X_WT = data.FramePose(cfg_.torso_frame);
  data.ComputeComJacobian(&Jc_);
  model::ReduceJacobian<3>(Jc_, &J_com_);
  const Vec3 com_bias = data.ComputeComBias();
  model::Matrix6xNv AG;
  data.ComputeCentroidalMatrix(&AG);
  model::ReduceJacobian<6>(AG, &A_G_);
  const Eigen::Matrix<double, 6, 1> AG_bias = data.ComputeCentroidalBias();

  // ---- Equalities.
  prob_.A_eq.block(0, 0, 6, nq) = M_r_.topRows<6>();
  prob_.b_eq.head<6>() = -h_r.head<6>();
  int row = 6;
  for (int f = 0; f < core::kNumFeet; ++f) {
    const auto i = static_cast<std::size_t>(f);
    if (f0[i] < 0) continue;
    for (int c = 0; c < kCorners; ++c)
      prob_.A_eq.block(0, f0[i] + 3 * c, 6, 3) = -J_corner_[i][static_cast<std::size_t>(c)].leftCols<6>().transpose();
    prob_.A_eq.block(row, 0, 6, nq) = J_sole_[i];
    prob_.b_eq.segment<6>(row) = -sole_bias[i] - cfg_.stance_damping * sole_vel[i];
    row += 6;
  }

  // ---- Inequalities: friction pyramid + normal bounds per stance corner, then torque limits.
  row = 0;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (int f = 0; f < core::kNumFeet; ++f) {
    const auto i = static_cast<std::size_t>(f);
    if (f0[i] < 0) continue;
    for (int c = 0; c < kCorners; ++c) {
      const int v = f0[i] + 3 * c;
      for (int axis = 0; axis < 2; ++axis) {
        prob_.A_in(row, v + axis) = 1.0;
        prob_.A_in(row, v + 2) = -cfg_.mu;
        prob_.lower(row) = -kInf;
        prob_.upper(row++) = 0.0;
        prob_.A_in(row, v + axis) = 1.0;
        prob_.A_in(row, v + 2) = cfg_.mu;
        prob_.lower(row) = 0.0;
        prob_.upper(row++) = kInf;
      }
      prob_.A_in(row, v + 2) = 1.0;
      prob_.lower(row) = cfg_.fz_min;
      prob_.upper(row++) = cfg_.fz_max;
    }
  }
  const int tau_row = row;
  for (int a = 0; a < core::kNumActuated; ++a) {
    const int r = tau_row + a;
    prob_.A_in.block(r, 0, 1, nq) = M_r_.row(6 + a);
    for (int f = 0; f < core::kNumFeet; ++f) {
      const auto i = static_cast<std::size_t>(f);
      if (f0[i] < 0) continue;
      for (int c = 0; c < kCorners; ++c)
        prob_.A_in.block(r, f0[i] + 3 * c, 1, 3) = -J_corner_[i][static_cast<std::size_t>(c)].col(6 + a).transpose();
    }
    prob_.lower(r) = -cfg_.tau_limit(a) - h_r(6 + a);
    prob_.upper(r) = cfg_.tau_limit(a) - h_r(6 + a);
  }

  // ---- Objective.
  const Vec3& p_com = data.com_position();
  const Vec3& v_com = data.com_velocity();
  {
    const Vec3 a_des = ref.com_acc + cfg_.com.kp.cwiseProduct(ref.com_pos - p_com) +
                       cfg_.com.kd.cwiseProduct(ref.com_vel - v_com);
    AddAccelerationTask<3>(J_com_, a_des - com_bias, cfg_.w_com * cfg_.w_com_axes);
  }
  {
    const Vec3 e = RotationError(ref.base_ori.toRotationMatrix(), X_WT.R);
    const Vec3 alpha = ref.base_wdot + cfg_.base_ori.kp.cwiseProduct(e) +
                       cfg_.base_ori.kd.cwiseProduct(ref.base_w - torso_vel.tail<3>());
    const Eigen::Matrix<double, 3, nq> Ja = J_torso_.bottomRows<3>();
    AddAccelerationTask<3>(Ja, alpha - torso_bias.tail<3>(), Vec3::Constant(cfg_.w_base_ori));
  }
  for (int f = 0; f < core::kNumFeet; ++f) {
    const auto i = static_cast<std::size_t>(f);
    if (f0[i] >= 0) continue;  // swing foot pose
    const Vec3 a_lin = ref.foot_acc[i] + cfg_.swing_pos.kp.cwiseProduct(ref.foot_pos[i] - X_WS[i].p) +
                       cfg_.swing_pos.kd.cwiseProduct(ref.foot_vel[i] - sole_vel[i].head<3>());
    const Eigen::Matrix3d R_des = Eigen::AngleAxisd(ref.foot_yaw[i], Vec3::UnitZ()).toRotationMatrix();
    const Vec3 a_ang = cfg_.swing_ori.kp.cwiseProduct(RotationError(R_des, X_WS[i].R)) -
                       cfg_.swing_ori.kd.cwiseProduct(sole_vel[i].tail<3>());
    Eigen::Matrix<double, 6, 1> b, w;
    b << a_lin - sole_bias[i].head<3>(), a_ang - sole_bias[i].tail<3>();
    w << Vec3::Constant(cfg_.w_swing_pos), Vec3::Constant(cfg_.w_swing_ori);
    AddAccelerationTask<6>(J_sole_[i], b, w);
  }
  {
    // Centroidal angular momentum damping: A_G,ang qdd + bias = -K h_ang.
    const Eigen::Matrix<double, 3, nq> Aw = A_G_.bottomRows<3>();
    const Vec3 b = -cfg_.angular_momentum_kd * data.centroidal_momentum().tail<3>() - AG_bias.tail<3>();
    AddAccelerationTask<3>(Aw, b, Vec3::Constant(cfg_.w_angular_momentum));
  }
  // Posture on every joint: qdd_j = kp (q_ref - q) - kd qd (legs lightly, arms and neck firmly).
  for (int a = 0; a < core::kNumActuated; ++a) {
    const double w = a < 2 * core::kLegActuated ? cfg_.w_posture : cfg_.w_arm_posture;
    const double target = cfg_.posture_kp * (ref.posture(a) - q(a)) - cfg_.posture_kd * qd(a);
    prob_.H(6 + a, 6 + a) += w;
    prob_.g(6 + a) -= w * target;
  }
  // Per-foot force and moment tracking (MPC references) on the force variables.
  for (int f = 0; f < core::kNumFeet; ++f) {
    const auto i = static_cast<std::size_t>(f);
    if (f0[i] < 0) continue;
    Eigen::Matrix<double, 6, 12> S = Eigen::Matrix<double, 6, 12>::Zero();
    for (int c = 0; c < kCorners; ++c) {
      S.block<3, 3>(0, 3 * c).setIdentity();
      S.block<3, 3>(3, 3 * c) = Skew(X_WS[i].R * cfg_.corners[static_cast<std::size_t>(c)]);
    }
    Eigen::Matrix<double, 6, 1> b, w;
    b << ref.force[i], ref.moment[i];
    w << Vec3::Constant(cfg_.w_force * ref.force_weight_scale), Vec3::Constant(cfg_.w_moment * ref.force_weight_scale);
    const Eigen::Matrix<double, 6, 12> WS = w.asDiagonal() * S;
    prob_.H.block(f0[i], f0[i], 12, 12).noalias() += S.transpose() * WS;
    prob_.g.segment(f0[i], 12).noalias() -= WS.transpose() * b;
  }
  for (int k = 0; k < nq; ++k) prob_.H(k, k) += cfg_.reg_qdd;
  for (int k = nq; k < n; ++k) prob_.H(k, k) += cfg_.reg_force;

  // ---- Solve.
  const core::Status st = qp_.Solve(prob_, &sol_);
  out->qp_status = st;
  out->qp_iterations = sol_.iterations;
  out->qp_warm_started = sol_.warm_started;
  out->qp_capped = st == core::Status::kIterationLimit;
  out->qp_violation = sol_.max_violation;
  ++stats_.solves;
  stats_.warm_started += sol_.warm_started ? 1U : 0U;
  stats_.max_iterations_seen = std::max(stats_.max_iterations_seen, sol_.iterations);
  ++stats_.iterations[static_cast<std::size_t>(std::clamp(sol_.iterations, 0, WbcStats::kIterationBins - 1))];
  if (st == core::Status::kIterationLimit) {
    // The capped iterate satisfies the equalities (floating-base dynamics, stance feet) exactly; it is commanded
    // only when it also (nearly) satisfies every inequality, else the caller holds its previous command.
    ++stats_.capped;
    if (!(sol_.max_violation <= cfg_.capped_accept_violation)) {
      ++stats_.capped_held;
      return st;
    }
    ++stats_.capped_used;
    stats_.max_violation_used = std::max(stats_.max_violation_used, sol_.max_violation);
  } else if (st != core::Status::kOk) {
    ++stats_.failed;
    return st;
  }

  const auto x = sol_.x.head(n);
  out->qdd = x.head<nq>();
  for (int a = 0; a < core::kNumActuated; ++a) {
    double tau = M_r_.row(6 + a).dot(out->qdd) + h_r(6 + a);
    for (int f = 0; f < core::kNumFeet; ++f) {
      const auto i = static_cast<std::size_t>(f);
      if (f0[i] < 0) continue;
      for (int c = 0; c < kCorners; ++c)
        tau -= J_corner_[i][static_cast<std::size_t>(c)].col(6 + a).dot(x.segment<3>(f0[i] + 3 * c));
    }
    out->tau(a) = tau;
  }
  for (int f = 0; f < core::kNumFeet; ++f) {
    const auto i = static_cast<std::size_t>(f);
    out->foot_force[i].setZero();
    for (auto& fc : out->corner_force[i]) fc.setZero();
    if (f0[i] < 0) continue;
    for (int c = 0; c < kCorners; ++c) {
      out->corner_force[i][static_cast<std::size_t>(c)] = x.segment<3>(f0[i] + 3 * c);
      out->foot_force[i] += x.segment<3>(f0[i] + 3 * c);
    }
  }

  // ---- Joint command: integrate the accelerations (leaking toward the measurement) for q_des / qd_des.
  const double dt = cfg_.dt;
  const double av = 1.0 - std::exp(-2.0 * M_PI * cfg_.integrator_vel_leak_hz * dt);
  const double ap = 1.0 - std::exp(-2.0 * M_PI * cfg_.integrator_pos_leak_hz * dt);
  const core::ActuatedVector qdd_a = out->qdd.tail<core::kNumActuated>();
  qd_des_ = (1.0 - av) * qd_des_ + av * qd + qdd_a * dt;
  q_des_ = (1.0 - ap) * q_des_ + ap * q + qd_des_ * dt;
  for (int a = 0; a < core::kNumActuated; ++a) {
    const double e = q_des_(a) - q(a);
    if (e > cfg_.integrator_max_pos_err) q_des_(a) = q(a) + cfg_.integrator_max_pos_err;
    if (e < -cfg_.integrator_max_pos_err) q_des_(a) = q(a) - cfg_.integrator_max_pos_err;
  }
  for (int a = 0; a < core::kNumActuated; ++a) {
    const int leg = a < core::kLegActuated ? 0 : (a < 2 * core::kLegActuated ? 1 : -1);
    const bool swing = leg >= 0 && !ref.stance[static_cast<std::size_t>(leg)];
    auto& j = out->cmd.joint[static_cast<std::size_t>(a)];
    j.tau_ff = out->tau(a);
    j.q_des = q_des_(a);
    j.qd_des = qd_des_(a);
    j.kp = swing ? cfg_.kp_swing(a) : cfg_.kp_stance(a);
    j.kd = swing ? cfg_.kd_swing(a) : cfg_.kd_stance(a);
  }
  return core::Status::kOk;
}

}  // namespace strider::wbc
