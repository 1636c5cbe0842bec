# SPDX-License-Identifier: MIT
add_subdirectory(busim)
add_subdirectory(viewer)
# [setup] tools/demo with a python3 on PATH that lacks matplotlib still writes its plots.
if(STRIDER_WITH_ODE)
  add_test(NAME demo_foreign_python_test
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/setup/demo_foreign_python_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  set_tests_properties(demo_foreign_python_test PROPERTIES LABELS "sim" TIMEOUT 300)
endif()
add_subdirectory(log)
