# SPDX-License-Identifier: MIT
add_subdirectory(config)
strider_add_test(NAME scenario_test SRCS scenario_test.cpp LABELS unit DEPS strider::scenario)
add_subdirectory(fw)  # [can] (issue 7): strider-fw against strider-busim
add_subdirectory(rt)  # [rt] (issue 6): RT loop, hand-off, allocation, callgrind and jitter tests
strider_add_test(NAME params_test SRCS params_test.cpp LABELS unit DEPS strider::runtime)
