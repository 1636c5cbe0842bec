# SPDX-License-Identifier: MIT
add_subdirectory(socketcan)
strider_add_test(NAME scripted_operator_link_test SRCS scripted_operator_link_test.cpp LABELS unit ops
                 DEPS strider::hal)
add_subdirectory(lcm)
