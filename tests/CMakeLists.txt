# SPDX-License-Identifier: MIT
# GoogleTest suites mirroring the tree. Labels: unit, no_alloc, sim, timing, vcan, cross.
add_library(strider_test_support INTERFACE)
add_library(strider::test_support ALIAS strider_test_support)
target_include_directories(strider_test_support INTERFACE ${PROJECT_SOURCE_DIR})
target_compile_definitions(strider_test_support INTERFACE STRIDER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(strider_test_support INTERFACE strider::alloc_counter)

add_subdirectory(arch)  # [arch]: layering of includes and of strider-fw's link line
add_subdirectory(control)
if(NOT STRIDER_CONTROL_ONLY)
  add_subdirectory(firmware)
  if(STRIDER_WITH_ODE)
    add_subdirectory(sim_hal)
    add_subdirectory(scenarios)
  endif()
  if(STRIDER_BUILD_BENCH)
    add_subdirectory(bench)
  endif()
  # [can] (issue 7): SocketCAN backend, strider-busim, the vcan-in-qemu test and the fuzz targets.
  add_subdirectory(hal)
  add_subdirectory(tools)
  add_subdirectory(ops)  # [ops] phase 2: the operator link through the RT loop (lockstep, UDP multicast)
  add_subdirectory(vcan)
  add_subdirectory(fuzz)
endif()
# [deploy] (issue 8): the image deployed to a directory target, tools/deploy, CAN bring-up (label deploy), and the
# aarch64 cross build run under qemu (label cross). Both directories return early in control-only/cross builds.
add_subdirectory(deploy)
add_subdirectory(cross)
