// SPDX-License-Identifier: MIT
// Emulated joint driver (PROTOCOL.md §3).
#include "tools/busim/driver_emulator.hpp"

namespace strider::busim {

void DriverEmulator::Configure(const sc::JointSpec& spec, double command_timeout_s) noexcept {
  spec_ = spec;
  timeout_s_ = command_timeout_s;
  mode_ = Mode::kDisabled;
  enabled_once_ = false;
  has_cmd_ = false;
  since_cmd_s_ = 0.0;
  zero_offset_ = 0.0;
  error_flags_ = 0;
}

DriverEmulator::Rx DriverEmulator::OnFrame(const sc::CanFrame& f, const core::JointMeasurement& m) noexcept {
  sc::DriverCommand c;
  sc::Special sp = sc::Special::kNone;
  const sc::CommandKind k = sc::DecodeCommand(f.data.data(), f.len, spec_.ranges, &c, &sp);
  if (k == sc::CommandKind::kMalformed) return Rx::kMalformed;
  if (k == sc::CommandKind::kSpecial) {
    switch (sp) {
      case sc::Special::kEnable:
        // Entering motor mode clears the watchdog state; the joint is damped until the first command.
        mode_ = Mode::kEnabled;
        enabled_once_ = true;
        error_flags_ = static_cast<std::uint8_t>(error_flags_ & ~sc::Bit(sc::DriverError::kCommandTimeout));
        has_cmd_ = false;
        since_cmd_s_ = 0.0;
        return Rx::kEnable;
      case sc::Special::kDisable:
        mode_ = Mode::kDisabled;
        has_cmd_ = false;
        return Rx::kDisable;
      case sc::Special::kSetZero:
        // Only outside motor mode (as MIT drivers do): the current actuator position becomes zero.
        if (mode_ == Mode::kDisabled) zero_offset_ = spec_.ratio * m.q;
        return Rx::kSetZero;
      case sc::Special::kNone: break;
    }
    return Rx::kMalformed;
  }
  ++commands_;
  if (mode_ == Mode::kEnabled) {
    cmd_ = c;
    cmd_.q_des += zero_offset_;  // commands are in the driver's (zeroed) frame
    has_cmd_ = true;
    since_cmd_s_ = 0.0;
  }
  return Rx::kImpedance;
}

void DriverEmulator::OnStep(double dt, bool commanded) noexcept {
  if (mode_ != Mode::kEnabled) return;
  if (commanded) return;  // OnFrame restarted the watchdog
  since_cmd_s_ += dt;
  if (since_cmd_s_ >= timeout_s_ - 1e-12) {
    mode_ = Mode::kTimedOut;
    error_flags_ = static_cast<std::uint8_t>(error_flags_ | sc::Bit(sc::DriverError::kCommandTimeout));
    ++timeouts_;
  }
}

core::JointCommand DriverEmulator::JointCommand(const core::JointMeasurement& m) const noexcept {
  const double r = spec_.ratio;
  switch (mode_) {
    case Mode::kDisabled: return core::JointCommand{};  // limp
    case Mode::kTimedOut: return core::JointCommand{0.0, m.q, 0.0, 0.0, spec_.damping_kd * r * r};
    case Mode::kEnabled:
      if (!has_cmd_) return core::JointCommand{0.0, m.q, 0.0, 0.0, spec_.damping_kd * r * r};
      return sc::ToJoint(cmd_, r);
  }
  return core::JointCommand{};
}

sc::CanFrame DriverEmulator::MakeReply(const core::JointMeasurement& m, bool fd, bool brs,
                                       std::uint8_t extra_flags) const noexcept {
  sc::DriverState s = sc::ToActuatorState(m, spec_.ratio);
  s.q -= zero_offset_;
  s.enabled = mode_ != Mode::kDisabled;
  s.error_flags = static_cast<std::uint8_t>(error_flags_ | extra_flags);
  if (s.temperature_c == 0.0) s.temperature_c = 35.0;  // the simulated joint has no thermal model
  sc::CanFrame f;
  f.id = sc::ReplyId(spec_.node);
  f.len = static_cast<std::uint8_t>(sc::kReplyBytes);
  f.fd = fd;
  f.fd_flags = brs ? CANFD_BRS : 0;
  (void)sc::EncodeReply(s, spec_.ranges, static_cast<std::uint8_t>(spec_.node), f.data.data());
  return f;
}

}  // namespace strider::busim
