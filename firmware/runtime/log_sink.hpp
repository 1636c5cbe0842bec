// SPDX-License-Identifier: MIT
// Log path: the RT loop pushes fixed-size records (log_record.hpp) into fixed SPSC rings (never waits, counts
// drops); the consumer (the LogWorker thread in real time, or a synchronous Drain() in lockstep, which stands in for
// it) hands them to the FlightRecorder, which does all the I/O: blocks, segment files, rotation, the disk budget,
// the free-space guard and the full-rate windows around faults (flight_recorder.hpp).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "control/core/spsc_ring.hpp"
#include "firmware/runtime/flight_recorder.hpp"
#include "firmware/runtime/log_record.hpp"

namespace strider::firmware {

class LogSink {
 public:
  static constexpr std::size_t kCapacity = 4096;         ///< ticks (4 s at 1 kHz)
  static constexpr std::size_t kEventCapacity = 1024;
  static constexpr std::size_t kPlanCapacity = 64;
  static constexpr std::size_t kOperatorCapacity = 256;

  LogSink();  ///< the rings (~7 MB) are allocated here, on the heap
  ~LogSink();
  LogSink(const LogSink&) = delete;
  LogSink& operator=(const LogSink&) = delete;

  /// Creates the run directory and the first segment. @throws core::ConfigError. @rt init-only
  void Open(const LogOptions& options);
  /// Producer side (the RT loop's thread). @rt safe
  bool Push(const LogRecord& r) noexcept { return rings_->ticks.Push(r); }
  bool PushEvent(const EventRecord& e) noexcept { return rings_->events.Push(e); }
  bool PushPlan(const PlanRecord& p) noexcept { return rings_->plans.Push(p); }
  /// Reserved for [ops]: the thread that judges operator commands (one producer) logs each with its verdict.
  /// @rt safe
  bool PushOperator(const OperatorRecord& o) noexcept { return rings_->ops.Push(o); }
  /// Consumer side: hands every queued record to the writer. Returns how many ticks.
  std::size_t Drain();
  /// Starts a LogWorker thread draining every `period_ms` (real-time mode).
  void StartWorker(int period_ms = 10);
  /// Stops the worker (drains the rest), writes the end blocks (`end_text`) and closes the files.
  void Stop(const std::string& end_text = "closed");
  /// Records refused by a full ring (all rings).
  std::uint64_t drops() const noexcept {
    return rings_->ticks.drops() + rings_->events.drops() + rings_->plans.drops() + rings_->ops.drops();
  }
  std::uint64_t written() const noexcept { return written_; }
  bool open() const noexcept { return opened_; }
  /// The writer's counters (complete after Stop()).
  const LogCounters& counters() const noexcept { return recorder_.counters(); }
  const std::string& run_dir() const noexcept { return recorder_.run_dir(); }

 private:
  struct Rings {
    core::SpscRing<LogRecord, kCapacity> ticks;
    core::SpscRing<EventRecord, kEventCapacity> events;
    core::SpscRing<PlanRecord, kPlanCapacity> plans;
    core::SpscRing<OperatorRecord, kOperatorCapacity> ops;
  };
  std::unique_ptr<Rings> rings_;
  FlightRecorder recorder_;
  bool opened_ = false;
  std::uint64_t written_ = 0;
  std::thread worker_;
  std::atomic<bool> run_{false};
  LogRecord scratch_;
  PlanRecord plan_scratch_;
};

}  // namespace strider::firmware
