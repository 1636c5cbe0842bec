// SPDX-License-Identifier: MIT
// Shared helpers of the model tests: the loaded DRACO3 description, seeded random states, error measures.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <random>

#include "control/core/robot_description.hpp"
#include "control/model/configuration.hpp"
#include "control/model/robot_model.hpp"
#include "firmware/loaders/urdf_loader.hpp"
#include "tests/support/test_paths.hpp"

namespace strider::model::test {

/// The project's DRACO3 description (loaded once).
inline const core::RobotDescription& Draco3() {
  static const core::RobotDescription desc = config::LoadUrdf(strider::test::ModelPath());
  return desc;
}

struct State {
  core::ConfigVector q;
  core::VelocityVector v;
  core::VelocityVector a;
};

/// Random state: joint angles uniform within their limits, base position in [-1, 1]^2 x [0.5, 1.2] m, uniformly
/// random unit quaternion, base velocity in [-1, 1] m/s and [-2, 2] rad/s, joint rates in [-3, 3] rad/s,
/// accelerations in [-5, 5].
inline State RandomState(std::mt19937& rng, const core::RobotDescription& d = Draco3()) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> n(0.0, 1.0);
  State s;
  core::JointVector joints;
  for (int j = 0; j < core::kNumJoints; ++j) {
    const auto& jd = d.joints[static_cast<std::size_t>(j)];
    joints(j) = jd.lower + (jd.upper - jd.lower) * 0.5 * (u(rng) + 1.0);
  }
  core::Quat quat(n(rng), n(rng), n(rng), n(rng));
  s.q = MakeConfiguration(core::Vec3(u(rng), u(rng), 0.85 + 0.35 * u(rng)), quat, joints);
  for (int i = 0; i < core::kNv; ++i) {
    const double scale = i < 3 ? 1.0 : (i < 6 ? 2.0 : 3.0);
    s.v(i) = scale * u(rng);
    s.a(i) = 5.0 * u(rng);
  }
  return s;
}

/// Normwise relative error in the max norm: max|x - ref| / max|ref| (ref = 0 compares absolutely).
template <typename A, typename B>
double RelError(const A& x, const B& ref) {
  const double scale = ref.cwiseAbs().maxCoeff();
  const double err = (x - ref).cwiseAbs().maxCoeff();
  return scale > 0.0 ? err / scale : err;
}

/// Nominal stance of ../shared/DESIGN.md §4 (hip_fe -0.565, knees +0.565, ankle_fe -0.565, shoulder_aa +-0.523,
/// elbows -1.57, others 0), base upright at the origin (the caller may lift it).
inline core::ConfigVector NominalStance(double base_height = 0.0) {
  core::JointVector j = core::JointVector::Zero();
  for (int leg = 0; leg < 2; ++leg) {
    const int o = 7 * leg;  // joints 0..6 left leg, 7..13 right leg
    j(o + 2) = -0.565;
    j(o + 3) = 0.565;
    j(o + 4) = 0.565;
    j(o + 5) = -0.565;
  }
  j(core::JointIndex(core::JointId::kLShoulderAa)) = 0.523;
  j(core::JointIndex(core::JointId::kRShoulderAa)) = -0.523;
  j(core::JointIndex(core::JointId::kLElbowFe)) = -1.57;
  j(core::JointIndex(core::JointId::kRElbowFe)) = -1.57;
  return MakeConfiguration(core::Vec3(0.0, 0.0, base_height), core::Quat::Identity(), j);
}

/// Frames every check covers: feet soles, hands, torso, torso CoM, IMU, and one frame per limb segment.
inline constexpr std::array<const char*, 11> kCheckedFrames = {
    "l_foot_contact", "r_foot_contact",  "l_hand_contact", "r_hand_contact", "torso_link", "torso_com_link",
    "torso_imu",      "neck_pitch_link", "l_knee_fe_ld",   "r_knee_fe_lp",   "l_camera"};

/// Sole corners in the foot frame [m] (../shared/robots/draco3/FACTS.md §4).
inline std::array<core::Vec3, 4> SoleCorners() {
  return {core::Vec3(0.11, 0.05, 0.0), core::Vec3(0.11, -0.05, 0.0), core::Vec3(-0.11, 0.05, 0.0),
          core::Vec3(-0.11, -0.05, 0.0)};
}

// ------------------------------------------------------------------------------------------------------------
// Finite differences along q(t) = Integrate(q, t v), from forward kinematics only (independent of the model's
// velocity, Jacobian and dynamics code). The model must be initialised; its state is left at q (positions only).
// ------------------------------------------------------------------------------------------------------------

/// Central-difference step [s of unit-velocity motion].
inline constexpr double kStep = 1e-5;

inline core::ConfigVector Along(const core::ConfigVector& q, const core::VelocityVector& v, double t) {
  return Integrate(q, t * v);
}

/// Angular velocity in W from R(+h) R(-h)^T = exp(2 h [w]x).
inline Vec3 AngularRate(const Mat3& R_plus, const Mat3& R_minus, double h) {
  const Eigen::AngleAxisd aa(R_plus * R_minus.transpose());
  return aa.angle() * aa.axis() / (2.0 * h);
}

/// Body CoM velocities and angular velocities in W.
struct BodyRates {
  std::array<Vec3, core::kNumBodies> v_com;
  std::array<Vec3, core::kNumBodies> w;
};

inline BodyRates FiniteDifferenceBodyRates(RobotData* m, const core::ConfigVector& q, const core::VelocityVector& v) {
  const auto& d = Draco3();
  std::array<core::Transform, core::kNumBodies> plus;
  std::array<core::Transform, core::kNumBodies> minus;
  if (m->Update(Along(q, v, kStep)) != core::Status::kOk) std::abort();
  for (int b = 0; b < core::kNumBodies; ++b) plus[static_cast<std::size_t>(b)] = m->body_pose(b);
  if (m->Update(Along(q, v, -kStep)) != core::Status::kOk) std::abort();
  for (int b = 0; b < core::kNumBodies; ++b) minus[static_cast<std::size_t>(b)] = m->body_pose(b);
  BodyRates r;
  for (std::size_t b = 0; b < plus.size(); ++b) {
    const Vec3& c = d.bodies[b].com;
    r.v_com[b] = (plus[b] * c - minus[b] * c) / (2.0 * kStep);
    r.w[b] = AngularRate(plus[b].R, minus[b].R, kStep);
  }
  return r;
}

/// Kinetic energy 1/2 sum_i (m_i |v_Ci|^2 + w_i^T I_Wi w_i) [J] from finite-difference body rates.
inline double KineticEnergy(RobotData* m, const core::ConfigVector& q, const core::VelocityVector& v) {
  const auto& d = Draco3();
  const BodyRates r = FiniteDifferenceBodyRates(m, q, v);
  if (m->Update(q) != core::Status::kOk) std::abort();
  double T = 0.0;
  for (std::size_t b = 0; b < r.w.size(); ++b) {
    const Mat3& R = m->body_pose(static_cast<int>(b)).R;
    const Mat3 I_W = R * d.bodies[b].inertia * R.transpose();
    T += 0.5 * (d.bodies[b].mass * r.v_com[b].squaredNorm() + r.w[b].dot(I_W * r.w[b]));
  }
  return T;
}

}  // namespace strider::model::test
