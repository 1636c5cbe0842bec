# SPDX-License-Identifier: MIT
# Tests of sim_hal/world.
strider_add_test(NAME distance_test SRCS distance_test.cpp LABELS unit DEPS strider::sim_world)
