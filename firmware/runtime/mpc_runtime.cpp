// SPDX-License-Identifier: MIT
#include "firmware/runtime/mpc_runtime.hpp"

#include <exception>

#include "control/core/status.hpp"
#include "firmware/alloc_counter/alloc_counter.hpp"

namespace strider::firmware {

void LockstepMpcClient::Submit(const mpc::MpcInput& input) noexcept {
  if (!thread_.Submit(input, input.state.t)) ++counts_.deferred;
  StartIfFree(input.state.t);
}

void LockstepMpcClient::StartIfFree(double t) noexcept {
  const mpc::MpcInput* job = thread_.Take(t);
  if (job == nullptr) return;
  core::MpcPlan& out = thread_.pending();
  // The solver throws only on programming errors (config validated at init); keep the previous plan if it does.
  // The solve stands in for the MPC worker thread: its (Ipopt) allocations are not the RT loop's.
  const ScopedAllocPause pause;
  core::Status st = core::Status::kSolverFailure;
  inline_.Start();
  try {
    st = solver_.Solve(*job, &out);
  } catch (const std::exception&) {
    st = core::Status::kSolverFailure;
    out.seq = 0;
  }
  (void)inline_.Stop();
  ++solves_;
  last_ms_ = out.solve_ms;
  last_iterations_ = out.iterations;
  last_latency_ms_ = latency_.Ms(out.work);
  if (st != core::Status::kOk && st != core::Status::kIterationLimit) ++failures_;
  switch (out.outcome) {
    case core::MpcOutcome::kOptimal: ++counts_.optimal; break;
    case core::MpcOutcome::kAcceptable: ++counts_.acceptable; break;
    case core::MpcOutcome::kCapped: ++counts_.capped; break;
    case core::MpcOutcome::kFailed: ++counts_.failed; break;
    case core::MpcOutcome::kNone: break;
  }
  // The first solve is the cold initialisation during the stand phase: no footstep depends on it yet.
  if (solves_ > 1 && out.solve_ms > deadline_s_ * 1e3) ++misses_;
  if (solves_ > 1 && out.solve_ms > last_latency_ms_) ++counts_.latency_exceeded;
  if (records_.size() < records_.capacity())
    records_.push_back({job->state.t, t, out.solve_ms, last_latency_ms_, out.work, out.outcome});
  thread_.Started(t, last_latency_ms_ * 1e-3, out.seq != 0);  // a rejected input publishes nothing
}

const core::MpcPlan& LockstepMpcClient::Latest(double t) noexcept {
  const core::MpcPlan& plan = thread_.Latest(t);
  StartIfFree(t);  // a snapshot that waited for the previous solve
  return plan;
}

locomotion::MpcOutcomeCounts ThreadedMpcClient::outcomes() const noexcept {
  const mpc::MpcWorkerStats s = worker_.stats();
  locomotion::MpcOutcomeCounts c;
  c.optimal = s.optimal;
  c.acceptable = s.acceptable;
  c.capped = s.capped;
  c.failed = s.failures;
  return c;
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

void MpcRuntime::Init(mpc::MpcConfig config, const locomotion::MpcLatencyModel& latency, bool threaded) {
  if (!threaded) mpc::DisableWallClockBudgets(&config.solver);
  mpc::MpcWorkerOptions wo;
  wo.mode = threaded ? mpc::MpcWorkerOptions::Mode::kThreaded : mpc::MpcWorkerOptions::Mode::kSynchronous;
  const core::Status ms = worker_.Init(config, wo);
  if (ms != core::Status::kOk) throw core::ConfigError(std::string("mpc: solver init failed: ") + core::ToString(ms));
  if (threaded)
    threaded_.emplace(worker_, config.dt);
  else
    lockstep_.emplace(worker_.solver(), latency, config.dt);
}

locomotion::MpcClient& MpcRuntime::client() noexcept {
  if (threaded_) return *threaded_;
  return *lockstep_;
}

}  // namespace strider::firmware
