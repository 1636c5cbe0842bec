// SPDX-License-Identifier: MIT
// Test-only standing controller for the simulator tests and BM_SimStep: joint impedance to the DESIGN.md §4
// nominal stance plus a constant static feed-forward computed from the description (not the project's model library).
#pragma once

#include <array>

#include "control/core/messages/joint_io.hpp"
#include "control/core/robot_description.hpp"
#include "control/core/robot_dims.hpp"
#include "sim_hal/world/kinematics.hpp"

namespace strider::sim::standing {

/// True when body b is joint j's child body or one of its descendants.
inline bool InSubtree(const core::RobotDescription& desc, int b, int j) {
  while (b > 0) {
    if (b == j + 1) return true;
    b = desc.joints[static_cast<std::size_t>(b - 1)].parent_body;
  }
  return false;
}

/// Static joint torques (dim kNumJoints) holding configuration q against gravity g_z [m/s^2] (negative), both feet
/// flat on the ground, each carrying half the weight with its centre of pressure at (x of the CoM, y of the foot box
/// centre, 0). Per joint j at p_j with world axis a_j and distal bodies S(j):
///   tau_j = -a_j . [ sum_{b in S(j)} (c_b - p_j) x m_b g  +  (p_cop - p_j) x F_foot  (leg joints only) ].
/// With fixed_base = true no ground reaction is used (a hanging robot).
inline core::JointVector StaticTorques(const core::RobotDescription& desc, const core::ConfigVector& q,
                                       double g_z = -9.81, bool fixed_base = false) {
  LinkStates s;
  ComputeLinkStates(desc, q, core::VelocityVector::Zero(), &s);
  const core::Vec3 g(0.0, 0.0, g_z);
  std::array<core::Vec3, core::kNumBodies> c;
  core::Vec3 com = core::Vec3::Zero();
  for (int b = 0; b < core::kNumBodies; ++b) {
    const auto& bd = desc.bodies[static_cast<std::size_t>(b)];
    c[static_cast<std::size_t>(b)] = s[static_cast<std::size_t>(b)].X_WL * bd.com;
    com += bd.mass * c[static_cast<std::size_t>(b)];
  }
  com /= desc.total_mass();
  const auto feet = FindFootBoxes(desc);
  const core::Vec3 F(0.0, 0.0, -0.5 * desc.total_mass() * g_z);
  core::JointVector tau = core::JointVector::Zero();
  for (int j = 0; j < core::kNumJoints; ++j) {
    const auto& jd = desc.joints[static_cast<std::size_t>(j)];
    const core::Transform X_WJ = s[static_cast<std::size_t>(jd.parent_body)].X_WL * jd.X_PJ;
    const core::Vec3 a = X_WJ.R * jd.axis;
    core::Vec3 moment = core::Vec3::Zero();
    for (int b = 1; b < core::kNumBodies; ++b)
      if (InSubtree(desc, b, j))
        moment += (c[static_cast<std::size_t>(b)] - X_WJ.p).cross(desc.bodies[static_cast<std::size_t>(b)].mass * g);
    if (!fixed_base) {
      for (int f = 0; f < core::kNumFeet; ++f) {
        const auto& box = desc.collisions[static_cast<std::size_t>(feet[static_cast<std::size_t>(f)])];
        if (!InSubtree(desc, box.body, j)) continue;
        const core::Vec3 centre = s[static_cast<std::size_t>(box.body)].X_WL * box.X_BG.p;
        const core::Vec3 cop(com.x(), centre.y(), 0.0);
        moment += (cop - X_WJ.p).cross(F);
      }
    }
    tau[j] = -a.dot(moment);
  }
  return tau;
}

/// Impedance gains per actuated joint (kp [N m/rad], kd [N m s/rad]).
struct Gains {
  std::array<double, core::kNumActuated> kp{};
  std::array<double, core::kNumActuated> kd{};
};

/// Gains that hold the nominal stance with the static feed-forward (the ankles need sum kp > m g h_com ~ 273).
inline Gains StandGains() {
  constexpr std::array<double, 6> kLegKp = {300, 500, 500, 600, 400, 200};  // hip_ie aa fe, knee, ankle_fe ie
  constexpr std::array<double, 6> kLegKd = {20, 50, 100, 100, 100, 20};
  constexpr std::array<double, 6> kArmKp = {100, 100, 50, 50, 20, 10};  // shoulder_fe aa ie, elbow, wrist_ps pitch
  constexpr std::array<double, 6> kArmKd = {1, 1, 0.5, 0.5, 0.2, 0.1};
  Gains g;
  for (int i = 0; i < 6; ++i) {
    for (int limb = 0; limb < 2; ++limb) {
      g.kp[static_cast<std::size_t>(6 * limb + i)] = kLegKp[static_cast<std::size_t>(i)];
      g.kd[static_cast<std::size_t>(6 * limb + i)] = kLegKd[static_cast<std::size_t>(i)];
      g.kp[static_cast<std::size_t>(12 + 6 * limb + i)] = kArmKp[static_cast<std::size_t>(i)];
      g.kd[static_cast<std::size_t>(12 + 6 * limb + i)] = kArmKd[static_cast<std::size_t>(i)];
    }
  }
  g.kp[24] = 20;  // neck
  g.kd[24] = 0.2;
  return g;
}

/// Constant standing command: q_des = the joint angles of q (knee = jd), qd_des = 0, tau_ff = static torques
/// (knee: tau_jp + tau_jd, since the jd driver moves both halves of the rolling knee).
inline core::JointCommandSet StandCommand(const core::RobotDescription& desc, const core::ConfigVector& q,
                                          const Gains& gains, double g_z = -9.81, bool fixed_base = false) {
  const core::JointVector tau = StaticTorques(desc, q, g_z, fixed_base);
  core::JointCommandSet cmd;
  for (int a = 0; a < core::kNumActuated; ++a) {
    const int j = core::kActuatedJoint[static_cast<std::size_t>(a)];
    auto& c = cmd.joint[static_cast<std::size_t>(a)];
    c.q_des = q[7 + j];
    c.tau_ff = tau[j];
    for (int k = 0; k < core::kNumFeet; ++k)
      if (j == core::kKneeJd[static_cast<std::size_t>(k)]) c.tau_ff += tau[core::kKneeJp[static_cast<std::size_t>(k)]];
    c.kp = gains.kp[static_cast<std::size_t>(a)];
    c.kd = gains.kd[static_cast<std::size_t>(a)];
  }
  return cmd;
}

}  // namespace strider::sim::standing
