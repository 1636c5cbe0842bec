// SPDX-License-Identifier: MIT
// Evaluation of an MpcPlan at the control rate (paper Sec. VI: MPC references interpolated between nodes for the WBC).
#pragma once

#include <array>
#include <cstdint>

#include "control/core/messages/mpc_plan.hpp"
#include "control/core/robot_dims.hpp"
#include "control/core/status.hpp"

namespace strider::mpc {

/// How contact forces are taken between nodes.
enum class ForceInterpolation : std::uint8_t {
  kZeroOrderHold = 0,  ///< the force of the interval containing t (the MPC's own model, eq. 21 inputs held)
  kLinear = 1,         ///< linear between the forces of node k and k+1 (the paper's interpolation at 800 Hz)
};

/// The plan at one time instant. World frame unless stated.
struct PlanSample {
  double t = 0.0;                                         ///< [s]
  core::Vec3 r = core::Vec3::Zero();                      ///< CoM position [m]
  core::Vec3 rd = core::Vec3::Zero();                     ///< CoM velocity [m/s]
  core::Vec3 rdd = core::Vec3::Zero();                    ///< CoM acceleration [m/s^2]
  Eigen::Vector4d quat_WB = Eigen::Vector4d(0, 0, 0, 1);  ///< base orientation (x y z w)
  core::Vec3 w_W = core::Vec3::Zero();                    ///< base angular velocity, W [rad/s]
  std::array<core::Vec3, core::kNumFeet> p_foot{};        ///< sole centres [m]
  std::array<core::Vec3, core::kNumFeet> pd_foot{};       ///< [m/s]
  std::array<core::Vec3, core::kNumFeet> pdd_foot{};      ///< [m/s^2]
  std::array<std::array<core::Vec3, core::kMpcPointsPerFoot>, core::kNumFeet> force{};  ///< line-contact forces [N]
  std::array<bool, core::kNumFeet> stance{};  ///< planned contact state of the interval containing t
};

/// Evaluates `plan` at time t. With interval k = [t0 + k dt, t0 + (k+1) dt) and tau = t - t0 - k dt: the CoM velocity
/// is linear between the nodes (the paper's interpolation; exact for the MPC's piecewise-constant forces) and the
/// position its integral r_k + rd_k tau + rdd_k tau^2 / 2, so both meet the node values; the orientation is slerped,
/// the angular velocity linear; the soles follow the cubic Hermite through the node positions and velocities (C1,
/// with its acceleration). t is clamped to [t0, t0 + N dt] (the plan holds its end).
/// Returns kInvalidInput (out untouched) for t not finite or plan.seq == 0. @rt safe
core::Status InterpolatePlan(const core::MpcPlan& plan, double t, ForceInterpolation force_mode,
                             PlanSample* out) noexcept;

/// Re-samples `plan` on the node grid of a horizon starting at t0_new (>= plan.t0): nodes from InterpolatePlan at
/// t0_new + k dt, interval quantities (forces, accelerations, stance) from the interval mid-times; past the plan's end
/// it holds the last node. Keeps the header fields; sets t0 = t0_new. Used to keep a previous plan when a solve
/// fails. @rt safe
void ShiftPlan(const core::MpcPlan& plan, double t0_new, core::MpcPlan* out) noexcept;

}  // namespace strider::mpc
