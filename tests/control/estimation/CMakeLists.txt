# SPDX-License-Identifier: MIT
strider_add_test(NAME state_estimator_test SRCS state_estimator_test.cpp LABELS unit DEPS strider::estimation)
