// SPDX-License-Identifier: MIT
// MpcSolver when the build has no Ipopt (STRIDER_WITH_IPOPT=OFF): every call reports Status::kUnavailable.
#include "control/mpc/mpc_solver.hpp"

namespace strider::mpc {

struct MpcSolver::Impl {
  MpcConfig cfg;
  MpcSolverStats stats;
};

MpcSolver::MpcSolver() : impl_(std::make_unique<Impl>()) {}
MpcSolver::~MpcSolver() = default;

core::Status MpcSolver::Init(const MpcConfig& config) {
  ValidateConfig(config);
  impl_->cfg = config;
  impl_->stats.last_status = core::Status::kUnavailable;
  return core::Status::kUnavailable;
}

core::Status MpcSolver::Solve(const MpcInput& /*input*/, core::MpcPlan* /*out*/) {
  ++impl_->stats.calls;
  return core::Status::kUnavailable;
}

void MpcSolver::Reset() noexcept {}
void MpcSolver::ForceTimeouts(int /*count*/) noexcept {}
const MpcSolverStats& MpcSolver::stats() const noexcept { return impl_->stats; }
const MpcConfig& MpcSolver::config() const noexcept { return impl_->cfg; }

}  // namespace strider::mpc
