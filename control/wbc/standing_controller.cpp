// SPDX-License-Identifier: MIT
#include "control/wbc/standing_controller.hpp"

#include <Eigen/Cholesky>

namespace strider::wbc {

core::Status StandingController::Init(const StandingConfig& config) {
  if (config.left_sole_frame < 0 || config.right_sole_frame < 0) return core::Status::kInvalidInput;
  if (!config.kp.allFinite() || (config.kp.array() < 0.0).any() || !config.kd.allFinite() ||
      (config.kd.array() <= 0.0).any() || !config.tau_limit.allFinite() || (config.tau_limit.array() <= 0.0).any())
    return core::Status::kInvalidInput;
  cfg_ = config;
  ok_ = true;
  return core::Status::kOk;
}

core::Status StandingController::ComputeGravityCompensation(model::RobotData& data,
                                                            core::ActuatedVector* tau_ff) noexcept {
  if (!ok_ || !data.state_valid()) return core::Status::kNotInitialised;
  core::VelocityVector g;
  data.ComputeGravity(&g);
  // Reduced generalised gravity (knees as one coordinate) and the two sole Jacobians in reduced coordinates.
  const core::ReducedVector g_r = model::ReduceForce(g);
  Eigen::Matrix<double, 12, core::kNvReduced> Jc;
  model::Matrix6xNr J_r;
  data.ComputeFrameJacobian(cfg_.left_sole_frame, &J_);
  model::ReduceJacobian<6>(J_, &J_r);
  Jc.topRows<6>() = J_r;
  data.ComputeFrameJacobian(cfg_.right_sole_frame, &J_);
  model::ReduceJacobian<6>(J_, &J_r);
  Jc.bottomRows<6>() = J_r;

  // Base rows: g_b = Jb^T F (6 equations, 12 unknowns). Least-norm correction around F0.
  const Eigen::Matrix<double, 12, 6> Jb = Jc.leftCols<6>();
  Eigen::Matrix<double, 12, 1> F0 = Eigen::Matrix<double, 12, 1>::Zero();
  const double half_weight = 0.5 * data.model().total_mass() * model::kGravity;
  F0(2) = half_weight;
  F0(8) = half_weight;
  const Eigen::Matrix<double, 6, 6> A = Jb.transpose() * Jb;
  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(A);
  if (ldlt.info() != Eigen::Success) return core::Status::kSolverFailure;
  const Eigen::Matrix<double, 6, 1> residual = g_r.head<6>() - Jb.transpose() * F0;
  F_ = F0 + Jb * ldlt.solve(residual);
  const core::ReducedVector tau_r = g_r - Jc.transpose() * F_;
  *tau_ff = tau_r.tail<core::kNumActuated>();
  if (!tau_ff->allFinite()) return core::Status::kSolverFailure;
  return core::Status::kOk;
}

core::Status StandingController::Compute(model::RobotData& data, const core::ActuatedVector& posture,
                                         core::JointCommandSet* cmd) noexcept {
  core::ActuatedVector tau;
  const core::Status s = ComputeGravityCompensation(data, &tau);
  if (s != core::Status::kOk) return s;
  for (int a = 0; a < core::kNumActuated; ++a) {
    auto& j = cmd->joint[static_cast<std::size_t>(a)];
    const double lim = cfg_.tau_limit(a);
    j.tau_ff = tau(a) > lim ? lim : (tau(a) < -lim ? -lim : tau(a));
    j.q_des = posture(a);
    j.qd_des = 0.0;
    j.kp = cfg_.kp(a);
    j.kd = cfg_.kd(a);
  }
  return core::Status::kOk;
}

}  // namespace strider::wbc
