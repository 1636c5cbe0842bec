# SPDX-License-Identifier: MIT
# Tests of control/safety.
strider_add_test(NAME safety_supervisor_test SRCS safety_supervisor_test.cpp LABELS unit DEPS strider::safety)
