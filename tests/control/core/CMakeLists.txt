# SPDX-License-Identifier: MIT
strider_add_test(NAME fault_set_test SRCS fault_set_test.cpp LABELS unit DEPS strider::core)
strider_add_test(NAME alloc_counter_test SRCS alloc_counter_test.cpp LABELS unit no_alloc DEPS strider::core)
# [rt] (issue 6): the RT hand-off primitives; the `threads` label runs them under ThreadSanitizer (build-tsan).
strider_add_test(NAME triple_buffer_test SRCS triple_buffer_test.cpp LABELS unit threads DEPS strider::core)
strider_add_test(NAME spsc_ring_test SRCS spsc_ring_test.cpp LABELS unit threads DEPS strider::core)
