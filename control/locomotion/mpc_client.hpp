// SPDX-License-Identifier: MIT
// How the walking controller reaches the MPC: it submits a state snapshot at node instants and reads the newest plan
// every tick. The program decides where the solve runs (firmware/runtime/mpc_runtime.hpp: in a worker thread, or
// synchronously in lockstep simulation); the controller cannot tell.
#pragma once

#include <cstdint>

#include "control/core/messages/mpc_plan.hpp"
#include "control/mpc/mpc_input.hpp"

namespace strider::locomotion {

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
};

}  // namespace strider::locomotion
