// SPDX-License-Identifier: MIT
#include "control/safety/safety_supervisor.hpp"

#include <cmath>

namespace strider::safety {

void SafetySupervisor::Init(const SafetyConfig& config, const core::RobotDescription& desc) {
  cfg_ = config;
  for (int a = 0; a < core::kNumActuated; ++a) {
    const auto& j = desc.joints[static_cast<std::size_t>(core::kActuatedJoint[static_cast<std::size_t>(a)])];
    q_lo_(a) = j.lower - cfg_.position_margin_rad;
    q_hi_(a) = j.upper + cfg_.position_margin_rad;
    qd_max_(a) = j.velocity * cfg_.velocity_factor;
    tau_max_(a) = j.effort;
  }
  Clear();
}

bool SafetySupervisor::Check(const SupervisorInput& in, const core::JointCommandSet& cmd) noexcept {
  using core::FaultId;
  const std::uint64_t c = in.cycle;
  if (in.estop) faults_.Latch(FaultId::kEstop, c, -1, 1.0);
  if (!in.hal_read_ok) faults_.Latch(FaultId::kHalReadError, c, -1, static_cast<double>(in.hal_error_code));
  if (in.joints != nullptr) {
    for (int a = 0; a < core::kNumActuated; ++a) {
      const auto& j = in.joints->joint[static_cast<std::size_t>(a)];
      if (!std::isfinite(j.q) || !std::isfinite(j.qd)) {
        faults_.Latch(FaultId::kNonFiniteState, c, a, 0.0);
        continue;
      }
      if (j.q < q_lo_(a) || j.q > q_hi_(a)) faults_.Latch(FaultId::kJointPositionLimit, c, a, j.q);
      if (std::abs(j.qd) > qd_max_(a)) faults_.Latch(FaultId::kJointVelocityLimit, c, a, j.qd);
      if (j.error_flags != 0) faults_.Latch(FaultId::kDriverError, c, a, static_cast<double>(j.error_flags));
      if (static_cast<int>(j.age_cycles) > cfg_.max_reply_age_cycles)
        faults_.Latch(FaultId::kReplyTimeout, c, a, static_cast<double>(j.age_cycles));
    }
  }
  for (int a = 0; a < core::kNumActuated; ++a) {
    const auto& j = cmd.joint[static_cast<std::size_t>(a)];
    const bool finite = std::isfinite(j.tau_ff) && std::isfinite(j.q_des) && std::isfinite(j.qd_des) &&
                        std::isfinite(j.kp) && std::isfinite(j.kd);
    if (!finite) {
      faults_.Latch(FaultId::kNonFiniteCommand, c, a, 0.0);
      continue;
    }
    if (std::abs(j.tau_ff) > cfg_.torque_factor * tau_max_(a) + 1e-9)
      faults_.Latch(FaultId::kJointTorqueLimit, c, a, j.tau_ff);
  }
  if (in.plan_required && in.plan_age_s > cfg_.max_plan_age_s) {
    if (stale_since_s_ < 0.0) stale_since_s_ = in.plan_age_s;
    if (in.plan_age_s - stale_since_s_ > cfg_.stale_hold_s) faults_.Latch(FaultId::kStalePlan, c, -1, in.plan_age_s);
  } else {
    stale_since_s_ = -1.0;
  }
  if (in.consecutive_overruns > cfg_.max_consecutive_overruns)
    faults_.Latch(FaultId::kTickOverrun, c, -1, static_cast<double>(in.consecutive_overruns));
  if (in.base_height_m < cfg_.min_base_height_m) faults_.Latch(FaultId::kFall, c, 0, in.base_height_m);
  if (in.tilt_rad > cfg_.max_tilt_rad) faults_.Latch(FaultId::kFall, c, 1, in.tilt_rad);
  return faults_.any();
}

void SafetySupervisor::Sanitise(const core::JointSample& joints, const core::ActuatedVector& damping_kd,
                                core::JointCommandSet* cmd) const noexcept {
  for (int a = 0; a < core::kNumActuated; ++a) {
    auto& j = cmd->joint[static_cast<std::size_t>(a)];
    const bool finite = std::isfinite(j.tau_ff) && std::isfinite(j.q_des) && std::isfinite(j.qd_des) &&
                        std::isfinite(j.kp) && std::isfinite(j.kd) && j.kp >= 0.0 && j.kd >= 0.0;
    if (!finite) {
      const double q = joints.joint[static_cast<std::size_t>(a)].q;
      j = core::JointCommand{0.0, std::isfinite(q) ? q : 0.0, 0.0, 0.0, damping_kd(a)};
      continue;
    }
    const double lim = tau_max_(a);
    j.tau_ff = j.tau_ff > lim ? lim : (j.tau_ff < -lim ? -lim : j.tau_ff);
  }
}

}  // namespace strider::safety
