# SPDX-License-Identifier: MIT
# strider-busim: DRACO3's ODE world behind emulated CAN joint drivers and an IMU node, with fault injection.
# The driver emulator alone (no ODE) is a library of its own: the backend tests use it as the far end of a socketpair.
strider_add_library(NAME busim_driver SRCS driver_emulator.cpp DEPS strider::hal_socketcan)
if(STRIDER_WITH_ODE)
  strider_add_library(NAME busim
    SRCS fault_plan.cpp bus_simulator.cpp
    DEPS strider::busim_driver strider::hal_socketcan strider::hal_udp_obstacles strider::sim_world strider::loaders)
  strider_add_executable(NAME strider-busim SRCS busim_main.cpp DEPS strider::busim strider::locomotion)
endif()
