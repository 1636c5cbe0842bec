// SPDX-License-Identifier: MIT
// The QP solver at a WBC-class size (WbcQpSolver), instantiated once (qp_solver_impl.hpp holds the definitions).
#include "control/wbc/qp_solver_impl.hpp"

namespace strider::wbc {

template class QpSolver<64, 24, 128>;

}  // namespace strider::wbc
