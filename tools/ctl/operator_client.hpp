// SPDX-License-Identifier: MIT
// The operator's end of the link (strider-ctl): signs and publishes commands, waits for the robot's
// acknowledgements, keeps the newest telemetry and the link health as seen from here.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "control/core/messages/operator.hpp"
#include "hal/lcm/protocol.hpp"
#include "strider_lcm/event_t.hpp"
#include "strider_lcm/telemetry_t.hpp"

namespace lcm {
class LCM;
class ReceiveBuffer;
}  // namespace lcm

namespace strider::tools::ctl {

/// Link health as seen by the operator.
struct LinkHealth {
  double rate_hz = 0.0;          ///< telemetry rate over the last second (0 before two messages)
  double age_s = -1.0;           ///< since the newest telemetry arrived (-1: none yet)
  double latency_ms = 0.0;       ///< arrival minus the robot's stamp (includes any clock offset between hosts)
  std::uint64_t received = 0;    ///< telemetry messages
  std::uint64_t lost = 0;        ///< gaps in the telemetry sequence
  std::uint64_t restarts = 0;    ///< boot_id changes seen (the robot's link restarted)
  std::uint64_t undecodable = 0; ///< messages on the state/event channels that did not decode
};

/// What became of a command.
enum class Ack : std::uint8_t { kAccepted, kRejected, kNoAnswer };

class OperatorClient {
 public:
  /// @param key nullptr: telemetry only (commands need the key). @throws core::ConfigError for a bad URL.
  OperatorClient(const std::string& url, const hal::lcm::Key* key);
  ~OperatorClient();
  OperatorClient(const OperatorClient&) = delete;
  OperatorClient& operator=(const OperatorClient&) = delete;

  /// Signs and publishes one command (fields from `cmd`; sender, seq and stamp filled here). Returns what was sent.
  core::OperatorCommand Send(core::OperatorCommand cmd);
  /// Sends `cmd` until the link acknowledges it (a fresh seq every `resend_s`, since a lost datagram or a lost
  /// acknowledgement look the same from here) or `timeout_s` passes. *sent: the copy that was answered;
  /// *reason: why it was rejected.
  Ack SendAcknowledged(const core::OperatorCommand& cmd, double timeout_s, core::OperatorCommand* sent,
                       core::RejectReason* reason, double resend_s = 0.25);
  /// Handles incoming messages for up to timeout_ms.
  void Spin(int timeout_ms);
  /// Spins until telemetry arrives or timeout_s passes; true when it did.
  bool WaitForState(double timeout_s);

  bool has_state() const noexcept { return have_state_; }
  const strider_lcm::telemetry_t& state() const noexcept { return state_; }
  LinkHealth health() const;
  /// Events received since the previous call, oldest first.
  std::vector<strider_lcm::event_t> TakeEvents();
  std::uint64_t sender() const noexcept { return sender_; }
  bool has_key() const noexcept { return key_.has_value(); }
  ::lcm::LCM& handle() noexcept { return *lcm_; }

 private:
  void OnState(const ::lcm::ReceiveBuffer* rb, const std::string& channel);
  void OnEvent(const ::lcm::ReceiveBuffer* rb, const std::string& channel);

  std::unique_ptr<::lcm::LCM> lcm_;
  std::optional<hal::lcm::Key> key_;
  std::uint64_t sender_ = 0;
  std::uint64_t seq_ = 0;
  bool have_state_ = false;
  strider_lcm::telemetry_t state_{};
  std::int64_t state_rx_ns_ = 0;
  std::deque<std::int64_t> rx_times_ns_;  // arrivals within the last second
  LinkHealth health_;
  std::vector<strider_lcm::event_t> events_;
};

/// A command of `kind` with its fields: goal (a, b, c) = (x [m], y [m], yaw [rad]) or velocity (vx [m/s], vy [m/s],
/// wz [rad/s]); the others ignore them. Sender, seq and stamp are OperatorClient::Send's.
core::OperatorCommand MakeCommand(core::OperatorCommandKind kind, double a = 0.0, double b = 0.0, double c = 0.0);

}  // namespace strider::tools::ctl
