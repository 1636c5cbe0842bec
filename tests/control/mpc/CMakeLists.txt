# SPDX-License-Identifier: MIT
# Tests of control/mpc.
strider_add_test(NAME srbd_problem_test SRCS srbd_problem_test.cpp LABELS unit no_alloc DEPS strider::mpc)
strider_add_test(NAME contact_schedule_test SRCS contact_schedule_test.cpp LABELS unit DEPS strider::mpc)
strider_add_test(NAME plan_interpolation_test SRCS plan_interpolation_test.cpp LABELS unit no_alloc DEPS strider::mpc)
strider_add_test(NAME foot_trajectory_test SRCS foot_trajectory_test.cpp LABELS unit DEPS strider::mpc)
strider_add_test(NAME warm_start_test SRCS warm_start_test.cpp LABELS unit DEPS strider::mpc)
# The Ipopt-less stub, built from its sources whatever STRIDER_WITH_IPOPT says.
strider_add_test(NAME mpc_unavailable_test LABELS unit DEPS strider::core
  SRCS mpc_unavailable_test.cpp ${PROJECT_SOURCE_DIR}/control/mpc/mpc_unavailable.cpp
       ${PROJECT_SOURCE_DIR}/control/mpc/mpc_config.cpp)
if(STRIDER_WITH_IPOPT)
  # Tool (not a test): closed-loop solve-time / iteration distribution and time breakdown.
  strider_add_executable(NAME mpc_closed_loop_stats SRCS mpc_closed_loop_stats.cpp DEPS strider::mpc strider::test_support)
endif()
if(STRIDER_WITH_IPOPT)
  strider_add_test(NAME mpc_solver_test SRCS mpc_solver_test.cpp LABELS unit DEPS strider::mpc)
  strider_add_test(NAME mpc_worker_test SRCS mpc_worker_test.cpp LABELS unit DEPS strider::mpc)
  strider_add_test(NAME srbd_walk_sim_test SRCS srbd_walk_sim_test.cpp LABELS sim DEPS strider::mpc TIMEOUT 600)
endif()
