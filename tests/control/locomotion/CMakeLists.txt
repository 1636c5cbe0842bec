# SPDX-License-Identifier: MIT
# Tests of control/locomotion (the controller as a whole runs in the sim tests).
strider_add_test(NAME swing_tracker_test SRCS swing_tracker_test.cpp LABELS unit DEPS strider::locomotion)
