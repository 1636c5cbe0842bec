// SPDX-License-Identifier: MIT
// The feet between contacts: which foot stands, where a swinging foot's reference goes (from its measured liftoff
// position to its touchdown target, retargeted without jumps while the target moves) and when a foot touches down.
#pragma once

#include <array>
#include <cstdint>

#include "control/core/messages/contact_plan.hpp"
#include "control/core/messages/mpc_plan.hpp"
#include "control/core/robot_dims.hpp"
#include "control/footstep/goal_gait.hpp"
#include "control/wbc/swing_trajectory.hpp"

namespace strider::locomotion {

/// Parameters of the swing reference.
struct SwingConfig {
  double height_m = 0.08;         ///< apex of the swing above the higher end [m]
  double sink_m = 0.01;           ///< the reference ends this far below the surface [m]
  double freeze_fraction = 0.8;   ///< the touchdown target is frozen for the last (1 - this) of a swing
  /// A retarget may add at most this much x-y acceleration to the path [m/s^2] (<= 0: unbounded). The quintic that
  /// moves the end point by d in the remaining time T peaks at (10 / sqrt 3) |d| / T^2, so a move is cut to
  /// a_max T^2 sqrt(3) / 10 (20 m/s^2: 5 cm with 0.12 s left, 31 cm with 0.3 s). Off by default (README).
  double retarget_accel_mps2 = 0.0;
  /// The MPC's foothold replaces the planner's target only while it lies within this distance of it [m] (<= 0: always).
  /// The MPC bounds its footholds to a box around the target it was given; farther away, the MPC plan was solved for
  /// an earlier target (a failed solve re-publishes the previous plan) and the planner's newer target is used.
  double mpc_foothold_tolerance_m = 0.0;
  /// An MPC foothold is moved into `reach` of the other foot's contact before it (the MPC's box bounds it around the
  /// target only, not against the stance foot). Off: it is only counted (SwingStats::mpc_footholds_clamped).
  bool clamp_to_reach = false;
  footstep::StepReach reach{};
};

/// Counters since Init.
struct SwingStats {
  std::uint32_t retargets = 0;         ///< mid-swing re-plans of the x-y path
  std::uint32_t retargets_cut = 0;     ///< of those, cut to the acceleration bound
  double cut_max_m = 0.0;              ///< largest part of a move that was cut [m]
  std::uint32_t mpc_footholds_ignored = 0;  ///< swing ticks whose MPC foothold was too far from the planner's target
  std::uint32_t mpc_footholds_clamped = 0;  ///< swing ticks whose MPC foothold lay outside the leg's reach (moved
                                            ///< into it when clamp_to_reach is on)
  double clamp_max_m = 0.0;                 ///< the farthest outside [m]
};

/// One foot's reference for the whole-body controller at one tick (world frame W).
struct FootTarget {
  bool stance = true;
  double yaw = 0.0;                     ///< heading of the contact (swing: of the next contact) [rad]
  core::Vec3 p = core::Vec3::Zero();    ///< sole position reference [m]
  core::Vec3 v = core::Vec3::Zero();    ///< [m/s]
  core::Vec3 a = core::Vec3::Zero();    ///< [m/s^2]
  bool touched_down = false;            ///< this tick ended a swing (the foot stands at `p`)
};

/// Per-foot swing state across ticks. A foot in stance holds its measured sole; at liftoff its swing starts from the
/// measured sole toward the touchdown target: the planner's next contact of the foot, moved in x-y to the MPC's
/// foothold when the MPC plan covers the touchdown (its x-y tracking is deliberately light, paper Sec. IV-A.2) and
/// that foothold lies within `mpc_foothold_tolerance_m` of the planner's contact, clamped (clamp_to_reach) into the
/// leg's reach of the other foot's contact before it. While less than `freeze_fraction` of the swing has passed, a
/// moved target or touchdown time re-plans the x-y path from the current reference (SwingPathXY: continuous position,
/// velocity, acceleration), by at most what `retarget_accel_mps2` allows in the time left; after it the target holds.
class SwingTracker {
 public:
  /// @rt init-only
  void Init(const SwingConfig& config) noexcept {
    cfg_ = config;
    stats_ = SwingStats{};
  }

  /// The reference of `foot` at time t [s].
  /// @param planned  the contact plan the feet follow (sorted by touchdown)
  /// @param mpc_plan the newest usable MPC plan, or nullptr
  /// @param p_now    measured sole position of the foot [m], W
  /// @rt safe
  FootTarget Update(int foot, double t, const core::ContactPlan& planned, const core::MpcPlan* mpc_plan,
                    const core::Vec3& p_now) noexcept;

  const SwingStats& stats() const noexcept { return stats_; }
  /// Whether `foot` stood at the previous Update (false during a swing, and at the tick it lands until Update runs).
  /// @rt safe
  bool was_stance(int foot) const noexcept { return feet_[static_cast<std::size_t>(foot)].prev_stance; }

 private:
  struct Foot {
    bool prev_stance = true;
    bool started = false;  // the swing's x-y path was started (at the first swing tick)
    core::Vec3 liftoff = core::Vec3::Zero();
    core::Vec3 target = core::Vec3::Zero();  // where the swing lands (x-y: after the acceleration bound)
    Eigen::Vector2d requested = Eigen::Vector2d::Zero();  // the target last asked for (x-y)
    wbc::SwingPathXY xy;
  };
  /// `xy` (the MPC's foothold for contact `next` of `planned`) moved into the reach of contact next - 1 when that is
  /// the other foot's and clamp_to_reach is on (counted either way). @rt safe
  Eigen::Vector2d ReachableFoothold(const core::ContactPlan& planned, int next, const Eigen::Vector2d& xy) noexcept;

  SwingConfig cfg_;
  SwingStats stats_;
  std::array<Foot, core::kNumFeet> feet_{};
};

}  // namespace strider::locomotion
