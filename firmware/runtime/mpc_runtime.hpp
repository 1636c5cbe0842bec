// SPDX-License-Identifier: MIT
// The MPC as a program runs it, behind the controller's locomotion::MpcClient interface (submit a state snapshot at
// node instants, read the newest plan every tick).
// Lockstep: solved in the loop's thread when the modelled MPC thread is free, visible after a latency modelled from
// the solve's work (deterministic). Threaded: the MpcWorker thread solves while the loop runs (real time).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "control/core/messages/mpc_plan.hpp"
#include "control/mpc/mpc_input.hpp"
#include "control/mpc/mpc_solver.hpp"
#include "control/mpc/mpc_worker.hpp"
#include "control/locomotion/mpc_client.hpp"
#include "firmware/runtime/modelled_thread.hpp"
#include "firmware/runtime/thread_cpu_clock.hpp"

namespace strider::firmware {

/// One lockstep solve, for calibrating the latency model (strider-sim writes them to mpc_solves.csv).
struct LockstepSolveRecord {
  double t_snapshot = 0.0, t_start = 0.0;  ///< snapshot time, modelled start [s]
  double wall_ms = 0.0, modelled_ms = 0.0;
  core::MpcSolveWork work;
  core::MpcOutcome outcome = core::MpcOutcome::kNone;
};

/// Lockstep stand-in for the MPC thread, deterministic and no kinder than it: a snapshot is solved when the "thread"
/// is free (at Submit, or at the first tick after the previous solve's modelled end; a newer snapshot replaces one
/// still waiting, as the worker takes the newest), and its plan becomes visible L(work) after that start
/// (MpcLatencyModel). The solve itself runs in the caller's thread: lockstep simulation only.
class LockstepMpcClient final : public locomotion::MpcClient {
 public:
  LockstepMpcClient(mpc::MpcSolver& solver, const locomotion::MpcLatencyModel& latency, double deadline_s,
                    std::size_t record_capacity = 8192)
      : solver_(solver), latency_(latency), deadline_s_(deadline_s) {
    records_.reserve(record_capacity);
  }
  void Submit(const mpc::MpcInput& input) noexcept override;
  const core::MpcPlan& Latest(double t) noexcept override;
  std::uint64_t solves() const noexcept override { return solves_; }
  std::uint64_t failures() const noexcept override { return failures_; }
  std::uint64_t deadline_misses() const noexcept override { return misses_; }
  double last_solve_ms() const noexcept override { return last_ms_; }
  int last_iterations() const noexcept override { return last_iterations_; }
  bool solves_inline() const noexcept override { return true; }
  double TakeInlineUs() noexcept override { return inline_.TakeWallUs(); }
  double TakeInlineCpuUs() noexcept override { return inline_.TakeCpuUs(); }
  locomotion::MpcOutcomeCounts outcomes() const noexcept override {
    locomotion::MpcOutcomeCounts c = counts_;
    c.superseded = thread_.superseded();
    return c;
  }
  /// Modelled latency of the most recent solve [ms].
  double last_latency_ms() const noexcept { return last_latency_ms_; }
  /// The first `capacity` solves (reserved at construction; none recorded beyond it).
  const std::vector<LockstepSolveRecord>& records() const noexcept { return records_; }

 private:
  void StartIfFree(double t) noexcept;

  mpc::MpcSolver& solver_;
  locomotion::MpcLatencyModel latency_;
  double deadline_s_;
  ModelledSolverThread<mpc::MpcInput, core::MpcPlan> thread_;
  std::uint64_t solves_ = 0, failures_ = 0, misses_ = 0;
  locomotion::MpcOutcomeCounts counts_{};
  double last_ms_ = 0.0, last_latency_ms_ = 0.0;
  InlineSolveTime inline_;
  int last_iterations_ = 0;
  std::vector<LockstepSolveRecord> records_;
};

/// Real time: the MpcWorker thread solves the newest snapshot; the RT loop only exchanges POD through triple buffers.
class ThreadedMpcClient final : public locomotion::MpcClient {
 public:
  ThreadedMpcClient(mpc::MpcWorker& worker, double deadline_s) : worker_(worker), deadline_s_(deadline_s) {}
  void Submit(const mpc::MpcInput& input) noexcept override { worker_.Submit(input); }
  const core::MpcPlan& Latest(double t) noexcept override;
  std::uint64_t solves() const noexcept override { return worker_.stats().solves; }
  std::uint64_t failures() const noexcept override { return worker_.stats().failures; }
  std::uint64_t deadline_misses() const noexcept override { return misses_; }
  double last_solve_ms() const noexcept override { return last_ms_; }
  int last_iterations() const noexcept override { return last_iterations_; }
  std::uint64_t completed() const noexcept override { return received_; }
  locomotion::MpcOutcomeCounts outcomes() const noexcept override;

 private:
  mpc::MpcWorker& worker_;
  double deadline_s_;
  std::uint64_t misses_ = 0;
  std::uint64_t received_ = 0;
  double last_ms_ = 0.0;
  int last_iterations_ = 0;
};

/// The MPC as a program runs it: the worker and the client the RT loop talks to.
/// Threaded (real time): the worker thread with its wall-clock budgets, started later by worker().Start().
/// Not threaded (lockstep sim, bus-paced firmware): solved in the loop's thread at its node instants and bounded by
/// the iteration caps only (DisableWallClockBudgets), so the trajectory does not depend on the machine's speed or
/// load; deadline_misses still counts solves whose wall time exceeded the node time.
class MpcRuntime {
 public:
  /// ConfigError when the solver cannot be initialised. @rt init-only
  void Init(mpc::MpcConfig config, const locomotion::MpcLatencyModel& latency, bool threaded);
  /// The client for Controller::Init (valid after Init).
  locomotion::MpcClient& client() noexcept;
  mpc::MpcWorker& worker() noexcept { return worker_; }
  /// The lockstep client (nullptr when threaded).
  const LockstepMpcClient* lockstep() const noexcept { return lockstep_ ? &*lockstep_ : nullptr; }

 private:
  mpc::MpcWorker worker_;
  std::optional<LockstepMpcClient> lockstep_;
  std::optional<ThreadedMpcClient> threaded_;
};

}  // namespace strider::firmware
