// SPDX-License-Identifier: MIT
// The RT half of the LCM operator link: hal::OperatorLink over wait-free buffers that the comms thread
// (hal/lcm/lcm_comms) fills and drains. Commands: an SPSC ring; e-stop: its own triple buffer, so a full ring can
// never hold it back; heartbeats: a counter; telemetry and events: SPSC rings with drop counters.
#pragma once

#include <atomic>
#include <cstdint>

#include "control/core/messages/operator.hpp"
#include "control/core/spsc_ring.hpp"
#include "control/core/triple_buffer.hpp"
#include "hal/operator_link.hpp"

namespace strider::hal::lcm {

class LinkMailbox final : public hal::OperatorLink {
 public:
  static constexpr std::size_t kCommandSlots = 16;    ///< commands queued for the RT loop
  static constexpr std::size_t kTelemetrySlots = 64;  ///< 0.32 s of telemetry at 200 Hz
  static constexpr std::size_t kEventSlots = 64;

  /// @param telemetry_rate_hz samples kept per second of the loop clock, in [1, 1000] @rt init-only
  explicit LinkMailbox(double telemetry_rate_hz = hal::TelemetryRate::kDefaultHz) noexcept
      : telemetry_rate_(telemetry_rate_hz) {}

  // ---- RT side (hal::OperatorLink; every method @rt safe) ----
  void Poll(std::int64_t now_ns) noexcept override {
    now_ns_ = now_ns;
    if (estop_.Update()) estop_pending_ = true;
    const std::uint64_t hb = heartbeats_.load(std::memory_order_acquire);
    if (hb != heartbeats_seen_) {
      heartbeats_seen_ = hb;
      last_heartbeat_ns_ = now_ns;
    }
  }
  bool TakeCommand(core::OperatorCommand* out) noexcept override {
    if (estop_pending_) {
      estop_pending_ = false;
      *out = estop_.read();
    } else if (!commands_.Pop(out)) {
      return false;
    }
    out->arrival_ns = now_ns_;
    return true;
  }
  std::int64_t last_heartbeat_ns() const noexcept override { return last_heartbeat_ns_; }
  void PublishTelemetry(const core::StateTelemetry& state) noexcept override {
    if (telemetry_rate_.Keep(now_ns_)) (void)telemetry_.Push(state);
  }
  void PublishEvent(const core::OperatorEvent& event) noexcept override { (void)events_.Push(event); }

  // ---- comms-thread side ----
  /// Queues an accepted command (not an e-stop, not a heartbeat). false: the ring is full, nothing queued.
  /// @rt worker
  bool PushCommand(const core::OperatorCommand& cmd) noexcept { return commands_.Push(cmd); }
  /// Hands an accepted e-stop to the RT loop past the command ring (several before one Poll() count as one).
  /// @rt worker
  void PushEstop(const core::OperatorCommand& cmd) noexcept { estop_.Write(cmd); }
  /// A valid heartbeat (or accepted command) arrived. @rt worker
  void NoteHeartbeat() noexcept { heartbeats_.fetch_add(1, std::memory_order_release); }
  /// @rt worker
  bool PopTelemetry(core::StateTelemetry* out) noexcept { return telemetry_.Pop(out); }
  /// @rt worker
  bool PopEvent(core::OperatorEvent* out) noexcept { return events_.Pop(out); }
  /// Samples the RT side could not queue (ring full). @rt worker
  std::uint64_t telemetry_drops() const noexcept { return telemetry_.drops(); }
  /// Events the RT side could not queue (ring full). @rt worker
  std::uint64_t event_drops() const noexcept { return events_.drops(); }

 private:
  // RT-owned.
  std::int64_t now_ns_ = 0;
  std::int64_t last_heartbeat_ns_ = kNever;
  hal::TelemetryRate telemetry_rate_;
  std::uint64_t heartbeats_seen_ = 0;
  bool estop_pending_ = false;
  // Shared (each single-producer / single-consumer).
  core::SpscRing<core::OperatorCommand, kCommandSlots> commands_;
  core::TripleBuffer<core::OperatorCommand> estop_;
  alignas(64) std::atomic<std::uint64_t> heartbeats_{0};
  core::SpscRing<core::StateTelemetry, kTelemetrySlots> telemetry_;
  core::SpscRing<core::OperatorEvent, kEventSlots> events_;
};

}  // namespace strider::hal::lcm
