# SPDX-License-Identifier: MIT
# Robot PC toolchain (x86-64 Debian 12, native compiler): CMake's Release flags (-O3 -DNDEBUG, as the host tests
# use) plus frame pointers (perf/bpftrace stacks on the robot), an ISA baseline the robot PC is assumed to meet, and
# immediate binding (no lazy PLT resolution, whose first call from the RT loop would resolve a symbol mid-cycle).
#   cmake --preset robot-release   (or: cmake -S . -B build-robot-release --toolchain toolchain/robot-pc-x86_64.cmake)
# Not a cross file: CMAKE_SYSTEM_NAME stays unset, so the build host's Debian libraries are the robot's.
set(STRIDER_ROBOT_MARCH "x86-64-v2" CACHE STRING "-march for the robot PC (x86-64-v2: SSE4.2/POPCNT, any x86-64 CPU since 2009)")
set(STRIDER_TOOLCHAIN_NAME "robot-pc-x86_64" CACHE INTERNAL "toolchain recorded in the image manifest")

if(NOT CMAKE_HOST_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64)$")
  message(FATAL_ERROR "robot-pc-x86_64 toolchain: build on an x86-64 Debian 12 host (this host is ${CMAKE_HOST_SYSTEM_PROCESSOR})")
endif()

set(CMAKE_C_FLAGS_INIT "-march=${STRIDER_ROBOT_MARCH} -fno-omit-frame-pointer -mno-omit-leaf-frame-pointer")
set(CMAKE_CXX_FLAGS_INIT "-march=${STRIDER_ROBOT_MARCH} -fno-omit-frame-pointer -mno-omit-leaf-frame-pointer")
set(CMAKE_EXE_LINKER_FLAGS_INIT "-Wl,-z,now -Wl,-z,relro")
