// SPDX-License-Identifier: MIT
// Footstep (contact) sequence with timing: the nominal plan, the planner's output, and the MPC's reference.
#pragma once

#include <array>
#include <cstdint>
#include <limits>

#include "control/core/robot_dims.hpp"

namespace strider::core {

/// One footstep: foot `foot` is on the ground at p_WS from t_touchdown until t_liftoff.
struct Contact {
  std::uint8_t foot = kLeft;   ///< kLeft or kRight
  Vec3 p_WS = Vec3::Zero();    ///< sole centre in the world [m]
  double yaw = 0.0;            ///< heading of the foot [rad]
  double t_touchdown = -std::numeric_limits<double>::infinity();  ///< [s]
  double t_liftoff = std::numeric_limits<double>::infinity();     ///< [s]
};

/// Contacts sorted by t_touchdown. The first two are the initial stance of the left and right foot.
struct ContactPlan {
  std::uint32_t seq = 0;  ///< incremented whenever positions or timing change
  int count = 0;
  std::array<Contact, kMaxContacts> contact{};
  double swing_height = 0.08;  ///< apex of the half-sine swing reference [m]
};

/// Index of the contact of `foot` on the ground at t, t_touchdown <= t + eps and t < t_liftoff (-1: none). `eps`
/// admits a touchdown time a rounding past the tick's t (the controller's ticks: 1e-9 s). @rt safe
inline int StandingContact(const ContactPlan& plan, int foot, double t, double eps = 0.0) noexcept {
  for (int j = 0; j < plan.count; ++j) {
    const Contact& c = plan.contact[static_cast<std::size_t>(j)];
    if (c.foot == foot && c.t_touchdown <= t + eps && t < c.t_liftoff) return j;
  }
  return -1;
}

}  // namespace strider::core
