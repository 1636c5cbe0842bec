// SPDX-License-Identifier: MIT
// Receding-horizon SRBD MPC solver: one Ipopt application reused for every solve, primal-dual warm start shifted by the
// elapsed time, failure handling (previous plan kept shifted, cold start after K failures) and bad-input rejection.
#pragma once

#include <cstdint>
#include <memory>

#include "control/core/messages/mpc_plan.hpp"
#include "control/core/status.hpp"
#include "control/mpc/mpc_config.hpp"
#include "control/mpc/mpc_input.hpp"

namespace strider::mpc {

/// Where the time of one Ipopt run went (wall clock) [ms].
struct MpcSolveTiming {
  double total_ms = 0.0;           ///< the Ipopt call, as seen by the caller
  double eval_ms = 0.0;            ///< our callbacks: objective, gradient, constraints, Jacobian, Hessian
  double symbolic_ms = 0.0;        ///< linear solver symbolic analysis (MUMPS job 1: ordering, once per solve)
  double factor_ms = 0.0;          ///< numeric factorisations (Ipopt 3.11 does not time MUMPS job 2: this is the
                                   ///< augmented-system total minus symbolic and backsolve)
  double backsolve_ms = 0.0;       ///< triangular solves (MUMPS job 3)
  double linear_total_ms = 0.0;    ///< Ipopt's augmented-system solver, all of the above plus its own bookkeeping
  int regularized_iterations = 0;  ///< iterations that needed an inertia correction (Hessian regularisation)
};

/// Counters and the last run's details. Owned by the solver thread.
struct MpcSolverStats {
  std::uint64_t calls = 0;           ///< Solve() calls
  std::uint64_t solver_calls = 0;    ///< Ipopt runs (bad input never reaches Ipopt)
  std::uint64_t successes = 0;       ///< fresh plans published
  std::uint64_t failures = 0;        ///< failed or late runs (previous plan kept)
  std::uint64_t late = 0;            ///< runs longer than late_after_s (included in failures)
  std::uint64_t cold_starts = 0;     ///< runs started cold
  std::uint64_t invalid_inputs = 0;  ///< inputs rejected before Ipopt
  // Outcomes of the Ipopt runs (optimal + acceptable + capped + failures == solver_calls).
  std::uint64_t optimal = 0;           ///< Solve_Succeeded
  std::uint64_t acceptable = 0;        ///< Solved_To_Acceptable_Level
  std::uint64_t capped = 0;            ///< stopped by the iteration cap or a budget, usable iterate published
  std::uint32_t consecutive_failures = 0;
  // Last Ipopt run.
  core::Status last_status = core::Status::kNotInitialised;
  core::MpcOutcome last_outcome = core::MpcOutcome::kNone;
  int last_ipopt_status = 0;  ///< Ipopt::ApplicationReturnStatus
  int last_iterations = 0;
  core::MpcSolveWork last_work;  ///< deterministic work counters of the last run
  bool last_warm = false;
  double last_constraint_violation = 0.0;  ///< unscaled max-norm of the dynamics defects at the returned point
  int last_free_variables = 0;             ///< variables left after Ipopt removes the fixed ones
  int last_kkt_dimension = 0;              ///< free variables + rows (all rows are equalities)
  MpcSolveTiming last_timing;
};

/// SRBD NMPC of paper Sec. IV-V. Init once, then Solve per snapshot on one thread.
class MpcSolver {
 public:
  MpcSolver();
  ~MpcSolver();
  MpcSolver(const MpcSolver&) = delete;
  MpcSolver& operator=(const MpcSolver&) = delete;

  /// Validates the config (throws core::ConfigError naming the field), sizes every array and initialises Ipopt.
  /// Returns kUnavailable when built without Ipopt, kSolverFailure when Ipopt cannot initialise. @rt init-only
  core::Status Init(const MpcConfig& config);

  /// Solves the OCP for the measured state and contact plan. Bad input (non-finite state, quaternion far from unit
  /// norm, invalid plan, no stance foot in the whole horizon, more than kSlotsPerFoot contacts of one foot inside the
  /// horizon) returns kInvalidInput / kInfeasible / kCapacityExceeded without calling Ipopt and leaves *out untouched. Otherwise *out receives a fresh plan (status kOk, or kIterationLimit when the
  /// iteration cap, the wall budget or the CPU limit stopped an iterate that meets the dynamics to
  /// acceptable_constr_viol_tol), or, when the run failed or was late (a warm solve over late_after_s), the previous
  /// plan shifted to the new t0 with the failure status (kTimeout, kSolverFailure, kInfeasible); the return value is
  /// out->status. Ipopt allocates internally on this thread. @rt worker
  core::Status Solve(const MpcInput& input, core::MpcPlan* out);

  /// Forgets the warm start and the previous plan (next solve is cold). @rt worker
  void Reset() noexcept;

  /// Fault injection (tests): the next `count` Ipopt runs are stopped after their first iteration, as a budget
  /// would stop them, and count as timeouts whatever that iterate is: the real failure path. @rt worker
  void ForceTimeouts(int count) noexcept;

  /// Counters and the last run's details (read from the solving thread). @rt worker
  const MpcSolverStats& stats() const noexcept;
  /// The validated configuration. @rt worker
  const MpcConfig& config() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace strider::mpc
