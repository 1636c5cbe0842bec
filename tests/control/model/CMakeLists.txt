# SPDX-License-Identifier: MIT
# Tests of control/model. They load the project URDF through strider::loaders (not built in control-only builds);
# the DART cross-checks need STRIDER_WITH_DART.
if(NOT TARGET strider::loaders)
  return()
endif()

strider_add_test(NAME robot_model_test SRCS robot_model_test.cpp LABELS unit
  DEPS strider::model strider::loaders)
strider_add_test(NAME knee_coupling_test SRCS knee_coupling_test.cpp LABELS unit
  DEPS strider::model strider::loaders)
strider_add_test(NAME robot_model_no_alloc_test SRCS robot_model_no_alloc_test.cpp LABELS unit no_alloc
  DEPS strider::model strider::loaders)

if(STRIDER_WITH_DART)
  # DartReference: the one translation unit with DART's headers, shared by the DART test and strider-bench.
  strider_add_library(NAME model_dart_reference SRCS dart_reference.cpp
    DEPS strider::model
    PRIVATE_DEPS dart dart-utils-urdf)
  strider_add_test(NAME robot_model_dart_test SRCS robot_model_dart_test.cpp LABELS unit
    DEPS strider::model strider::loaders strider::model_dart_reference)
endif()
