# SPDX-License-Identifier: MIT
add_subdirectory(world)
strider_add_test(NAME sim_hal_test SRCS sim_hal_test.cpp LABELS unit DEPS strider::sim_hal strider::loaders)
strider_add_test(NAME sim_hal_no_alloc_test SRCS sim_hal_no_alloc_test.cpp LABELS unit no_alloc
                 DEPS strider::sim_hal strider::loaders)
