# SPDX-License-Identifier: MIT
# Tests of control/wbc.

# QP solver: analytic and edge cases, the Ipopt cross-check (Ipopt is the reference only, never in control/wbc),
# and the allocation guard.
strider_add_test(NAME qp_solver_test SRCS qp_solver_test.cpp LABELS unit DEPS strider::wbc)
if(TARGET PkgConfig::IPOPT)
  strider_add_test(NAME qp_solver_ipopt_test SRCS qp_solver_ipopt_test.cpp ipopt_qp_reference.cpp LABELS unit
                   DEPS strider::wbc PkgConfig::IPOPT)
endif()
strider_add_test(NAME qp_solver_no_alloc_test SRCS qp_solver_no_alloc_test.cpp LABELS unit no_alloc
                 DEPS strider::wbc)
# Eigen's runtime malloc guard and live eigen_asserts on a locally instantiated size; deliberately not linked against
# strider::wbc (header-only use), so that no other object compiles Eigen with different settings.
strider_add_test(NAME qp_solver_eigen_guard_test SRCS qp_solver_eigen_guard_test.cpp LABELS unit no_alloc
                 DEPS strider::core)

# Swing-foot references (header only).
strider_add_test(NAME swing_trajectory_test SRCS swing_trajectory_test.cpp LABELS unit DEPS strider::core)

# Whole-body controller at DRACO3 configurations (loads the model file; the default parameters come from firmware).
if(TARGET strider::runtime)
  strider_add_test(NAME whole_body_controller_test SRCS whole_body_controller_test.cpp LABELS unit no_alloc
                   DEPS strider::wbc strider::loaders strider::runtime)
endif()

# The whole-body QP at its hardest captured campaign ticks (fixtures/README.md): cap, capped-iterate check, warm start.
strider_add_test(NAME wbc_qp_fixture_test SRCS wbc_qp_fixture_test.cpp LABELS unit DEPS strider::wbc)
