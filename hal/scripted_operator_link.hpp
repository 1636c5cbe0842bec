// SPDX-License-Identifier: MIT
// hal::OperatorLink played from a script in loop time: the scenario's `commands:` list of lockstep runs, so that
// deterministic tests exercise the RT loop's command handling exactly as commands over LCM do (same interface, same
// bounds, same e-stop priority, same telemetry decimation). The scripted operator sends a heartbeat every 0.1 s of
// loop time from the start, except between a kLinkLost step and the next kLinkRestored.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "control/core/messages/operator.hpp"
#include "hal/operator_limits.hpp"
#include "hal/operator_link.hpp"

namespace strider::hal {

/// One step of an operator script.
struct ScriptStep {
  enum class Action : std::uint8_t {
    kCommand = 0,       ///< `command` arrives (its kind and fields; sender, seq and stamp are the link's)
    kLinkLost = 1,      ///< heartbeats stop from here
    kLinkRestored = 2,  ///< heartbeats resume from here
  };
  double at_s = 0.0;  ///< loop time [s]
  Action action = Action::kCommand;
  core::OperatorCommand command;
};

class ScriptedOperatorLink final : public OperatorLink {
 public:
  static constexpr int kMaxSteps = 64;
  static constexpr std::size_t kMaxEvents = 256;  ///< events kept for inspection; later ones are counted as drops
  static constexpr double kHeartbeatPeriodS = 0.1;
  static constexpr std::uint64_t kSender = 1;     ///< the sender id of scripted commands

  /// Takes a script: steps sorted by at_s, at_s finite and >= 0, command steps of a command kind (not heartbeat)
  /// whose fields pass CheckCommandFields. Returns -1, or the index of the first bad step with *reason (kBadKind,
  /// kNonFinite, kOutOfRange; kOutOfRange also for an unsorted or negative time or more than kMaxSteps steps, index
  /// kMaxSteps). The link is unchanged when a step is bad. @rt init-only
  int Load(const ScriptStep* steps, int n, const OperatorLimits& limits, core::RejectReason* reason) noexcept {
    if (n > kMaxSteps) {
      *reason = core::RejectReason::kOutOfRange;
      return kMaxSteps;
    }
    for (int i = 0; i < n; ++i) {
      const ScriptStep& s = steps[i];
      core::RejectReason r = core::RejectReason::kNone;
      if (!std::isfinite(s.at_s)) r = core::RejectReason::kNonFinite;
      else if (s.at_s < 0.0 || (i > 0 && s.at_s < steps[i - 1].at_s)) r = core::RejectReason::kOutOfRange;
      else if (s.action == ScriptStep::Action::kCommand)
        r = s.command.kind == core::OperatorCommandKind::kHeartbeat ? core::RejectReason::kBadKind
                                                                     : CheckCommandFields(s.command, limits);
      if (r != core::RejectReason::kNone) {
        *reason = r;
        return i;
      }
    }
    for (int i = 0; i < n; ++i) steps_[static_cast<std::size_t>(i)] = steps[i];
    n_ = n;
    return -1;
  }
  /// The loop clock's reading at loop time 0 [ns]. Default 0 (lockstep: the simulated clock starts at 0).
  /// @rt init-only
  void SetEpoch(std::int64_t epoch_ns) noexcept { epoch_ns_ = epoch_ns; }
  /// @param telemetry_rate_hz as LinkMailbox's @rt init-only
  void SetTelemetryRate(double telemetry_rate_hz) noexcept { telemetry_rate_ = TelemetryRate(telemetry_rate_hz); }

  // ---- hal::OperatorLink (every method @rt safe) ----
  void Poll(std::int64_t now_ns) noexcept override {
    now_ns_ = now_ns;
    const double t = static_cast<double>(now_ns - epoch_ns_) * 1e-9;
    for (; next_ < n_ && steps_[static_cast<std::size_t>(next_)].at_s <= t + 1e-9; ++next_) {
      const ScriptStep& s = steps_[static_cast<std::size_t>(next_)];
      if (s.action == ScriptStep::Action::kLinkLost) {
        link_up_ = false;
        continue;
      }
      if (s.action == ScriptStep::Action::kLinkRestored) {
        link_up_ = true;
        last_heartbeat_t_ = -kHeartbeatPeriodS;  // one now
        continue;
      }
      core::OperatorCommand c = s.command;
      c.sender = kSender;
      c.seq = ++seq_;
      c.stamp_us = static_cast<std::int64_t>(std::llround(s.at_s * 1e6));
      c.arrival_ns = now_ns;
      if (c.kind == core::OperatorCommandKind::kEstop) {
        estop_ = c;
        estop_pending_ = true;
      } else {
        queue_[static_cast<std::size_t>(tail_++)] = c;  // one slot per step: never full
      }
      last_heartbeat_ns_ = now_ns;  // an accepted command counts as a heartbeat
    }
    if (link_up_ && t - last_heartbeat_t_ >= kHeartbeatPeriodS - 1e-9) {
      last_heartbeat_t_ = t;
      last_heartbeat_ns_ = now_ns;
    }
  }
  bool TakeCommand(core::OperatorCommand* out) noexcept override {
    if (estop_pending_) {
      estop_pending_ = false;
      *out = estop_;
      return true;
    }
    if (head_ == tail_) return false;
    *out = queue_[static_cast<std::size_t>(head_++)];
    return true;
  }
  std::int64_t last_heartbeat_ns() const noexcept override { return last_heartbeat_ns_; }
  void PublishTelemetry(const core::StateTelemetry& state) noexcept override {
    if (!telemetry_rate_.Keep(now_ns_)) return;
    last_telemetry_ = state;
    ++telemetry_kept_;
  }
  void PublishEvent(const core::OperatorEvent& event) noexcept override {
    if (events_ < kMaxEvents) event_[events_++] = event;
    else ++event_drops_;
  }

  // ---- inspection (tests, run summaries) ----
  /// @rt safe
  std::uint64_t telemetry_kept() const noexcept { return telemetry_kept_; }
  /// @rt safe
  const core::StateTelemetry& last_telemetry() const noexcept { return last_telemetry_; }
  /// @rt safe
  std::size_t events() const noexcept { return events_; }
  /// @pre i < events() @rt safe
  const core::OperatorEvent& event(std::size_t i) const noexcept { return event_[i]; }
  /// @rt safe
  std::uint64_t event_drops() const noexcept { return event_drops_; }

 private:
  std::array<ScriptStep, kMaxSteps> steps_{};
  int n_ = 0, next_ = 0;
  std::int64_t epoch_ns_ = 0, now_ns_ = 0;
  std::uint64_t seq_ = 0;
  std::array<core::OperatorCommand, kMaxSteps> queue_{};
  int head_ = 0, tail_ = 0;
  core::OperatorCommand estop_;
  bool estop_pending_ = false;
  bool link_up_ = true;
  double last_heartbeat_t_ = -kHeartbeatPeriodS;
  std::int64_t last_heartbeat_ns_ = kNever;
  TelemetryRate telemetry_rate_;
  core::StateTelemetry last_telemetry_;
  std::uint64_t telemetry_kept_ = 0;
  std::array<core::OperatorEvent, kMaxEvents> event_{};
  std::size_t events_ = 0;
  std::uint64_t event_drops_ = 0;
};

}  // namespace strider::hal
