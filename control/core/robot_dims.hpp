// SPDX-License-Identifier: MIT
// Compile-time dimensions and joint tables of DRACO3: every fixed-size buffer in the project is sized here.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string_view>

namespace strider::core {

// ---------------------------------------------------------------------------------------------------------------
// Joint table. Order is ours (legs, arms, neck) and is parent-before-child along every chain, which the rigid-body
// algorithms rely on. Names are the URDF names (../shared/robots/draco3/FACTS.md §3).
//
// The rolling knee is two URDF hinges, knee_fe_jp (thigh -> proximal link) and knee_fe_jd (proximal -> shank),
// that move 1:1. Only jd is driven. The dynamics keep all 27 joints (so they can be checked against DART on the
// same URDF); the controller reduces each knee to ONE coordinate theta = q_jd = q_jp (see model/knee_coupling.hpp),
// which gives a 31-dof reduced system in which all 25 actuated coordinates are independent.
// ---------------------------------------------------------------------------------------------------------------
inline constexpr int kNumJoints = 27;           ///< revolute joints in the URDF
inline constexpr int kNumActuated = 25;         ///< driven joints (hardware actuators)
inline constexpr int kNumBaseDofs = 6;          ///< floating base
inline constexpr int kNq = 7 + kNumJoints;      ///< configuration: p_WB (3), quat_WB (x y z w), joints
inline constexpr int kNv = kNumBaseDofs + kNumJoints;  ///< velocity: v_B, w_B (body frame), joint rates
inline constexpr int kNvReduced = kNumBaseDofs + kNumActuated;  ///< knee-coupled velocity space
inline constexpr int kNumBodies = kNumJoints + 1;  ///< base + one moving body per joint (fixed links merged)

enum class JointId : std::uint8_t {
  kLHipIe = 0, kLHipAa, kLHipFe, kLKneeFeJp, kLKneeFeJd, kLAnkleFe, kLAnkleIe,
  kRHipIe, kRHipAa, kRHipFe, kRKneeFeJp, kRKneeFeJd, kRAnkleFe, kRAnkleIe,
  kLShoulderFe, kLShoulderAa, kLShoulderIe, kLElbowFe, kLWristPs, kLWristPitch,
  kRShoulderFe, kRShoulderAa, kRShoulderIe, kRElbowFe, kRWristPs, kRWristPitch,
  kNeckPitch,
};

inline constexpr std::array<std::string_view, kNumJoints> kJointNames = {
    "l_hip_ie",      "l_hip_aa",      "l_hip_fe",      "l_knee_fe_jp", "l_knee_fe_jd", "l_ankle_fe",
    "l_ankle_ie",    "r_hip_ie",      "r_hip_aa",      "r_hip_fe",     "r_knee_fe_jp", "r_knee_fe_jd",
    "r_ankle_fe",    "r_ankle_ie",    "l_shoulder_fe", "l_shoulder_aa", "l_shoulder_ie", "l_elbow_fe",
    "l_wrist_ps",    "l_wrist_pitch", "r_shoulder_fe", "r_shoulder_aa", "r_shoulder_ie", "r_elbow_fe",
    "r_wrist_ps",    "r_wrist_pitch", "neck_pitch",
};

/// Joint index (0..26) of each actuated joint (0..24). Knees are driven through jd.
inline constexpr std::array<int, kNumActuated> kActuatedJoint = {
    0, 1, 2, 4, 5, 6,          // left leg: hip_ie hip_aa hip_fe knee(jd) ankle_fe ankle_ie
    7, 8, 9, 11, 12, 13,       // right leg
    14, 15, 16, 17, 18, 19,    // left arm
    20, 21, 22, 23, 24, 25,    // right arm
    26,                        // neck
};

/// Actuated index of each joint, or -1 for the passive knee_fe_jp.
inline constexpr std::array<int, kNumJoints> kJointToActuated = {
    0, 1, 2, -1, 3, 4, 5, 6, 7, 8, -1, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24,
};

/// Passive knee_fe_jp joint of each leg and the actuated jd it follows 1:1.
inline constexpr std::array<int, 2> kKneeJp = {3, 10};
inline constexpr std::array<int, 2> kKneeJd = {4, 11};

/// Actuated-index ranges of the limbs (first, count).
inline constexpr int kLegActuated = 6;
inline constexpr std::array<int, 2> kLegFirstActuated = {0, 6};

constexpr int JointIndex(JointId id) { return static_cast<int>(id); }

// Feet. Index 0 = left, 1 = right everywhere in the project.
inline constexpr int kNumFeet = 2;
inline constexpr int kLeft = 0;
inline constexpr int kRight = 1;
inline constexpr int kWbcPointsPerFoot = 4;  ///< sole corners used by the whole-body controller
inline constexpr int kMpcPointsPerFoot = 2;  ///< line contact of the SRBD MPC (paper Sec. IV, N_v = 2)

// MPC horizon (paper Sec. V: T = 1.5 s over N = 20 intervals).
inline constexpr int kMpcIntervals = 20;
inline constexpr int kMpcNodes = kMpcIntervals + 1;

// Capacities.
inline constexpr int kMaxContacts = 32;   ///< contacts in a ContactPlan (footsteps incl. the two initial ones)
inline constexpr int kMaxObstacles = 8;   ///< obstacles seen by the planner and the sim

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
using ConfigVector = Eigen::Matrix<double, kNq, 1>;
using VelocityVector = Eigen::Matrix<double, kNv, 1>;
using ReducedVector = Eigen::Matrix<double, kNvReduced, 1>;
using JointVector = Eigen::Matrix<double, kNumJoints, 1>;
using ActuatedVector = Eigen::Matrix<double, kNumActuated, 1>;

}  // namespace strider::core
