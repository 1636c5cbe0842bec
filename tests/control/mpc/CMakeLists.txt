# SPDX-License-Identifier: MIT
# Tests of control/mpc.
strider_add_test(NAME srbd_problem_test SRCS srbd_problem_test.cpp LABELS unit DEPS strider::mpc)
if(STRIDER_WITH_IPOPT)
  # Tool (not a test): closed-loop solve-time / iteration distribution and time breakdown.
  strider_add_executable(NAME mpc_closed_loop_stats SRCS mpc_closed_loop_stats.cpp DEPS strider::mpc strider::test_support)
endif()
