// SPDX-License-Identifier: MIT
// Output of the SRBD MPC: node trajectory of CoM, orientation, feet and contact forces, published to the RT loop.
#pragma once

#include <array>
#include <cstdint>

#include "control/core/robot_dims.hpp"
#include "control/core/status.hpp"

namespace strider::core {

struct MpcNode {
  Vec3 r = Vec3::Zero();                                  ///< CoM position, world [m]
  Eigen::Vector4d quat = Eigen::Vector4d(0, 0, 0, 1);     ///< body (torso) orientation quat_WB (x y z w)
  Vec3 rd = Vec3::Zero();                                 ///< CoM velocity [m/s]
  Vec3 w = Vec3::Zero();                                  ///< body angular velocity, world frame [rad/s]
  std::array<Vec3, kNumFeet> p_foot{};                    ///< sole centres [m]
  std::array<Vec3, kNumFeet> pd_foot{};                   ///< sole velocities [m/s]
  std::array<Vec3, kNumFeet> pdd_foot{};                  ///< sole accelerations over the interval [m/s^2]
  /// Contact forces at the MPC's line-contact points, world frame [N], held over the interval that starts here.
  std::array<std::array<Vec3, kMpcPointsPerFoot>, kNumFeet> force{};
  std::array<bool, kNumFeet> stance{};                    ///< foot in contact over the interval that starts here
  Vec3 rdd = Vec3::Zero();                                ///< CoM acceleration over the interval that starts here [m/s^2]
};

/// How the solve behind a plan ended (what summary.json counts).
enum class MpcOutcome : std::uint8_t {
  kNone = 0,        ///< no solve behind it (default-constructed plan)
  kOptimal = 1,     ///< Ipopt Solve_Succeeded: converged to `tol`
  kAcceptable = 2,  ///< Ipopt Solved_To_Acceptable_Level: converged to the `acceptable_*` tolerances
  kCapped = 3,      ///< stopped by the iteration cap or a time budget; the iterate met the dynamics, so it is published
                    ///< (status kIterationLimit)
  kFailed = 4,      ///< no usable iterate, or too late: the previous plan is re-published shifted (status says why)
};

constexpr const char* ToString(MpcOutcome o) {
  switch (o) {
    case MpcOutcome::kNone: return "none";
    case MpcOutcome::kOptimal: return "optimal";
    case MpcOutcome::kAcceptable: return "acceptable";
    case MpcOutcome::kCapped: return "capped";
    case MpcOutcome::kFailed: return "failed";
  }
  return "unknown";
}

/// Deterministic work of one solve: the same input and solver history give the same counts on any machine, so a
/// lockstep simulation can model the solve's latency from them (FORMULATION.md §4 has the measured fit).
struct MpcSolveWork {
  int iterations = 0;        ///< Ipopt iterations
  int factorizations = 0;    ///< numeric KKT factorizations (MUMPS job 2), inertia corrections included
  int backsolves = 0;        ///< KKT solves with a factorization (MUMPS job 3)
  int function_evals = 0;    ///< objective + constraint evaluations
  int derivative_evals = 0;  ///< gradient + Jacobian + Hessian evaluations
  int free_variables = 0;    ///< NLP variables left after the fixed ones are removed
  int kkt_dimension = 0;     ///< free variables + rows (all rows are equalities)
};

struct MpcPlan {
  std::uint64_t seq = 0;        ///< 0 = no plan yet
  double t0 = 0.0;              ///< time of the state the solve started from; node k is at t0 + k dt [s]
  double dt = 0.075;            ///< node spacing [s]
  Status status = Status::kNotInitialised;
  MpcOutcome outcome = MpcOutcome::kNone;  ///< how the solve that produced (or failed to replace) this plan ended
  int iterations = 0;                      ///< that solve's Ipopt iterations (== work.iterations)
  MpcSolveWork work;                       ///< that solve's deterministic work
  double solve_ms = 0.0;        ///< wall-clock solve time (not deterministic)
  std::uint32_t contact_plan_seq = 0;  ///< ContactPlan::seq the solve used
  /// t0 of the solve whose solution this plan carries: == t0 for a fresh plan; older when a failed or late solve
  /// re-published the previous plan shifted to the new t0 [s].
  double t_solution = 0.0;
  std::uint32_t consecutive_failures = 0;  ///< failed solves since that solution (0 = fresh plan)
  std::array<MpcNode, kMpcNodes> node{};
};

}  // namespace strider::core
