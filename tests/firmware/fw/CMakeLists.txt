# SPDX-License-Identifier: MIT
# [can] (issue 7): strider-fw against strider-busim on the host, over socketpair(AF_UNIX, SOCK_SEQPACKET)
# transports, bus-paced (deterministic in simulated time): stand 10 s, 4 steps, and every injected fault kind.
if(TARGET strider-fw AND TARGET strider-busim)
  set(CHECK_FW /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_fw_busim.py
      --fw $<TARGET_FILE:strider-fw> --busim $<TARGET_FILE:strider-busim>)
  add_test(NAME fw_busim_stand_test COMMAND ${CHECK_FW} --case stand)
  add_test(NAME fw_busim_walk4_test COMMAND ${CHECK_FW} --case walk4
           --walk-file ${PROJECT_SOURCE_DIR}/tests/vcan/walk4.yaml)
  add_test(NAME fw_busim_faults_test COMMAND ${CHECK_FW} --case faults)
  set_tests_properties(fw_busim_stand_test fw_busim_walk4_test fw_busim_faults_test PROPERTIES
    LABELS "sim;can" TIMEOUT 900)
endif()
