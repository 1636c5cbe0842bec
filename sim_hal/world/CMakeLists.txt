# SPDX-License-Identifier: MIT
# sim_hal/world: ODE world built from the robot description.
strider_add_library(NAME sim_world
  SRCS world_config.cpp kinematics.cpp distance.cpp world.cpp
  DEPS strider::core
  PRIVATE_DEPS PkgConfig::ODE)
