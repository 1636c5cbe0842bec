# SPDX-License-Identifier: MIT
# [ops] phase 2: the RT loop's operator rules, in lockstep (a scenario's commands: list) and over LCM on UDP
# multicast in a network namespace (strider-sim --realtime as the robot, strider-ctl as the operator).
if(TARGET strider-sim)
  add_test(NAME ops_lockstep_commands_test
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_ops_lockstep.py $<TARGET_FILE:strider-sim>
            ${CMAKE_CURRENT_SOURCE_DIR}/ops_commands.yaml ${CMAKE_CURRENT_BINARY_DIR}/lockstep)
  set_tests_properties(ops_lockstep_commands_test PROPERTIES LABELS "ops;sim" RUN_SERIAL TRUE TIMEOUT 300)
endif()
if(TARGET strider-sim AND NOT STRIDER_SANITIZE)
  add_test(NAME ops_udpm_sim_test
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_ops_udpm.py --sim $<TARGET_FILE:strider-sim>
            --ctl $<TARGET_FILE:strider-ctl> --inject $<TARGET_FILE:ops_inject> --work ${CMAKE_CURRENT_BINARY_DIR}/udpm)
  set_tests_properties(ops_udpm_sim_test PROPERTIES LABELS "ops" RUN_SERIAL TRUE TIMEOUT 180 SKIP_RETURN_CODE 77)
endif()
# The robot image end to end: strider-fw against strider-busim (socketpair CAN, bus-paced), its operator link and
# perception over UDP multicast in a network namespace, strider-ctl and ops_inject (obstacles) on the other side.
if(TARGET strider-fw AND TARGET strider-busim AND NOT STRIDER_SANITIZE)
  add_test(NAME ops_fw_busim_test
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_ops_fw_busim.py --fw $<TARGET_FILE:strider-fw>
            --busim $<TARGET_FILE:strider-busim> --ctl $<TARGET_FILE:strider-ctl> --inject $<TARGET_FILE:ops_inject>
            --work ${CMAKE_CURRENT_BINARY_DIR}/fw_busim)
  set_tests_properties(ops_fw_busim_test PROPERTIES LABELS "ops" RUN_SERIAL TRUE TIMEOUT 180 SKIP_RETURN_CODE 77)
endif()
if(TARGET strider-fw)
  add_test(NAME fw_key_credential_test
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_fw_key_credential.py --fw $<TARGET_FILE:strider-fw>
            --ctl $<TARGET_FILE:strider-ctl> --work ${CMAKE_CURRENT_BINARY_DIR}/key_credential)
  set_tests_properties(fw_key_credential_test PROPERTIES LABELS "ops;deploy" TIMEOUT 120)
endif()
