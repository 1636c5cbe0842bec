# SPDX-License-Identifier: MIT
# Floating-base state estimation (std + Eigen).
strider_add_library(NAME estimation SRCS state_estimator.cpp DEPS strider::core)
