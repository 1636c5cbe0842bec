// SPDX-License-Identifier: MIT
// Receding-horizon initial points of the SRBD NLP: the previous primal-dual solution shifted by the elapsed time, and
// the cold-start guess; both adapted to the current schedule (fixed variables, seeded forces of new contacts).
#pragma once

#include <array>
#include <vector>

#include "control/mpc/mpc_config.hpp"
#include "control/mpc/srbd_problem.hpp"

namespace strider::mpc {

/// Primal-dual iterate of the NLP: x, bound multipliers z_l / z_u (kNumVars) and row multipliers lam (kNumRows).
struct Iterate {
  std::vector<double> x, z_l, z_u, lam;
  /// Per interval and foot: the foot was in stance in the schedule the iterate's forces belong to (all false for a
  /// cold guess). AdaptIterate seeds a force only where a foot enters stance, not where a solution unloaded it.
  std::array<std::array<bool, core::kNumFeet>, SrbdProblem::kN> stance{};
  /// Sizes the arrays (allocates). @rt init-only
  void Resize();
};

/// Shifts `prev` (nodes at t_prev + k dt, dt [s]) by `shift_nodes` = (t0 - t_prev) / dt >= 0: node k of `out`
/// interpolates the
/// previous nodes at k + shift (quaternions normalised-lerped), beyond the last node it extrapolates (CoM moves on
/// with its last velocity, everything else holds); inputs, bound and row multipliers of interval k are the
/// time-weighted means of the previous intervals it overlaps (the last one past the end), its stance flags those of
/// the previous interval containing its mid-time. @rt worker
void ShiftIterate(const Iterate& prev, double shift_nodes, double dt, Iterate* out) noexcept;

/// Cold guess: the CoM blends from the measured state to the references (mid-feet x-y, r_z,ref) over four nodes,
/// zero velocities, the measured orientation, ray weights sharing m g over the stance feet, footholds at their slot
/// values; multipliers zero. @rt worker
void ColdIterate(const SrbdProblem::Params& params, const MpcConfig& config, Iterate* it) noexcept;

/// Makes `it` consistent with `params`: the measured quaternion's sign follows the iterate's node 0 (same rotation);
/// node 0 = x0; swing rays zero; a foot entering stance (it->stance false, e.g. at the appended last node) gets a
/// weight share and bound multipliers mu / lambda, and where the set of stance feet changed the stance feet take
/// over the interval's normal force; fixed and unused footholds take their values; every quaternion reference takes
/// the sign of its node; it->stance becomes params' schedule. @rt worker
void AdaptIterate(const MpcConfig& config, double mu, SrbdProblem::Params* params, Iterate* it) noexcept;

}  // namespace strider::mpc
