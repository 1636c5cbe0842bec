// SPDX-License-Identifier: MIT
// Latched fault set: each fault has an id, the control cycle it tripped on, the index it concerns and the value.
#pragma once

#include <array>
#include <cstdint>

namespace strider::core {

enum class FaultId : std::uint8_t {
  kNone = 0,
  kJointPositionLimit,  ///< index = actuated joint, value = measured q [rad]
  kJointVelocityLimit,  ///< index = actuated joint, value = measured qd [rad/s]
  kJointTorqueLimit,    ///< index = actuated joint, value = commanded torque [N m]
  kNonFiniteCommand,    ///< index = actuated joint (or -1), value = offending field id
  kNonFiniteState,      ///< index = state element, value = 0
  kStalePlan,           ///< value = plan age [s]
  kHalReadError,        ///< index = bus/device, value = error code
  kHalWriteError,       ///< index = bus/device, value = error code
  kTickOverrun,         ///< value = consecutive overruns
  kDriverError,         ///< index = actuated joint, value = driver error flags
  kReplyTimeout,        ///< index = actuated joint, value = reply age [cycles]
  kBusOff,              ///< index = bus
  kBusErrorPassive,     ///< index = bus
  kFall,                ///< value = base height [m] or tilt [rad]
  kEstop,               ///< external e-stop
  kMpcFailure,          ///< value = consecutive failures
  kImuError,            ///< value = error code
  kCount,
};

constexpr const char* ToString(FaultId id) {
  switch (id) {
    case FaultId::kNone: return "none";
    case FaultId::kJointPositionLimit: return "joint_position_limit";
    case FaultId::kJointVelocityLimit: return "joint_velocity_limit";
    case FaultId::kJointTorqueLimit: return "joint_torque_limit";
    case FaultId::kNonFiniteCommand: return "non_finite_command";
    case FaultId::kNonFiniteState: return "non_finite_state";
    case FaultId::kStalePlan: return "stale_plan";
    case FaultId::kHalReadError: return "hal_read_error";
    case FaultId::kHalWriteError: return "hal_write_error";
    case FaultId::kTickOverrun: return "tick_overrun";
    case FaultId::kDriverError: return "driver_error";
    case FaultId::kReplyTimeout: return "reply_timeout";
    case FaultId::kBusOff: return "bus_off";
    case FaultId::kBusErrorPassive: return "bus_error_passive";
    case FaultId::kFall: return "fall";
    case FaultId::kEstop: return "estop";
    case FaultId::kMpcFailure: return "mpc_failure";
    case FaultId::kImuError: return "imu_error";
    case FaultId::kCount: break;
  }
  return "unknown";
}

struct FaultRecord {
  FaultId id = FaultId::kNone;
  std::uint64_t cycle = 0;  ///< control cycle at which it latched
  std::int32_t index = -1;  ///< joint, bus or element it concerns (-1: none)
  double value = 0.0;       ///< value that tripped it (unit per FaultId)
};

/// Latched set of faults. The first record of each id is kept; `first()` is the fault that tripped the system.
/// @rt safe
class FaultSet {
 public:
  void Latch(FaultId id, std::uint64_t cycle, std::int32_t index, double value) noexcept {
    const auto bit = std::uint64_t{1} << static_cast<unsigned>(id);
    if ((mask_ & bit) == 0) {
      records_[static_cast<unsigned>(id)] = FaultRecord{id, cycle, index, value};
      if (mask_ == 0) first_ = records_[static_cast<unsigned>(id)];
      mask_ |= bit;
    }
  }
  bool any() const noexcept { return mask_ != 0; }
  bool has(FaultId id) const noexcept { return (mask_ >> static_cast<unsigned>(id)) & 1U; }
  std::uint64_t mask() const noexcept { return mask_; }
  const FaultRecord& first() const noexcept { return first_; }
  const FaultRecord& record(FaultId id) const noexcept { return records_[static_cast<unsigned>(id)]; }
  void Clear() noexcept { *this = FaultSet{}; }

 private:
  std::uint64_t mask_ = 0;
  FaultRecord first_{};
  std::array<FaultRecord, static_cast<unsigned>(FaultId::kCount)> records_{};
};

}  // namespace strider::core
