# SPDX-License-Identifier: MIT
# ODE world (sim_hal/world) and the HAL implemented over it.
if(STRIDER_WITH_ODE)
  add_subdirectory(world)
  strider_add_library(NAME sim_hal SRCS sim_hal.cpp DEPS strider::hal strider::sim_world)
endif()
