// SPDX-License-Identifier: MIT
// Log path: the RT loop pushes LogRecords into a fixed-size SPSC ring (never waits, counts drops); the consumer
// (LogWorker thread in real time, or a synchronous Drain() in lockstep) formats them into log.csv / timing.csv.
#pragma once

#include <atomic>
#include <cstdio>
#include <string>
#include <thread>

#include "control/core/spsc_ring.hpp"
#include "firmware/runtime/log_record.hpp"

namespace strider::firmware {

class LogSink {
 public:
  static constexpr std::size_t kCapacity = 8192;

  LogSink() = default;
  ~LogSink();
  LogSink(const LogSink&) = delete;
  LogSink& operator=(const LogSink&) = delete;

  /// Creates DIR/log.csv and DIR/timing.csv with their headers. @throws core::ConfigError. @rt init-only
  void Open(const std::string& dir);
  /// Producer side. @rt safe
  bool Push(const LogRecord& r) noexcept { return ring_.Push(r); }
  /// Consumer side: writes every queued record. Returns how many.
  std::size_t Drain();
  /// Starts a LogWorker thread draining every `period_ms` (real-time mode).
  void StartWorker(int period_ms = 10);
  /// Stops the worker (drains the rest) and flushes.
  void Stop();
  std::uint64_t drops() const noexcept { return ring_.drops(); }
  std::uint64_t written() const noexcept { return written_; }
  bool open() const noexcept { return log_ != nullptr; }

 private:
  void Write(const LogRecord& r);
  core::SpscRing<LogRecord, kCapacity> ring_;
  std::FILE* log_ = nullptr;
  std::FILE* timing_ = nullptr;
  std::uint64_t written_ = 0;
  std::thread worker_;
  std::atomic<bool> run_{false};
};

}  // namespace strider::firmware
