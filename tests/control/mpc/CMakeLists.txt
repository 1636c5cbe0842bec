# SPDX-License-Identifier: MIT
# Tests of control/mpc.
strider_add_test(NAME srbd_problem_test SRCS srbd_problem_test.cpp LABELS unit DEPS strider::mpc)
