// SPDX-License-Identifier: MIT
// How the walking controller reaches the MPC: it submits a state snapshot at node instants and reads the newest plan
// every tick. The program decides where the solve runs (firmware/runtime/mpc_runtime.hpp: in a worker thread, or
// synchronously in lockstep simulation); the controller cannot tell.
#pragma once

#include <cstdint>

#include "control/core/messages/mpc_plan.hpp"
#include "control/mpc/mpc_input.hpp"

namespace strider::locomotion {

/// How the completed solves ended, and (lockstep) how many took longer on the wall clock than the latency model.
struct MpcOutcomeCounts {
  std::uint64_t optimal = 0, acceptable = 0, capped = 0, failed = 0;
  std::uint64_t latency_exceeded = 0;  ///< lockstep: measured solve time > modelled latency L(work)
  std::uint64_t deferred = 0;          ///< lockstep: snapshots that waited for the previous solve to end
  std::uint64_t superseded = 0;        ///< lockstep: waiting snapshots replaced by a newer one (never solved)
};

/// Lockstep simulation's model of the MPC thread's solve time: a plan becomes visible L(work) after its solve starts,
/// L = fixed + per_iteration * iterations + per_factorization * (KKT factorizations beyond one per iteration, i.e.
/// inertia corrections). It depends on the solve's deterministic work only, so lockstep stays reproducible; it is
/// calibrated so that the measured wall-clock solve time stays below it for >= 99 % of the solves of the obstacle
/// campaign and the push map on the reference machine (README, "Honest time"), and the runs count the solves that
/// exceeded it (summary.json mpc.latency_exceeded).
struct MpcLatencyModel {
  // Calibrated 2026-12-23 (tools/calibrate_latency.py on 16 obstacle runs, seed 1, one process on the shared 2-core
  // VM under a parallel build): warm solves cost ~0.7 ms per iteration at the median over a ~1.5 ms base, and their
  // p99 sits ~4-5 ms above the median (preemption); 8 + 0.9/iteration covers the 1-iteration p99 (5.9 ms) and max
  // of all 15-iteration solves (15.7 ms); inertia corrections (extra factorizations) add a full KKT solve each.
  double fixed_ms = 8.0;
  double per_iteration_ms = 0.9;
  double per_factorization_ms = 1.0;
  double Ms(const core::MpcSolveWork& w) const noexcept {
    const int extra = w.factorizations > w.iterations ? w.factorizations - w.iterations : 0;
    return fixed_ms + per_iteration_ms * w.iterations + per_factorization_ms * extra;
  }
};

/// The MPC as the controller sees it. Implementations: firmware/runtime/mpc_runtime.hpp, and test doubles.
class MpcClient {
 public:
  virtual ~MpcClient() = default;
  /// Hands a snapshot to the MPC. Never blocks the RT loop. @rt safe
  virtual void Submit(const mpc::MpcInput& input) noexcept = 0;
  /// Newest plan usable at time t (seq 0: none yet). @rt safe
  virtual const core::MpcPlan& Latest(double t) noexcept = 0;
  /// Counters for summary.json.
  virtual std::uint64_t solves() const noexcept = 0;
  virtual std::uint64_t failures() const noexcept = 0;
  virtual std::uint64_t deadline_misses() const noexcept = 0;
  /// Wall-clock time and Ipopt iterations of the most recent completed solve.
  virtual double last_solve_ms() const noexcept = 0;
  virtual int last_iterations() const noexcept = 0;
  /// Solves whose result has arrived so far (lockstep: run; threaded: plans received). A change since the last tick
  /// means last_solve_ms() and last_iterations() are new.
  virtual std::uint64_t completed() const noexcept { return solves(); }
  /// True when Submit() and Latest() run the solve in the caller's thread (lockstep simulation): that time stands in
  /// for the MPC thread and is not the RT tick's own.
  virtual bool solves_inline() const noexcept { return false; }
  /// Wall-clock time spent solving in the caller's thread since the last call [us] (0 unless solves_inline()).
  virtual double TakeInlineUs() noexcept { return 0.0; }
  /// The same as thread CPU time [us] (0 unless solves_inline()).
  virtual double TakeInlineCpuUs() noexcept { return 0.0; }
  /// Outcome counts of the completed solves (core::MpcOutcome), and the lockstep latency model's misses.
  virtual MpcOutcomeCounts outcomes() const noexcept { return {}; }
};

}  // namespace strider::locomotion
