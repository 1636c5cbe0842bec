# SPDX-License-Identifier: MIT
strider_add_test(NAME fault_set_test SRCS fault_set_test.cpp LABELS unit DEPS strider::core)
strider_add_test(NAME alloc_counter_test SRCS alloc_counter_test.cpp LABELS unit no_alloc DEPS strider::core)
