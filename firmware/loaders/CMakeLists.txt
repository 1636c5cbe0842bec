# SPDX-License-Identifier: MIT
# The loaders of every file and command line the programs read (init-time only): the URDF model, controller
# parameters, scenarios, the CAN topology, flags and the program entry (RunMain, stop signals), --version; and the
# flight log format (flight_log.*: schema, blocks, CRC, codec, reader, CSV), shared by the writer in
# firmware/runtime and every reader (strider-log, strider-sim's log.csv, the fuzz target). The only part of
# firmware/ that tools/ may use (tests/arch checks it).
set(LOADER_SRCS urdf_loader.cpp yaml_fields.cpp data_dir.cpp params.cpp scenario.cpp cli.cpp version.cpp
    flight_log.cpp)
set(LOADER_DEPS strider::core strider::locomotion yaml-cpp)
if(TARGET strider::hal_socketcan)  # not in control-only (cross) builds, which have no HAL
  list(APPEND LOADER_SRCS can_topology_file.cpp)
  list(APPEND LOADER_DEPS strider::hal_socketcan)
endif()
if(TARGET strider::hal)  # hal/scripted_operator_link.hpp (header-only) for the scenario's commands: list
  list(APPEND LOADER_DEPS strider::hal)
endif()
strider_add_library(NAME loaders SRCS ${LOADER_SRCS} DEPS ${LOADER_DEPS} PRIVATE_DEPS PkgConfig::URDFDOM)
# The flight log's codec 1 (deflate) needs zlib; without it (the control-only cross build's sysroot has no
# zlib1g-dev) blocks are written raw and codec-1 blocks cannot be read.
if(NOT STRIDER_CONTROL_ONLY)
  find_package(ZLIB REQUIRED)
  target_link_libraries(strider_loaders PRIVATE ZLIB::ZLIB)
  set_source_files_properties(flight_log.cpp PROPERTIES COMPILE_DEFINITIONS STRIDER_HAVE_ZLIB=1)
endif()
target_compile_definitions(strider_loaders PRIVATE STRIDER_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/firmware")

# Build identity for --version.
execute_process(COMMAND git -C ${PROJECT_SOURCE_DIR} rev-parse --short=12 HEAD
                OUTPUT_VARIABLE STRIDER_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT STRIDER_GIT_COMMIT)
  set(STRIDER_GIT_COMMIT "unknown")
endif()
set_source_files_properties(version.cpp PROPERTIES COMPILE_DEFINITIONS
  "STRIDER_VERSION=\"${PROJECT_VERSION}\";STRIDER_GIT_COMMIT=\"${STRIDER_GIT_COMMIT}\";STRIDER_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\";STRIDER_COMPILER=\"${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}\"")
