// SPDX-License-Identifier: MIT
// The operator link's comms thread (non-RT): the only code that calls LCM on the robot. Receives commands and
// obstacles, verifies them (hal/lcm/protocol), hands the accepted ones to the RT loop through LinkMailbox and
// LcmObstacleSource, publishes the RT loop's telemetry and events with the link's statistics, and optionally
// writes every message it receives or publishes to an LCM log (lcm-logplayer reads it).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "control/core/messages/operator.hpp"
#include "hal/lcm/lcm_obstacle_source.hpp"
#include "hal/lcm/link_mailbox.hpp"
#include "hal/lcm/protocol.hpp"

namespace lcm {
class LCM;
class LogFile;
class ReceiveBuffer;
class Subscription;
}  // namespace lcm

namespace strider::hal::lcm {

struct CommsConfig {
  std::string url = kDefaultUrl;  ///< LCM provider URL (--lcm-url)
  std::string key_file;           ///< per-robot key (LoadKeyFile); empty: no key, every command is rejected
  OperatorLimits limits;
  std::string log_file;           ///< LCM log of every message in and out (--lcm-log); empty: none
  int spin_timeout_ms = 2;        ///< longest wait for a message before the rings are drained [ms]
  double reject_events_per_s = 20.0;  ///< reject events published at most this often (all are counted)
};

/// Counters since start (a snapshot).
struct LinkStats {
  std::uint64_t commands_accepted = 0;
  std::uint64_t obstacles_accepted = 0;
  std::uint64_t heartbeats = 0;
  std::array<std::uint64_t, static_cast<std::size_t>(core::RejectReason::kCount)> commands_rejected{};
  std::array<std::uint64_t, static_cast<std::size_t>(core::RejectReason::kCount)> obstacles_rejected{};
  std::uint64_t telemetry_published = 0;
  std::uint64_t events_published = 0;
  std::uint64_t telemetry_drops = 0;  ///< RT side: ring full
  std::uint64_t event_drops = 0;      ///< RT side: ring full
  std::uint64_t log_errors = 0;       ///< LCM log writes that failed
  /// Commands and obstacle messages rejected, all reasons. @rt worker
  std::uint64_t rejected_total() const noexcept;
};

class LcmComms {
 public:
  /// Opens the LCM handle (or uses `shared`, e.g. one memq:// handle for an in-process test) and the key and log
  /// files. @throws core::ConfigError naming --lcm-url, the key file or the log file. @rt init-only
  LcmComms(const CommsConfig& config, LinkMailbox& link, LcmObstacleSource* obstacles, ::lcm::LCM* shared = nullptr);
  ~LcmComms();
  LcmComms(const LcmComms&) = delete;
  LcmComms& operator=(const LcmComms&) = delete;

  /// Starts the comms thread (SCHED_OTHER), which calls SpinOnce() until Stop(). @rt init-only
  void Start();
  /// Stops and joins it (idempotent). @rt init-only
  void Stop();
  /// One iteration: handles incoming messages (waits at most timeout_ms for the first), then publishes what the
  /// RT loop queued. Called by the thread; tests may call it instead of Start(). @rt worker
  void SpinOnce(int timeout_ms);

  /// @rt worker
  LinkStats stats() const noexcept;
  /// Whether a key file was loaded (else every command is rejected with kNoKey). @rt worker
  bool has_key() const noexcept { return verifier_.has_key(); }
  /// Random id of this start of the link, in every telemetry_t and event_t. @rt worker
  std::uint64_t boot_id() const noexcept { return boot_id_; }

 private:
  void OnCommand(const ::lcm::ReceiveBuffer* rb, const std::string& channel);
  void OnObstacles(const ::lcm::ReceiveBuffer* rb, const std::string& channel);
  void Reject(bool command, core::RejectReason reason, const std::uint8_t* data, std::size_t n);
  void Accepted(const core::OperatorCommand& cmd);
  void Publish(const char* channel, const void* data, int n);
  template <typename Msg>
  void EncodeAndPublish(const char* channel, const Msg& m, std::atomic<std::uint64_t>* published);
  void PublishTelemetry(const core::StateTelemetry& s);
  void PublishEvent(const core::OperatorEvent& e);
  void Log(const std::string& channel, const void* data, int n);
  double LinkTime() const noexcept;

  CommsConfig cfg_;
  LinkMailbox& link_;
  LcmObstacleSource* obstacles_;
  std::unique_ptr<::lcm::LCM> own_;
  ::lcm::LCM* lcm_ = nullptr;
  std::unique_ptr<::lcm::LogFile> log_;
  ::lcm::Subscription* command_sub_ = nullptr;
  ::lcm::Subscription* obstacle_sub_ = nullptr;
  MessageVerifier verifier_;
  std::uint64_t boot_id_ = 0;
  std::int64_t start_mono_ns_ = 0;
  std::int64_t telemetry_seq_ = 0, event_seq_ = 0;
  double reject_budget_ = 0.0;
  std::int64_t reject_budget_ns_ = 0;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  // Counters (written by the comms thread, read by anyone).
  std::atomic<std::uint64_t> commands_accepted_{0}, obstacles_accepted_{0}, heartbeats_{0};
  std::array<std::atomic<std::uint64_t>, static_cast<std::size_t>(core::RejectReason::kCount)> commands_rejected_{};
  std::array<std::atomic<std::uint64_t>, static_cast<std::size_t>(core::RejectReason::kCount)> obstacles_rejected_{};
  std::atomic<std::uint64_t> telemetry_published_{0}, events_published_{0}, log_errors_{0};
};

}  // namespace strider::hal::lcm
