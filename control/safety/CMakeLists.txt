# SPDX-License-Identifier: MIT
# Safety supervisor: limits, watchdog logic, fault latching (std + Eigen).
strider_add_library(NAME safety SRCS safety_supervisor.cpp DEPS strider::core)
