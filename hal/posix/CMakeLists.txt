# SPDX-License-Identifier: MIT
# hal/posix: the wall clock of the real-time loop (CLOCK_MONOTONIC, absolute-deadline sleeps).
strider_add_library(NAME hal_posix SRCS monotonic_clock.cpp DEPS strider::hal)
