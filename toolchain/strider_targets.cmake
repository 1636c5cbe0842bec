# SPDX-License-Identifier: MIT
# Helpers for the one-target-per-folder layout:
#   strider_add_library(NAME wbc SRCS a.cpp b.cpp DEPS strider::model PRIVATE_DEPS Foo::foo)
#     -> target strider_wbc, alias strider::wbc; no SRCS makes an INTERFACE library.
#   strider_add_test(NAME wbc_solver_test SRCS wbc_solver_test.cpp LABELS unit DEPS strider::wbc [TIMEOUT s])
#     -> a GoogleTest executable registered with CTest under its labels.
#   strider_add_executable(NAME strider-sim SRCS main.cpp DEPS ...)

function(strider_add_library)
  cmake_parse_arguments(A "" "NAME" "SRCS;DEPS;PRIVATE_DEPS" ${ARGN})
  set(tgt strider_${A_NAME})
  if(A_SRCS)
    add_library(${tgt} STATIC ${A_SRCS})
    target_include_directories(${tgt} PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(${tgt} PUBLIC ${A_DEPS} PRIVATE strider::warnings ${A_PRIVATE_DEPS})
  else()
    add_library(${tgt} INTERFACE)
    target_include_directories(${tgt} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${tgt} INTERFACE ${A_DEPS})
  endif()
  add_library(strider::${A_NAME} ALIAS ${tgt})
endfunction()

function(strider_add_executable)
  cmake_parse_arguments(A "" "NAME" "SRCS;DEPS" ${ARGN})
  add_executable(${A_NAME} ${A_SRCS})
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
