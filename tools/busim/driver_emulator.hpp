// SPDX-License-Identifier: MIT
// One emulated joint driver as strider-busim runs it: the driver state machine of PROTOCOL.md §3 (disabled ->
// motor mode -> command-timeout damping), the set-zero offset, command decoding and reply encoding through the
// shared codec, and the joint-side command handed to the simulated joint.
#pragma once

#include <cstdint>

#include "control/core/messages/joint_io.hpp"
#include "hal/socketcan/codec.hpp"
#include "hal/socketcan/topology.hpp"

namespace strider::busim {

namespace sc = hal::socketcan;

class DriverEmulator {
 public:
  enum class Mode : std::uint8_t { kDisabled = 0, kEnabled = 1, kTimedOut = 2 };

  /// @param command_timeout_s the driver watchdog: in motor mode, no impedance command for this long (simulated
  /// time) drops it to damping (kp = 0, tau = 0, kd = spec.damping_kd) and sets DriverError::kCommandTimeout until
  /// the next enable frame.
  void Configure(const sc::JointSpec& spec, double command_timeout_s) noexcept;

  /// What a frame on the command id was.
  enum class Rx : std::uint8_t { kImpedance, kEnable, kDisable, kSetZero, kMalformed };
  /// Handles a frame received on this driver's command id. `m` is the joint's current measurement (joint units),
  /// needed by set-zero. Every frame but a malformed one is answered with a reply (by the caller).
  Rx OnFrame(const sc::CanFrame& f, const core::JointMeasurement& m) noexcept;

  /// Simulated time advanced by dt [s] (one physics step); `commanded` says whether an impedance command arrived
  /// for this step (the watchdog restarts on each one).
  void OnStep(double dt, bool commanded) noexcept;

  /// The command the driver applies to its joint now, joint units (knee: jd). Limp when disabled, damping when
  /// timed out.
  core::JointCommand JointCommand(const core::JointMeasurement& m) const noexcept;

  /// The reply for the joint's measurement `m` (joint units): actuator conversion, zero offset, mode bit and error
  /// flags (the driver's own and `extra_flags`).
  sc::CanFrame MakeReply(const core::JointMeasurement& m, bool fd, bool brs, std::uint8_t extra_flags) const noexcept;

  Mode mode() const noexcept { return mode_; }
  bool enabled_once() const noexcept { return enabled_once_; }
  /// The last impedance command received (actuator units).
  const sc::DriverCommand& last_command() const noexcept { return cmd_; }
  bool has_command() const noexcept { return has_cmd_; }
  double zero_offset() const noexcept { return zero_offset_; }
  std::uint8_t error_flags() const noexcept { return error_flags_; }
  const sc::JointSpec& spec() const noexcept { return spec_; }
  std::uint64_t commands() const noexcept { return commands_; }
  std::uint64_t timeouts() const noexcept { return timeouts_; }

 private:
  sc::JointSpec spec_;
  double timeout_s_ = 0.02;
  Mode mode_ = Mode::kDisabled;
  bool enabled_once_ = false;
  sc::DriverCommand cmd_;
  bool has_cmd_ = false;
  double since_cmd_s_ = 0.0;
  double zero_offset_ = 0.0;  // actuator units: reported q = true q - offset
  std::uint8_t error_flags_ = 0;
  std::uint64_t commands_ = 0, timeouts_ = 0;
};

}  // namespace strider::busim
