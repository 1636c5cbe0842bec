# SPDX-License-Identifier: MIT
add_subdirectory(config)
strider_add_test(NAME scenario_test SRCS scenario_test.cpp LABELS unit DEPS strider::scenario)
