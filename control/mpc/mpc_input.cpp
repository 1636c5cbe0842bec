// SPDX-License-Identifier: MIT
// Validation of the measured SRBD state before it reaches the solver.
#include "control/mpc/mpc_input.hpp"

#include <cmath>

namespace strider::mpc {

core::Status ValidateState(const SrbdState& s) noexcept {
  bool ok = std::isfinite(s.t) && s.r.allFinite() && s.quat_WB.allFinite() && s.rd.allFinite() && s.w_W.allFinite();
  for (int i = 0; i < core::kNumFeet; ++i)
    ok = ok && s.p_foot[static_cast<std::size_t>(i)].allFinite() && s.pd_foot[static_cast<std::size_t>(i)].allFinite();
  if (!ok) return core::Status::kInvalidInput;
  if (std::abs(s.quat_WB.norm() - 1.0) > 0.1) return core::Status::kInvalidInput;
  return core::Status::kOk;
}

}  // namespace strider::mpc
