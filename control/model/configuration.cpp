// SPDX-License-Identifier: MIT
// Free-flyer integration by the SE(3) exponential map.
#include "control/model/configuration.hpp"

#include <cmath>

namespace strider::model {

core::ConfigVector Integrate(const core::ConfigVector& q, const core::VelocityVector& dq) noexcept {
  using core::Vec3;
  const Vec3 v = dq.head<3>();
  const Vec3 w = dq.segment<3>(3);
  const double theta2 = w.squaredNorm();
  const double theta = std::sqrt(theta2);
  // exp of the twist (v, w) in body coordinates: R = exp([w]x), p = V v with
  // V = I + (1 - cos t)/t^2 [w]x + (t - sin t)/t^3 [w]x^2 (Taylor series near t = 0).
  double a;
  double b;
  if (theta < 1e-4) {
    a = 0.5 - theta2 / 24.0;
    b = 1.0 / 6.0 - theta2 / 120.0;
  } else {
    a = (1.0 - std::cos(theta)) / theta2;
    b = (theta - std::sin(theta)) / (theta2 * theta);
  }
  const Vec3 wv = w.cross(v);
  const Vec3 p_delta = v + a * wv + b * w.cross(wv);
  const core::Quat quat0 = core::Quat(q(6), q(3), q(4), q(5)).normalized();
  core::Quat dquat;
  if (theta < 1e-12) {
    dquat = core::Quat(1.0, 0.5 * w.x(), 0.5 * w.y(), 0.5 * w.z());
  } else {
    dquat = core::Quat(Eigen::AngleAxisd(theta, w / theta));
  }
  const core::Quat quat1 = (quat0 * dquat).normalized();
  core::ConfigVector out = q;
  out.head<3>() = q.head<3>() + quat0.toRotationMatrix() * p_delta;
  out.segment<4>(3) = quat1.coeffs();  // Eigen stores (x, y, z, w)
  out.tail<core::kNumJoints>() += dq.tail<core::kNumJoints>();
  return out;
}

core::ConfigVector MakeConfiguration(const core::Vec3& p_WB, const core::Quat& quat_WB,
                                     const core::JointVector& joints) noexcept {
  core::ConfigVector q;
  q.head<3>() = p_WB;
  q.segment<4>(3) = quat_WB.normalized().coeffs();
  q.tail<core::kNumJoints>() = joints;
  return q;
}

}  // namespace strider::model
