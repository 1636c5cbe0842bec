# SPDX-License-Identifier: MIT
# Composition root: main()s, thread setup, RT loop, mode machine, config loading, log sink.
# The allocation counter is built in every configuration (the control-only cross build needs it for its tests).
strider_add_library(NAME alloc_counter SRCS alloc_counter.cpp)
# [deploy] control-only (cross) builds also build the config loader when yaml-cpp and urdfdom were found (the
# aarch64 sysroot has them), so the model tests that load the URDF run there too.
if(STRIDER_CONTROL_ONLY AND NOT (TARGET yaml-cpp AND TARGET PkgConfig::URDFDOM))
  return()
endif()

# Config loading (URDF, YAML, data directory): init-time only.
strider_add_library(NAME config
  SRCS config/urdf_loader.cpp config/yaml_fields.cpp config/data_dir.cpp
  DEPS strider::core yaml-cpp
  PRIVATE_DEPS PkgConfig::URDFDOM)
target_compile_definitions(strider_config PRIVATE STRIDER_SOURCE_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
if(STRIDER_CONTROL_ONLY)
  return()
endif()

# Scenario files and their validation.
strider_add_library(NAME scenario SRCS scenario.cpp DEPS strider::config)

# Build identity for --version.
execute_process(COMMAND git -C ${PROJECT_SOURCE_DIR} rev-parse --short=12 HEAD
                OUTPUT_VARIABLE STRIDER_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT STRIDER_GIT_COMMIT)
  set(STRIDER_GIT_COMMIT "unknown")
endif()

# The controller runtime shared by strider-sim and strider-fw: pipeline, parameters, RT loop, logging, CLI.
strider_add_library(NAME runtime
  SRCS controller.cpp params.cpp rt_loop.cpp log_sink.cpp mpc_client.cpp cli.cpp version.cpp rt_setup.cpp
       campaign.cpp
  DEPS strider::config strider::scenario strider::hal strider::model strider::estimation strider::footstep
       strider::mpc strider::wbc strider::safety strider::alloc_counter)
target_compile_definitions(strider_runtime PRIVATE
  STRIDER_VERSION="${PROJECT_VERSION}" STRIDER_GIT_COMMIT="${STRIDER_GIT_COMMIT}"
  STRIDER_BUILD_TYPE="${CMAKE_BUILD_TYPE}" STRIDER_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}")

if(STRIDER_WITH_ODE)
  strider_add_executable(NAME strider-sim SRCS sim_main.cpp DEPS strider::runtime strider::sim_hal)
endif()

# ---- [can] (issue 7): strider-fw, the robot image over SocketCAN; must not link ODE ----
strider_add_library(NAME can_topology_file SRCS can_topology_file.cpp DEPS strider::hal_socketcan strider::config)
strider_add_executable(NAME strider-fw SRCS fw_main.cpp
  DEPS strider::runtime strider::hal_socketcan strider::can_topology_file)

# ---- [rt] (issue 6): strider-jitter, the loop-timing tool (RtLoop + standing controller, null or ODE HAL) ----
if(STRIDER_WITH_ODE)
  strider_add_executable(NAME strider-jitter SRCS jitter_main.cpp DEPS strider::runtime strider::sim_hal)
endif()
