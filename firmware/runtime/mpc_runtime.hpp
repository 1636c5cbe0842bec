// SPDX-License-Identifier: MIT
// The MPC as a program runs it, behind the controller's locomotion::MpcClient interface (submit a state snapshot at
// node instants, read the newest plan every tick).
// Lockstep: solved synchronously at the snapshot, visible after a modelled latency (deterministic). Threaded: the
// MpcWorker thread solves while the loop runs (real time).
#pragma once

#include <cstdint>
#include <optional>

#include "control/core/messages/mpc_plan.hpp"
#include "control/mpc/mpc_input.hpp"
#include "control/mpc/mpc_solver.hpp"
#include "control/mpc/mpc_worker.hpp"
#include "control/locomotion/mpc_client.hpp"

namespace strider::firmware {

/// Synchronous solve at Submit(); the plan becomes visible `latency_s` later (modelled compute latency).
/// Submit() runs Ipopt in the caller's thread: lockstep simulation only.
class LockstepMpcClient final : public locomotion::MpcClient {
 public:
  LockstepMpcClient(mpc::MpcSolver& solver, double latency_s, double deadline_s)
      : solver_(solver), latency_s_(latency_s), deadline_s_(deadline_s) {}
  void Submit(const mpc::MpcInput& input) noexcept override;
  const core::MpcPlan& Latest(double t) noexcept override;
  std::uint64_t solves() const noexcept override { return solves_; }
  std::uint64_t failures() const noexcept override { return failures_; }
  std::uint64_t deadline_misses() const noexcept override { return misses_; }
  double last_solve_ms() const noexcept override { return last_ms_; }
  int last_iterations() const noexcept override { return last_iterations_; }

 private:
  mpc::MpcSolver& solver_;
  double latency_s_;
  double deadline_s_;
  core::MpcPlan current_{};
  core::MpcPlan pending_{};
  bool has_pending_ = false;
  double pending_visible_at_ = 0.0;
  std::uint64_t solves_ = 0, failures_ = 0, misses_ = 0;
  double last_ms_ = 0.0;
  int last_iterations_ = 0;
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
  void Init(mpc::MpcConfig config, double latency_s, bool threaded);
  /// The client for Controller::Init (valid after Init).
  locomotion::MpcClient& client() noexcept;
  mpc::MpcWorker& worker() noexcept { return worker_; }

 private:
  mpc::MpcWorker worker_;
  std::optional<LockstepMpcClient> lockstep_;
  std::optional<ThreadedMpcClient> threaded_;
};

}  // namespace strider::firmware
