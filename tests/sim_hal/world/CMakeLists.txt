# SPDX-License-Identifier: MIT
# Tests of sim_hal/world.
strider_add_test(NAME distance_test SRCS distance_test.cpp LABELS unit DEPS strider::sim_world)
strider_add_test(NAME world_test SRCS world_test.cpp LABELS unit DEPS strider::sim_world strider::loaders)
strider_add_test(NAME stand_sim_test SRCS stand_sim_test.cpp LABELS sim DEPS strider::sim_world strider::loaders
                 TIMEOUT 120)
