# SPDX-License-Identifier: MIT
add_subdirectory(world)
strider_add_test(NAME sim_hal_test SRCS sim_hal_test.cpp LABELS unit DEPS strider::sim_hal strider::config)
