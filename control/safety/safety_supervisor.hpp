// SPDX-License-Identifier: MIT
// Safety supervisor run every control tick: checks measurements and the outgoing command against the robot's
// limits and the loop's health, latches faults (id, cycle, index, value) and sanitises the command.
#pragma once

#include <cstdint>

#include "control/core/fault.hpp"
#include "control/core/messages/joint_io.hpp"
#include "control/core/robot_description.hpp"
#include "control/core/robot_dims.hpp"

namespace strider::safety {

struct SafetyConfig {
  // Fault thresholds are beyond the limits the controller itself respects (the WBC keeps |qd| <= 0.9 x limit), at
  // the relative fault threshold DRACO3's actuator boards use (1.1 x limit, axon `Limits` parameters,
  // ../shared/reference/hardware.md §3): a violation means runaway, not a hard step.
  double position_margin_rad = 0.05;   ///< measured q may exceed the URDF limits by this much
  double velocity_factor = 1.1;        ///< measured |qd| may reach this times the URDF velocity limit
  double torque_factor = 1.05;         ///< commanded |tau_ff| above factor x effort limit latches (before clamping)
  double max_plan_age_s = 0.3;         ///< MPC plan older than this: hold ...
  double stale_hold_s = 0.2;           ///< ... for this long, then latch kStalePlan
  int max_consecutive_overruns = 10;   ///< tick overruns in a row before kTickOverrun
  int max_reply_age_cycles = 3;        ///< a joint whose reply is older than this latches kReplyTimeout
  double min_base_height_m = 0.5;      ///< below: fall (DESIGN §6 "fell")
  double max_tilt_rad = 0.785398;      ///< above (45 deg): fall
};

struct SupervisorInput {
  std::uint64_t cycle = 0;
  const core::JointSample* joints = nullptr;
  bool hal_read_ok = true;
  int hal_error_code = 0;
  bool plan_required = false;     ///< the controller is using the MPC (walk mode)
  double plan_age_s = 0.0;        ///< age of the newest MPC plan [s] (inf: none)
  int consecutive_overruns = 0;
  double base_height_m = 1.0;     ///< estimated
  double tilt_rad = 0.0;          ///< estimated torso tilt from vertical
  bool estop = false;
};

/// @rt safe after Init.
class SafetySupervisor {
 public:
  /// Limits from the robot description (actuated joints). @rt init-only
  void Init(const SafetyConfig& config, const core::RobotDescription& desc);
  /// Checks everything; latches faults into faults(). Returns true when a fault is latched (now or before).
  bool Check(const SupervisorInput& in, const core::JointCommandSet& cmd) noexcept;
  /// Replaces non-finite command fields by the damping command and clamps tau_ff to the limits. @rt safe
  void Sanitise(const core::JointSample& joints, const core::ActuatedVector& damping_kd,
                core::JointCommandSet* cmd) const noexcept;
  const core::FaultSet& faults() const noexcept { return faults_; }
  core::FaultSet& mutable_faults() noexcept { return faults_; }
  void Clear() noexcept { faults_.Clear(); stale_since_s_ = -1.0; }

 private:
  SafetyConfig cfg_;
  core::ActuatedVector q_lo_ = core::ActuatedVector::Zero(), q_hi_ = core::ActuatedVector::Zero();
  core::ActuatedVector qd_max_ = core::ActuatedVector::Zero(), tau_max_ = core::ActuatedVector::Zero();
  core::FaultSet faults_;
  double stale_since_s_ = -1.0;
  double stale_time_s_ = 0.0;
};

}  // namespace strider::safety
