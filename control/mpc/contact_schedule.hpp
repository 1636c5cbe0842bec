// SPDX-License-Identifier: MIT
// Gait schedule of paper Fig. 4 from a ContactPlan: per-node stance flags shifted with time, the contact and swing
// references of eq. 15 (linear x-y, half-sine z) and the CoM height reference of eq. 14.
#pragma once

#include "control/core/messages/contact_plan.hpp"
#include "control/core/status.hpp"
#include "control/mpc/mpc_config.hpp"
#include "control/mpc/mpc_input.hpp"
#include "control/mpc/srbd_problem.hpp"

namespace strider::mpc {

/// Checks a contact plan: 2 <= count <= kMaxContacts, valid feet, finite positions/yaws, no NaN times,
/// t_touchdown < t_liftoff, sorted by t_touchdown, contacts of one foot not overlapping, finite swing height.
/// Returns kInvalidInput otherwise. @rt safe
core::Status ValidateContactPlan(const core::ContactPlan& plan) noexcept;

/// Reference of one foot at time t (paper Sec. IV-A.2).
struct FootReference {
  bool stance = false;                ///< t inside one of the foot's contacts
  core::Vec3 p = core::Vec3::Zero();  ///< contact position, or swing reference [m]
  double ground_z = 0.0;              ///< height of the surface under the reference (no swing bump) [m]
  double yaw = 0.0;                   ///< heading of the contact (swing: of the next contact) [rad]
};

/// Stance: the contact's p_WS. Swing between contacts a -> b: x-y linear from a to b over [a.t_liftoff,
/// b.t_touchdown], z linear plus swing_height * sin(pi s). Before the foot's first contact: that contact; after its
/// last one: the last one (both as swing). @pre ValidateContactPlan(plan) == kOk. @rt safe
FootReference EvalFootReference(const core::ContactPlan& plan, int foot, double t) noexcept;

/// Fills the schedule-dependent parts of `params` (everything but x0) for the horizon starting at state.t = t0:
/// - interval k is a stance interval of foot i when its mid-time t0 + (k + 1/2) dt lies in a contact of foot i
///   (the gait schedule of Fig. 4, shifted with time); that contact gets a foothold slot (at most kSlotsPerFoot per
///   foot, else kCapacityExceeded);
/// - a slot is fixed when its contact has touched down by t0 + dt/2: at the measured sole position (on the ground
///   already) or where the sole's measured velocity takes it at touchdown (about to land), z on the contact's height;
/// - references: contact p_WS per slot (weighted by its stance nodes, eq. 15), CoM height (eq. 14) above the mean
///   ground height of the feet references, mid-feet x-y, upright quaternion with the feet's mean heading, which
///   also orients the constant inertia of eq. 8 in W.
/// Returns kInfeasible when no foot is in stance anywhere in the horizon (a robot on the ground cannot follow that).
/// @pre plan valid. @rt safe
core::Status BuildSchedule(const core::ContactPlan& plan, const SrbdState& state, const MpcConfig& config,
                           SrbdProblem::Params* params) noexcept;

}  // namespace strider::mpc
