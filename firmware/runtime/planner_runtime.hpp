// SPDX-License-Identifier: MIT
// The footstep planner as a program runs it, behind the controller's locomotion::PlannerClient interface: never
// inside the RT tick's own time.
// Threaded (real time): a planner thread takes the newest request through a wait-free triple buffer and publishes
// its reply through another; the RT tick only copies (a few kB).
// Lockstep (simulation, bus-paced firmware): solved in the loop's thread when the modelled planner thread is free,
// visible L(work) later (locomotion::PlannerLatencyModel), so the trajectory does not depend on the machine.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <optional>
#include <thread>
#include <vector>

#include "control/core/triple_buffer.hpp"
#include "firmware/runtime/modelled_thread.hpp"
#include "firmware/runtime/thread_cpu_clock.hpp"
#include "control/locomotion/planner_client.hpp"

namespace strider::firmware {

using PlannerSolver = footstep::FootstepOptimiser<core::kMaxContacts, core::kMaxObstacles>;

/// One lockstep planner solve (strider-sim writes them to planner_solves.csv).
struct LockstepPlanRecord {
  double t_request = 0.0, t_start = 0.0;  ///< request time, modelled start [s]
  double wall_us = 0.0, modelled_us = 0.0;
  int iterations = 0, inner_iterations = 0;
  bool safe = true;
};

/// A planner request kept by the lockstep client's hardest-requests capture, with what its solve did.
struct CapturedPlannerRequest {
  locomotion::PlannerRequest request{};
  double wall_us = 0.0, modelled_us = 0.0;
  int iterations = 0, inner_iterations = 0;
  bool safe = true;
};

/// Lockstep stand-in for the planner thread (deterministic, no kinder than it). The solve runs in the caller's
/// thread: lockstep only.
class LockstepPlannerClient final : public locomotion::PlannerClient {
 public:
  LockstepPlannerClient(PlannerSolver& solver, const locomotion::PlannerLatencyModel& latency,
                        std::size_t record_capacity = 16384)
      : solver_(solver), latency_(latency) {
    records_.reserve(record_capacity);
  }
  void Submit(const locomotion::PlannerRequest& request) noexcept override;
  const locomotion::PlannerReply& Latest(double t) noexcept override;
  bool solves_inline() const noexcept override { return true; }
  double TakeInlineUs() noexcept override { return inline_.TakeWallUs(); }
  double TakeInlineCpuUs() noexcept override { return inline_.TakeCpuUs(); }
  locomotion::PlannerCounts counts() const noexcept override {
    locomotion::PlannerCounts c = counts_;
    c.superseded = thread_.superseded();
    return c;
  }
  /// The first `capacity` solves (reserved at construction).
  const std::vector<LockstepPlanRecord>& records() const noexcept { return records_; }
  static constexpr int kCaptured = 8;
  /// The kCaptured requests of the run with the longest modelled latency (ties: the earlier kept), unordered;
  /// fixed storage, a new one replaces the smallest (no allocation). strider-sim --dump-planner-requests.
  const std::array<CapturedPlannerRequest, kCaptured>& captured() const noexcept { return captured_; }
  int num_captured() const noexcept { return num_captured_; }

 private:
  void StartIfFree(double t) noexcept;

  PlannerSolver& solver_;
  locomotion::PlannerLatencyModel latency_;
  ModelledSolverThread<locomotion::PlannerRequest, locomotion::PlannerReply> thread_;
  InlineSolveTime inline_;
  locomotion::PlannerCounts counts_{};
  std::vector<LockstepPlanRecord> records_;
  std::array<CapturedPlannerRequest, kCaptured> captured_{};
  int num_captured_ = 0;
};

/// Real time: the planner's own thread (started by the constructor, default scheduling: below the RT loop).
class ThreadedPlannerClient final : public locomotion::PlannerClient {
 public:
  explicit ThreadedPlannerClient(PlannerSolver& solver);
  ~ThreadedPlannerClient() override;
  ThreadedPlannerClient(const ThreadedPlannerClient&) = delete;
  ThreadedPlannerClient& operator=(const ThreadedPlannerClient&) = delete;
  /// Wait-free: the newest request replaces an unread one. @rt safe
  void Submit(const locomotion::PlannerRequest& request) noexcept override;
  /// Wait-free. @rt safe
  const locomotion::PlannerReply& Latest(double t) noexcept override;
  bool solves_inline() const noexcept override { return false; }
  locomotion::PlannerCounts counts() const noexcept override;
  /// Stops and joins the thread (idempotent). @rt init-only
  void Stop();

 private:
  void Run();

  PlannerSolver& solver_;
  core::TripleBuffer<locomotion::PlannerRequest> requests_;
  core::TripleBuffer<locomotion::PlannerReply> replies_;
  std::atomic<std::uint64_t> submitted_{0}, solves_{0};
  std::uint64_t submitted_rt_ = 0;  ///< RT side's count (submitted_ mirrors it for the thread)
  std::atomic<bool> running_{true};
  std::thread thread_;
};

/// The planner and the client the controller talks to. @rt init-only
class PlannerRuntime {
 public:
  /// @throws core::ConfigError on an invalid planner configuration.
  void Init(const footstep::FootstepConfig& config, const locomotion::PlannerLatencyModel& latency, bool threaded);
  locomotion::PlannerClient& client() noexcept;
  void Stop();
  /// The lockstep client (nullptr when threaded).
  const LockstepPlannerClient* lockstep() const noexcept { return lockstep_ ? &*lockstep_ : nullptr; }

 private:
  PlannerSolver solver_;
  std::optional<LockstepPlannerClient> lockstep_;
  std::optional<ThreadedPlannerClient> threaded_;
};

}  // namespace strider::firmware
