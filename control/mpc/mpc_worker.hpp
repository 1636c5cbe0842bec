// SPDX-License-Identifier: MIT
// MPC worker: owns the solver on its own std::thread, takes the RT loop's state snapshots and contact plans through a
// wait-free triple buffer and publishes MpcPlan through another; or solves synchronously for lockstep simulation.
#pragma once

#include <atomic>
#include <cstdint>
#include <thread>

#include "control/core/messages/mpc_plan.hpp"
#include "control/core/status.hpp"
#include "control/core/triple_buffer.hpp"
#include "control/mpc/mpc_config.hpp"
#include "control/mpc/mpc_input.hpp"
#include "control/mpc/mpc_solver.hpp"

namespace strider::mpc {

struct MpcWorkerOptions {
  enum class Mode : std::uint8_t {
    kThreaded = 0,     ///< Start() spawns MpcWorker::Run; the RT loop Submit()s and UpdatePlan()s
    kSynchronous = 1,  ///< SolveSync() in the caller's thread (lockstep simulation)
  };
  Mode mode = Mode::kThreaded;
  double idle_poll_s = 0.0005;  ///< sleep of the worker while no new snapshot is there [s]
  double min_period_s = 0.0;    ///< minimum time between solve starts (0: back to back) [s]
};

/// Counters of the worker, readable from any thread.
struct MpcWorkerStats {
  std::uint64_t solves = 0;          ///< Solve() calls
  std::uint64_t published = 0;       ///< plans published (fresh or fallback)
  std::uint64_t failures = 0;        ///< failed or late solves (fallback plan published)
  std::uint64_t optimal = 0;         ///< published plans whose solve ended optimal (core::MpcOutcome)
  std::uint64_t acceptable = 0;      ///< ... acceptable
  std::uint64_t capped = 0;          ///< ... capped (iteration cap or budget, usable iterate)
  std::uint64_t invalid_inputs = 0;  ///< snapshots rejected before Ipopt
  std::uint64_t cold_starts = 0;
  std::uint64_t exceptions = 0;  ///< exceptions caught at the thread boundary (none expected)
};

class MpcWorker {
 public:
  MpcWorker() = default;
  ~MpcWorker();
  MpcWorker(const MpcWorker&) = delete;
  MpcWorker& operator=(const MpcWorker&) = delete;

  /// Initialises the solver (ConfigError on a bad config). @rt init-only
  core::Status Init(const MpcConfig& config, const MpcWorkerOptions& options);
  /// Threaded mode: spawns the worker thread (its priority is the firmware's business: thread()). @rt init-only
  core::Status Start();
  /// Stops and joins the worker thread (idempotent). @rt init-only
  void Stop();

  /// RT loop: hands the newest snapshot to the worker; an unread older one is replaced. Wait-free. @rt safe
  void Submit(const MpcInput& input) noexcept { input_.Write(input); }
  /// RT loop: takes the newest published plan; true when it is new. Wait-free. @rt safe
  bool UpdatePlan() noexcept { return plans_.Update(); }
  /// RT loop: the current plan (seq 0 until the first one). Valid until the next UpdatePlan(). @rt safe
  const core::MpcPlan& plan() const noexcept { return plans_.read(); }

  /// Synchronous mode: solves `input` in the caller's thread and publishes the result exactly as the worker
  /// thread would (so UpdatePlan()/plan() work in both modes); a published plan is also copied to *out (nullable),
  /// which is untouched when nothing was published (bad input). @rt worker
  core::Status SolveSync(const MpcInput& input, core::MpcPlan* out);

  /// Counters (atomics: any thread). @rt safe
  MpcWorkerStats stats() const noexcept;
  /// The solver (statistics, fault injection). Only from the thread that solves. @rt worker
  MpcSolver& solver() noexcept { return solver_; }
  /// The worker thread, e.g. for the firmware to set its priority and affinity. @rt init-only
  std::thread& thread() noexcept { return thread_; }

 private:
  /// MpcWorker::Run: the worker thread's loop.
  void Run();
  core::Status SolveAndPublish(const MpcInput& input, core::MpcPlan* copy);

  MpcWorkerOptions options_;
  MpcSolver solver_;
  core::TripleBuffer<MpcInput> input_;
  core::TripleBuffer<core::MpcPlan> plans_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  bool initialised_ = false;
  std::atomic<std::uint64_t> solves_{0}, published_{0}, failures_{0}, invalid_{0}, cold_{0}, exceptions_{0};
  std::atomic<std::uint64_t> optimal_{0}, acceptable_{0}, capped_{0};
};

}  // namespace strider::mpc
