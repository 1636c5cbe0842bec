// SPDX-License-Identifier: MIT
#include "control/estimation/state_estimator.hpp"

#include <Eigen/Cholesky>
#include <cmath>

namespace strider::estimation {
namespace {
constexpr double kGravity = 9.81;

bool Finite(const core::Vec3& v) { return v.allFinite(); }

// Interpolates a noise std between its stance and swing values by the trust t in [0, 1] (in log space, so the
// intermediate values scale the variance geometrically).
double TrustedNoise(double stance, double swing, double t) {
  if (t >= 1.0) return stance;  // exactly the stance value
  return std::exp(t * std::log(stance) + (1.0 - t) * std::log(swing));
}
}  // namespace

double StanceTrust(const EstimatorConfig& c, double load_n) noexcept {
  if (!c.load_trust) return 1.0;
  if (!(load_n > c.trust_load_lo_n)) return 0.0;
  if (load_n >= c.trust_load_hi_n) return 1.0;
  return (load_n - c.trust_load_lo_n) / (c.trust_load_hi_n - c.trust_load_lo_n);
}

core::Status StateEstimator::Init(const EstimatorConfig& config) {
  const bool ok = config.dt > 0.0 && config.dt <= 0.05 && config.accel_noise > 0.0 &&
                  config.foot_noise_stance > 0.0 && config.foot_noise_swing > 0.0 && config.kin_noise > 0.0 &&
                  config.vel_noise_stance > 0.0 && config.vel_noise_swing > 0.0 && config.height_noise > 0.0 &&
                  config.trust_load_lo_n >= 0.0 && config.trust_load_hi_n > config.trust_load_lo_n &&
                  std::isfinite(config.trust_load_hi_n) && std::abs(config.R_IB.norm() - 1.0) < 1e-6 &&
                  Finite(config.p_BI);
  if (!ok) return core::Status::kInvalidInput;
  cfg_ = config;
  configured_ = true;
  initialised_ = false;
  return core::Status::kOk;
}

void StateEstimator::Orientation(const EstimatorInput& in, core::Quat* q_WB, core::Vec3* w_B) const noexcept {
  // R_WB = R_WI R_IB; the rate is the same rigid-body rate expressed in B.
  *q_WB = (in.quat_WI * cfg_.R_IB).normalized();
  *w_B = cfg_.R_IB.conjugate() * in.w_I;
}

core::Status StateEstimator::Reset(const EstimatorInput& in, const core::Vec3& p_WB, const core::Vec3& v_WB) noexcept {
  if (!configured_) return core::Status::kNotInitialised;
  if (!(Finite(p_WB) && Finite(v_WB) && in.quat_WI.coeffs().allFinite() && in.quat_WI.norm() > 0.5))
    return core::Status::kInvalidInput;
  core::Quat q;
  core::Vec3 w;
  Orientation(in, &q, &w);
  const core::Mat3 R = q.toRotationMatrix();
  x_.segment<3>(0) = p_WB;
  x_.segment<3>(3) = v_WB;
  for (int f = 0; f < core::kNumFeet; ++f) x_.segment<3>(6 + 3 * f) = p_WB + R * in.p_BF[static_cast<std::size_t>(f)];
  P_.setIdentity();
  P_ *= 1e-6;
  initialised_ = true;
  out_.quat_WB = q;
  out_.w_B = w;
  out_.p_WB = p_WB;
  out_.v_WB = v_WB;
  for (int f = 0; f < core::kNumFeet; ++f) out_.p_WF[static_cast<std::size_t>(f)] = x_.segment<3>(6 + 3 * f);
  return core::Status::kOk;
}

core::Status StateEstimator::Update(const EstimatorInput& in, EstimatorOutput* out) noexcept {
  if (!initialised_) return core::Status::kNotInitialised;
  bool finite = in.quat_WI.coeffs().allFinite() && in.quat_WI.norm() > 0.5 && Finite(in.w_I) && Finite(in.a_I);
  for (int f = 0; f < core::kNumFeet; ++f) {
    const auto fs = static_cast<std::size_t>(f);
    finite = finite && Finite(in.p_BF[fs]) && Finite(in.v_BF[fs]) && in.trust[fs] >= 0.0 && in.trust[fs] <= 1.0;
  }
  if (!finite) return core::Status::kInvalidInput;

  core::Quat q_WB;
  core::Vec3 w_B;
  Orientation(in, &q_WB, &w_B);
  const core::Mat3 R_WB = q_WB.toRotationMatrix();
  const double dt = cfg_.dt;

  // Predict. The accelerometer measures the specific force at the IMU; the base acceleration differs by the
  // rotational terms w x (w x p) + wdot x p, which we neglect (IMU 9 cm from the base origin; covered by the noise).
  const core::Vec3 a_W = in.quat_WI * in.a_I - core::Vec3(0, 0, kGravity);
  StateMat A = StateMat::Identity();
  A.block<3, 3>(0, 3) = core::Mat3::Identity() * dt;
  x_.segment<3>(0) += x_.segment<3>(3) * dt + 0.5 * dt * dt * a_W;
  x_.segment<3>(3) += a_W * dt;
  StateMat Q = StateMat::Zero();
  const double qa = cfg_.accel_noise * cfg_.accel_noise;
  Q.block<3, 3>(0, 0) = core::Mat3::Identity() * (qa * dt * dt * dt * dt / 4.0);
  Q.block<3, 3>(0, 3) = core::Mat3::Identity() * (qa * dt * dt * dt / 2.0);
  Q.block<3, 3>(3, 0) = Q.block<3, 3>(0, 3);
  Q.block<3, 3>(3, 3) = core::Mat3::Identity() * (qa * dt * dt);
  for (int f = 0; f < core::kNumFeet; ++f) {
    const auto fs = static_cast<std::size_t>(f);
    // Trust acts on the horizontal axes only: a lightly loaded foot slides, it does not sink, and its vertical
    // velocity is still the best measurement of the base's in the impact of the other foot's touchdown.
    const double s = in.stance[fs] ? cfg_.foot_noise_stance : cfg_.foot_noise_swing;
    const double sh = in.stance[fs] ? TrustedNoise(cfg_.foot_noise_stance, cfg_.foot_noise_swing, in.trust[fs]) : s;
    Q.block<3, 3>(6 + 3 * f, 6 + 3 * f) = Eigen::Vector3d(sh * sh, sh * sh, s * s).asDiagonal();
  }
  P_ = A * P_ * A.transpose() + Q;

  // Measurements: per foot, p_F - p_B = R p_BF; in stance the foot is still, so v_B = -R (v_BF + w x p_BF), measured as -v_B; and
  // p_F,z = ground in stance.
  Eigen::Matrix<double, kMeas, kStates> H = Eigen::Matrix<double, kMeas, kStates>::Zero();
  Eigen::Matrix<double, kMeas, 1> z, y;
  Eigen::Matrix<double, kMeas, 1> r;
  for (int f = 0; f < core::kNumFeet; ++f) {
    const auto fs = static_cast<std::size_t>(f);
    const int row = 7 * f;
    const bool stance = in.stance[fs];
    H.block<3, 3>(row, 0) = -core::Mat3::Identity();
    H.block<3, 3>(row, 6 + 3 * f) = core::Mat3::Identity();
    z.segment<3>(row) = R_WB * in.p_BF[fs];
    r.segment<3>(row).setConstant(cfg_.kin_noise * cfg_.kin_noise);
    H.block<3, 3>(row + 3, 3) = -core::Mat3::Identity();
    z.segment<3>(row + 3) = R_WB * (in.v_BF[fs] + w_B.cross(in.p_BF[fs]));
    const double vn = stance ? cfg_.vel_noise_stance : cfg_.vel_noise_swing;
    const double vh = stance ? TrustedNoise(cfg_.vel_noise_stance, cfg_.vel_noise_swing, in.trust[fs]) : vn;
    r.segment<3>(row + 3) = Eigen::Vector3d(vh * vh, vh * vh, vn * vn);
    H(row + 6, 6 + 3 * f + 2) = 1.0;
    z(row + 6) = cfg_.ground_height;
    const double hn = stance && cfg_.use_foot_height ? cfg_.height_noise : 1e3;
    r(row + 6) = hn * hn;
  }
  y = z - H * x_;
  Eigen::Matrix<double, kMeas, kMeas> S = H * P_ * H.transpose();
  S.diagonal() += r;
  const Eigen::LLT<Eigen::Matrix<double, kMeas, kMeas>> llt(S);
  if (llt.info() != Eigen::Success) return core::Status::kSolverFailure;
  const Eigen::Matrix<double, kStates, kMeas> PHt = P_ * H.transpose();
  const Eigen::Matrix<double, kStates, kMeas> K = llt.solve(PHt.transpose()).transpose();
  x_ += K * y;
  const StateMat IKH = StateMat::Identity() - K * H;
  // Joseph form keeps P symmetric positive definite.
  Eigen::Matrix<double, kMeas, kMeas> Rm = Eigen::Matrix<double, kMeas, kMeas>::Zero();
  Rm.diagonal() = r;
  P_ = IKH * P_ * IKH.transpose() + K * Rm * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose());

  out_.quat_WB = q_WB;
  out_.w_B = w_B;
  out_.p_WB = x_.segment<3>(0);
  out_.v_WB = x_.segment<3>(3);
  for (int f = 0; f < core::kNumFeet; ++f) out_.p_WF[static_cast<std::size_t>(f)] = x_.segment<3>(6 + 3 * f);
  if (out != nullptr) *out = out_;
  return core::Status::kOk;
}

}  // namespace strider::estimation
