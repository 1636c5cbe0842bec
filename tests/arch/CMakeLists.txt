# SPDX-License-Identifier: MIT
# [arch] The layering rules on every source file's includes and on strider-fw's link line, with a self-test that
# injects one forbidden include of each kind into a copy of the tree and expects each to be reported.
if(STRIDER_CONTROL_ONLY OR CMAKE_CROSSCOMPILING)
  return()
endif()
add_test(NAME layering_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.py ${PROJECT_SOURCE_DIR}
                 --build-dir ${CMAKE_BINARY_DIR} --self-test)
set_tests_properties(layering_test PROPERTIES LABELS unit TIMEOUT 120)
