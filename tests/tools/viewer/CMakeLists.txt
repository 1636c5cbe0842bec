# SPDX-License-Identifier: MIT
# [viewer] tools/viewer (strider-view, run_loader, the page) under test, label viewer: loader and server in Python,
# the link-health logic in node, and the page itself in Debian's chromium (headless, software WebGL).
set(VIEWER_DATA ${CMAKE_CURRENT_BINARY_DIR}/data)
find_program(STRIDER_NODE node)
if(STRIDER_NODE)
  set(NODE ${STRIDER_NODE})
else()  # tools/setup installs Debian's nodejs/npm when no node is there; without it the node tests fail clearly
  set(NODE ${CMAKE_COMMAND} -E false "node-not-found:run-tools/setup")
endif()

add_test(NAME viewer_link_health_test
         COMMAND ${NODE} ${CMAKE_CURRENT_SOURCE_DIR}/link_health_test.mjs ${PROJECT_SOURCE_DIR})
set_tests_properties(viewer_link_health_test PROPERTIES LABELS "viewer" TIMEOUT 30)

if(STRIDER_WITH_ODE)
  # Three short lockstep runs (obstacle 4 s; a push that makes the robot fall; three obstacles 1.5 s) and a campaign
  # made of the first two.
  add_test(NAME viewer_data_setup
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/make_test_runs.py
                   $<TARGET_FILE:strider-sim> ${VIEWER_DATA})
  set_tests_properties(viewer_data_setup PROPERTIES FIXTURES_SETUP viewer_data LABELS "viewer" TIMEOUT 120)
  add_test(NAME viewer_loader_test
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/loader_test.py ${PROJECT_SOURCE_DIR} ${VIEWER_DATA}
                   $<TARGET_FILE:strider-log>)
  add_test(NAME viewer_server_test
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/server_test.py ${PROJECT_SOURCE_DIR} ${VIEWER_DATA})
  add_test(NAME viewer_browser_test
           COMMAND ${NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.mjs ${PROJECT_SOURCE_DIR} ${VIEWER_DATA})
  set_tests_properties(viewer_loader_test viewer_server_test PROPERTIES
                       FIXTURES_REQUIRED viewer_data LABELS "viewer" TIMEOUT 60)
  set_tests_properties(viewer_browser_test PROPERTIES FIXTURES_REQUIRED viewer_data LABELS "viewer" TIMEOUT 180)
endif()

# Live mode: ops_fake_robot's telemetry over UDP multicast in a network namespace, through strider-view-bridge and
# strider-view --live into the page (chromium) and a WebSocket client; live_inject plays forged, replayed and
# malformed messages into the same link.
strider_add_executable(NAME live_inject SRCS live_inject.cpp DEPS strider::hal_lcm_protocol strider::loaders
                       ${LCM_LIBRARY})
add_test(NAME viewer_live_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/live_test.py --source ${PROJECT_SOURCE_DIR}
                 --bridge $<TARGET_FILE:strider-view-bridge> --robot $<TARGET_FILE:ops_fake_robot>
                 --inject $<TARGET_FILE:live_inject> --ctl $<TARGET_FILE:strider-ctl> --node ${STRIDER_NODE}
                 --work ${CMAKE_CURRENT_BINARY_DIR}/live)
set_tests_properties(viewer_live_test PROPERTIES LABELS "viewer" TIMEOUT 60 SKIP_RETURN_CODE 77)
