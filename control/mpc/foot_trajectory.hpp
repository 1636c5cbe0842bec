// SPDX-License-Identifier: MIT
// Sole trajectories of the MPC plan: at rest on the solved footholds during contacts, smooth swings between them with
// the paper's half-sine apex (Sec. IV-A.2), a swing already under way continuing from the measured sole state.
#pragma once

#include <array>

#include "control/core/messages/contact_plan.hpp"
#include "control/core/robot_dims.hpp"
#include "control/mpc/mpc_input.hpp"

namespace strider::mpc {

/// Sole position, velocity and acceleration of one foot, W.
struct FootState {
  core::Vec3 p = core::Vec3::Zero();    ///< [m]
  core::Vec3 pd = core::Vec3::Zero();   ///< [m/s]
  core::Vec3 pdd = core::Vec3::Zero();  ///< [m/s^2]
  bool stance = false;                  ///< on a contact at t
};

/// In a contact the sole rests on the contact's foothold. A swing from the foothold A it lifts off at t_a to the
/// foothold F it lands on at t_b runs x-y and the ground height along a minimum-jerk blend m(s) = 10s^3 - 15s^4 + 6s^5,
/// s = (t - t_a) / (t_b - t_a), and adds swing_height sin(pi s) in z (the paper's half-sine reference shape). A swing
/// under way at the solve time t0 adds a quintic Hermite correction from the measured sole position and velocity at t0
/// that vanishes (with its first two derivatives) at touchdown, so the trajectory starts at the measured state and
/// still lands on F. After a foot's last contact ends it holds there.
class FootTrajectory {
 public:
  /// `foothold[c]` is the foothold of contact c (solved, measured or the plan's p_WS), `measured` the state at t0.
  /// The plan is referenced, not copied: it must outlive the calls to Eval. @rt worker
  void Setup(const core::ContactPlan* plan, const SrbdState& measured,
             const std::array<core::Vec3, core::kMaxContacts>& foothold) noexcept;
  /// Foot `foot` at time t (>= measured.t). @rt worker
  FootState Eval(int foot, double t) const noexcept;

 private:
  const core::ContactPlan* plan_ = nullptr;
  SrbdState s0_;
  std::array<core::Vec3, core::kMaxContacts> foothold_{};
};

}  // namespace strider::mpc
