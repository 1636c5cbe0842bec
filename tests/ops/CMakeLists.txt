# SPDX-License-Identifier: MIT
# [ops] phase 2: the RT loop's operator rules, in lockstep (a scenario's commands: list) and over LCM on UDP
# multicast in a network namespace (strider-sim --realtime as the robot, strider-ctl as the operator).
if(TARGET strider-sim)
  add_test(NAME ops_lockstep_commands_test
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_ops_lockstep.py $<TARGET_FILE:strider-sim>
            ${CMAKE_CURRENT_SOURCE_DIR}/ops_commands.yaml ${CMAKE_CURRENT_BINARY_DIR}/lockstep)
  set_tests_properties(ops_lockstep_commands_test PROPERTIES LABELS "ops;sim" RUN_SERIAL TRUE TIMEOUT 300)
endif()
