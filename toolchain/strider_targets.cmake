# SPDX-License-Identifier: MIT
# Helpers for the one-target-per-folder layout:
#   strider_add_library(NAME wbc SRCS a.cpp b.cpp DEPS strider::model PRIVATE_DEPS Foo::foo)
#     -> target strider_wbc, alias strider::wbc; no SRCS makes an INTERFACE library.
#   strider_add_test(NAME wbc_solver_test SRCS wbc_solver_test.cpp LABELS unit DEPS strider::wbc [TIMEOUT s])
#     -> a GoogleTest executable registered with CTest under its labels.
#   strider_add_executable(NAME strider-sim SRCS main.cpp DEPS ...)
#
# Include paths follow the layering (README "Layout"; tests/arch checks the sources too): a target compiles against
# the include root of its layer, which holds only the folders that layer may include (control/ sees control/; hal/
# sees control/ and hal/; sim_hal/ adds sim_hal/; firmware/ sees all four; tools/ sees control/, hal/, sim_hal/,
# firmware/loaders/ and tools/; tests/ see the whole tree), and a library hands its users only its own folder. So
# a forbidden include does not compile. The roots are directories of symbolic links under
# <build>/include_roots, made at configure time; includes stay absolute from the repository root.

set(STRIDER_INCLUDE_ROOTS "${CMAKE_BINARY_DIR}/include_roots")

# Makes <root>/<rel> a symbolic link to <source>/<rel> (once).
function(_strider_link_into root rel)
  if(NOT EXISTS "${root}/${rel}")
    get_filename_component(parent "${root}/${rel}" DIRECTORY)
    file(MAKE_DIRECTORY "${parent}")
    file(CREATE_LINK "${PROJECT_SOURCE_DIR}/${rel}" "${root}/${rel}" SYMBOLIC)
  endif()
endfunction()

# The include root of the layer of the current source folder, in `out` (the repository root for tests/ and others).
function(_strider_layer_root out)
  file(RELATIVE_PATH rel "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}")
  string(REGEX MATCH "^[^/]+" layer "${rel}")
  if(layer STREQUAL "control")
    set(visible control)
  elseif(layer STREQUAL "hal")
    set(visible control hal)
  elseif(layer STREQUAL "sim_hal")
    set(visible control hal sim_hal)
  elseif(layer STREQUAL "firmware")
    set(visible control hal sim_hal firmware)
  elseif(layer STREQUAL "tools")
    set(visible control hal sim_hal firmware/loaders tools)
  else()
    set(${out} "${PROJECT_SOURCE_DIR}" PARENT_SCOPE)
    return()
  endif()
  set(root "${STRIDER_INCLUDE_ROOTS}/layer_${layer}")
  foreach(v IN LISTS visible)
    _strider_link_into("${root}" "${v}")
  endforeach()
  set(${out} "${root}" PARENT_SCOPE)
endfunction()

# The include root that shows only the current source folder, in `out` (what a library hands its users).
function(_strider_folder_root out)
  file(RELATIVE_PATH rel "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}")
  string(REGEX MATCH "^(control|hal|sim_hal|firmware|tools)(/|$)" in_tree "${rel}")
  if(NOT in_tree)
    set(${out} "${PROJECT_SOURCE_DIR}" PARENT_SCOPE)
    return()
  endif()
  string(REPLACE "/" "_" tag "${rel}")
  set(root "${STRIDER_INCLUDE_ROOTS}/folder_${tag}")
  _strider_link_into("${root}" "${rel}")
  set(${out} "${root}" PARENT_SCOPE)
endfunction()

function(strider_add_library)
  cmake_parse_arguments(A "" "NAME" "SRCS;DEPS;PRIVATE_DEPS" ${ARGN})
  set(tgt strider_${A_NAME})
  _strider_layer_root(layer_root)
  _strider_folder_root(folder_root)
  if(A_SRCS)
    add_library(${tgt} STATIC ${A_SRCS})
    target_include_directories(${tgt} PRIVATE ${layer_root} INTERFACE ${folder_root})
    target_link_libraries(${tgt} PUBLIC ${A_DEPS} PRIVATE strider::warnings ${A_PRIVATE_DEPS})
  else()
    add_library(${tgt} INTERFACE)
    target_include_directories(${tgt} INTERFACE ${folder_root})
    target_link_libraries(${tgt} INTERFACE ${A_DEPS})
  endif()
  add_library(strider::${A_NAME} ALIAS ${tgt})
endfunction()

function(strider_add_executable)
  cmake_parse_arguments(A "" "NAME" "SRCS;DEPS" ${ARGN})
  add_executable(${A_NAME} ${A_SRCS})
  _strider_layer_root(layer_root)
  target_include_directories(${A_NAME} PRIVATE ${layer_root})
  target_link_libraries(${A_NAME} PRIVATE strider::warnings ${A_DEPS})
endfunction()

function(strider_add_test)
  cmake_parse_arguments(A "" "NAME;TIMEOUT" "SRCS;DEPS;LABELS;ARGS" ${ARGN})
  # Sanitizer builds leave out the allocation proofs (label no_alloc): ASan and TSan supply their own operator new and
  # malloc, so the counter's interposition cannot hold there, and tools/test --sanitize does not run them (they run in
  # the Release build). Not building them saves about a third of the ASan build.
  if(STRIDER_SANITIZE AND "no_alloc" IN_LIST A_LABELS)
    return()
  endif()
  add_executable(${A_NAME} ${A_SRCS})
  target_link_libraries(${A_NAME} PRIVATE strider::warnings strider::test_support GTest::gtest GTest::gtest_main
                        ${A_DEPS})
  add_test(NAME ${A_NAME} COMMAND ${A_NAME} ${A_ARGS})
  if(NOT A_TIMEOUT)
    set(A_TIMEOUT 300)
  endif()
  set_tests_properties(${A_NAME} PROPERTIES LABELS "${A_LABELS}" TIMEOUT ${A_TIMEOUT})
endfunction()
