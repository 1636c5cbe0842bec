# SPDX-License-Identifier: MIT
# control/footstep: nominal contact sequence and the fixed-size contact-space local planner (std + Eigen only).
strider_add_library(NAME footstep
  SRCS nominal_plan.cpp detour.cpp goal_gait.cpp capture_step.cpp footstep_optimiser.cpp
  DEPS strider::core)
