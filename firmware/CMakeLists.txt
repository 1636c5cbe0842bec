# SPDX-License-Identifier: MIT
# Composition root: the programs (strider-sim, strider-fw, strider-jitter) and what wires them: the RT runtime
# (firmware/runtime), the loaders of every file the programs read (firmware/loaders: the only library tools/ may take
# from firmware/), the sim-only campaign runner (firmware/sim), and the allocation counter (firmware/alloc_counter).
# The allocation counter is built in every configuration (the control-only cross build needs it for its tests).
add_subdirectory(alloc_counter)
# [deploy] control-only (cross) builds also build the loaders when yaml-cpp and urdfdom were found (the aarch64
# sysroot has them), so the model tests that load the URDF run there too.
if(STRIDER_CONTROL_ONLY AND NOT (TARGET yaml-cpp AND TARGET PkgConfig::URDFDOM))
  return()
endif()
add_subdirectory(loaders)
if(STRIDER_CONTROL_ONLY)
  return()
endif()
add_subdirectory(runtime)
add_subdirectory(sim)

if(STRIDER_WITH_ODE)
  strider_add_executable(NAME strider-sim SRCS sim_main.cpp
    DEPS strider::runtime strider::campaign strider::sim_hal strider::hal_posix strider::hal_lcm)
endif()

# ---- [can] (issue 7): strider-fw, the robot image over SocketCAN; must not link ODE (tests/arch checks it) ----
strider_add_executable(NAME strider-fw SRCS fw_main.cpp
  DEPS strider::runtime strider::hal_socketcan strider::hal_udp_obstacles strider::hal_null strider::hal_posix
       strider::hal_lcm)

# ---- [rt] (issue 6): strider-jitter, the loop-timing tool (RtLoop + standing controller, null or ODE HAL) ----
if(STRIDER_WITH_ODE)
  strider_add_executable(NAME strider-jitter SRCS jitter_main.cpp
    DEPS strider::runtime strider::sim_hal strider::hal_null strider::hal_posix)
endif()
