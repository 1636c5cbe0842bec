// SPDX-License-Identifier: MIT
// HAL interface of the operator link, as the RT loop sees it: accepted commands and heartbeats in, state telemetry
// and events out. Backends: hal/lcm (LCM, a non-RT comms thread behind wait-free buffers); a scripted link for
// lockstep tests. Authentication, replay protection and range checks happen in the backend, before anything
// reaches these methods: what the RT loop takes here has already been accepted.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "control/core/messages/operator.hpp"

namespace strider::hal {

/// The RT side of the operator link. Every method is wait-free and allocation-free, and none calls into the
/// network library; the RT loop calls Poll() once at the start of every tick, then the others.
class OperatorLink {
 public:
  /// last_heartbeat_ns() before any heartbeat arrived.
  static constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::min();

  virtual ~OperatorLink() = default;
  /// Takes what arrived since the previous call and stamps it with `now_ns`, the loop clock's time of this tick
  /// (commands' arrival_ns, last_heartbeat_ns()); also the telemetry decimation clock. @rt safe
  virtual void Poll(std::int64_t now_ns) noexcept = 0;
  /// Next accepted command, oldest first, an e-stop before anything else: an e-stop that arrived before Poll() is
  /// returned by the first TakeCommand() after it, whatever else is queued. false when none. @rt safe
  virtual bool TakeCommand(core::OperatorCommand* out) noexcept = 0;
  /// Loop-clock time [ns] of the Poll() that first saw the newest valid heartbeat (every accepted command counts as
  /// one); kNever before the first. Resolution: one tick. @rt safe
  virtual std::int64_t last_heartbeat_ns() const noexcept = 0;
  /// Hands one telemetry sample to the link; the link keeps one per telemetry period (of Poll's clock) and drops
  /// the rest. Never blocks: a full ring drops the sample and counts it. @rt safe
  virtual void PublishTelemetry(const core::StateTelemetry& state) noexcept = 0;
  /// Hands one event to the link (mode change, fault, command applied or refused). A full ring drops it and counts
  /// it. @rt safe
  virtual void PublishEvent(const core::OperatorEvent& event) noexcept = 0;
};

/// The telemetry decimation of every OperatorLink: of the samples offered, keeps one per period of the loop clock,
/// on a fixed grid from the first kept one (a sample that comes more than a period late restarts the grid).
class TelemetryRate {
 public:
  static constexpr double kDefaultHz = 200.0;
  /// @param rate_hz kept samples per second of the loop clock, in [1, 1000] @rt init-only
  explicit TelemetryRate(double rate_hz = kDefaultHz) noexcept
      : period_ns_(static_cast<std::int64_t>(std::llround(1e9 / rate_hz))) {}
  /// Whether the sample offered at now_ns is kept. @rt safe
  bool Keep(std::int64_t now_ns) noexcept {
    if (now_ns < next_ns_) return false;
    next_ns_ = next_ns_ + period_ns_ > now_ns ? next_ns_ + period_ns_ : now_ns + period_ns_;
    return true;
  }

 private:
  std::int64_t period_ns_;
  std::int64_t next_ns_ = OperatorLink::kNever;
};

}  // namespace strider::hal
