// SPDX-License-Identifier: MIT
// Floating-base state estimator: base orientation from the IMU, base position and velocity from leg kinematics fused
// with the IMU's acceleration in a linear Kalman filter (the usual legged-robot formulation, e.g. Bloesch et al.
// 2013 / Cheetah's linear KF): state = [p_WB, v_WB, p_WF(left), p_WF(right)], 12 values.
#pragma once

#include <Eigen/Core>
#include <array>

#include "control/core/robot_dims.hpp"
#include "control/core/status.hpp"

namespace strider::estimation {

struct EstimatorConfig {
  double dt = 0.001;                  ///< filter period [s], (0, 0.05]
  double accel_noise = 0.5;           ///< IMU acceleration process noise, std [m/s^2]
  double foot_noise_stance = 0.002;   ///< foot position random walk in stance, std per step [m]
  double foot_noise_swing = 0.01;     ///< foot position random walk in swing (foot free), std per step [m]
  double kin_noise = 0.002;           ///< leg-kinematics position measurement noise, std [m]
  double vel_noise_stance = 0.05;     ///< leg-kinematics velocity measurement noise in stance, std [m/s]
  double vel_noise_swing = 10.0;      ///< (effectively ignored in swing)
  double height_noise = 0.002;        ///< stance foot on the ground plane z = 0, std [m]
  bool use_foot_height = true;        ///< flat ground: stance feet at z = ground_height
  double ground_height = 0.0;         ///< [m]
  /// Stance trust from the foot's load (StanceTrust), off by default: a stance foot carrying less than
  /// `trust_load_lo_n` is treated as free (swing noise), one carrying `trust_load_hi_n` or more as fixed, linearly
  /// between. A lightly loaded stance foot slides: in simulation the trailing foot, unloaded at the other foot's
  /// touchdown, slid 6-12 mm toward the stance during each double stance, and leg odometry that trusted it drifted
  /// 4-5 cm over a 3 m walk. On, the drift is gone (max error 2 cm -> 4 mm, median over a campaign), but the
  /// obstacle campaigns succeeded less often (README, "Obstacle campaign"), so the walking controller keeps it off.
  bool load_trust = false;
  double trust_load_lo_n = 40.0;      ///< [N], >= 0
  double trust_load_hi_n = 190.0;     ///< [N], > trust_load_lo_n (half of DRACO3's weight)
  core::Quat R_IB = core::Quat::Identity();  ///< IMU-to-base rotation (base frame B expressed in IMU frame I)
  core::Vec3 p_BI = core::Vec3::Zero();      ///< IMU position in the base frame [m]
};

/// What the estimator needs each tick; kinematics come from the robot model (computed by the caller).
struct EstimatorInput {
  core::Quat quat_WI = core::Quat::Identity();  ///< IMU orientation
  core::Vec3 w_I = core::Vec3::Zero();          ///< IMU rate [rad/s]
  core::Vec3 a_I = core::Vec3::Zero();          ///< IMU specific force [m/s^2]
  std::array<core::Vec3, core::kNumFeet> p_BF{};   ///< sole centre in the base frame (leg kinematics) [m]
  std::array<core::Vec3, core::kNumFeet> v_BF{};   ///< sole velocity relative to the base, in B, from joint rates only
  std::array<bool, core::kNumFeet> stance{};       ///< foot in contact
  /// Confidence in [0, 1] that a stance foot is not moving (1: fixed, 0: treated as in swing); see StanceTrust.
  std::array<double, core::kNumFeet> trust{1.0, 1.0};
};

/// Trust of a stance foot from its (commanded or measured) normal force [N], per EstimatorConfig (1 when
/// `load_trust` is off). @rt safe
double StanceTrust(const EstimatorConfig& config, double load_n) noexcept;

struct EstimatorOutput {
  core::Quat quat_WB = core::Quat::Identity();
  core::Vec3 p_WB = core::Vec3::Zero();
  core::Vec3 v_WB = core::Vec3::Zero();  ///< world frame
  core::Vec3 w_B = core::Vec3::Zero();   ///< base angular velocity in B
  std::array<core::Vec3, core::kNumFeet> p_WF{};
};

class StateEstimator {
 public:
  /// Validates the configuration. @rt init-only
  core::Status Init(const EstimatorConfig& config);
  /// Starts the filter at a known base position and velocity (feet from kinematics). @rt safe
  core::Status Reset(const EstimatorInput& in, const core::Vec3& p_WB, const core::Vec3& v_WB) noexcept;
  /// One predict + update step. kInvalidInput (state unchanged) on non-finite input. @rt safe
  core::Status Update(const EstimatorInput& in, EstimatorOutput* out) noexcept;
  const EstimatorOutput& output() const noexcept { return out_; }
  bool initialised() const noexcept { return initialised_; }

 private:
  static constexpr int kStates = 12;
  static constexpr int kMeas = 14;  // 2 x (3 position + 3 velocity + 1 height)
  using StateVec = Eigen::Matrix<double, kStates, 1>;
  using StateMat = Eigen::Matrix<double, kStates, kStates>;

  void Orientation(const EstimatorInput& in, core::Quat* q_WB, core::Vec3* w_B) const noexcept;

  EstimatorConfig cfg_;
  bool configured_ = false;
  bool initialised_ = false;
  StateVec x_ = StateVec::Zero();
  StateMat P_ = StateMat::Identity();
  EstimatorOutput out_;
};

}  // namespace strider::estimation
