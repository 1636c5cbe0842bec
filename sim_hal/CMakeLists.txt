# SPDX-License-Identifier: MIT
# ODE world (sim_hal/world) and the HAL implemented over it.
if(STRIDER_WITH_ODE)
  add_subdirectory(world)
endif()
