// SPDX-License-Identifier: MIT
#include "firmware/runtime/mpc_runtime.hpp"

#include <exception>

#include "control/core/status.hpp"
#include "firmware/alloc_counter/alloc_counter.hpp"

namespace strider::firmware {

void LockstepMpcClient::Submit(const mpc::MpcInput& input) noexcept {
  // The solver throws only on programming errors (config validated at init); keep the previous plan if it does.
  // The solve stands in for the MPC worker thread: its (Ipopt) allocations are not the RT loop's.
  const ScopedAllocPause pause;
  core::Status st = core::Status::kSolverFailure;
  try {
    st = solver_.Solve(input, &pending_);
  } catch (const std::exception&) {
    st = core::Status::kSolverFailure;
  }
  ++solves_;
  last_ms_ = pending_.solve_ms;
  last_iterations_ = pending_.iterations;
  if (st != core::Status::kOk && st != core::Status::kIterationLimit) ++failures_;
  // The first solve is the cold initialisation during the stand phase: no footstep depends on it yet.
  if (solves_ > 1 && pending_.solve_ms > deadline_s_ * 1e3) ++misses_;
  if (pending_.seq == 0) return;  // rejected input: nothing to publish
  has_pending_ = true;
  pending_visible_at_ = input.state.t + latency_s_;
}

const core::MpcPlan& LockstepMpcClient::Latest(double t) noexcept {
  if (has_pending_ && t + 1e-9 >= pending_visible_at_) {
    current_ = pending_;
    has_pending_ = false;
  }
  return current_;
}

const core::MpcPlan& ThreadedMpcClient::Latest(double) noexcept {
  if (worker_.UpdatePlan()) {
    const core::MpcPlan& p = worker_.plan();
    last_ms_ = p.solve_ms;
    last_iterations_ = p.iterations;
    // The first solve is the cold initialisation during the stand phase: no footstep depends on it yet.
    if (++received_ > 1 && p.solve_ms > deadline_s_ * 1e3) ++misses_;
  }
  return worker_.plan();
}

void MpcRuntime::Init(mpc::MpcConfig config, double latency_s, bool threaded) {
  if (!threaded) mpc::DisableWallClockBudgets(&config.solver);
  mpc::MpcWorkerOptions wo;
  wo.mode = threaded ? mpc::MpcWorkerOptions::Mode::kThreaded : mpc::MpcWorkerOptions::Mode::kSynchronous;
  const core::Status ms = worker_.Init(config, wo);
  if (ms != core::Status::kOk) throw core::ConfigError(std::string("mpc: solver init failed: ") + core::ToString(ms));
  if (threaded)
    threaded_.emplace(worker_, config.dt);
  else
    lockstep_.emplace(worker_.solver(), latency_s, config.dt);
}

locomotion::MpcClient& MpcRuntime::client() noexcept {
  if (threaded_) return *threaded_;
  return *lockstep_;
}

}  // namespace strider::firmware
