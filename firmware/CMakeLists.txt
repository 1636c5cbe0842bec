# SPDX-License-Identifier: MIT
# Composition root: main()s, thread setup, RT loop, mode machine, config loading, log sink.
# The allocation counter is built in every configuration (the control-only cross build needs it for its tests).
strider_add_library(NAME alloc_counter SRCS alloc_counter.cpp)
if(STRIDER_CONTROL_ONLY)
  return()
endif()

# Config loading (URDF, YAML): init-time only.
strider_add_library(NAME config
  SRCS config/urdf_loader.cpp config/yaml_fields.cpp
  DEPS strider::core yaml-cpp
  PRIVATE_DEPS PkgConfig::URDFDOM)

# Scenario files and their validation.
strider_add_library(NAME scenario
  SRCS scenario.cpp
  DEPS strider::config)
target_compile_definitions(strider_scenario PRIVATE STRIDER_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
