// SPDX-License-Identifier: MIT
// The whole-body controller's QP solver size, instantiated once (qp_solver.hpp holds the template).
#include "control/wbc/qp_solver.hpp"

namespace strider::wbc {

template class QpSolver<64, 24, 128>;

}  // namespace strider::wbc
