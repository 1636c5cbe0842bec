# SPDX-License-Identifier: MIT
# [logs] The flight log at the process level (label sim): strider-sim killed with SIGKILL mid-walk, a walk into a
# full disk (RLIMIT_FSIZE), and strider-log csv / the Python reader against the log.csv of the paper's scenarios.
# The reader's fuzz target is tests/fuzz (fuzz_flight_log_test).
if(STRIDER_WITH_ODE)
  set(LOG_TEST_ARGS ${PROJECT_SOURCE_DIR} $<TARGET_FILE:strider-sim> $<TARGET_FILE:strider-log>)
  add_test(NAME log_kill_walk_test
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/kill_walk_test.py ${LOG_TEST_ARGS}
                   ${CMAKE_CURRENT_BINARY_DIR}/kill)
  set_tests_properties(log_kill_walk_test PROPERTIES LABELS "sim;logs" TIMEOUT 60)
  add_test(NAME log_full_disk_walk_test
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/full_disk_walk_test.py ${LOG_TEST_ARGS}
                   ${CMAKE_CURRENT_BINARY_DIR}/full_disk)
  set_tests_properties(log_full_disk_walk_test PROPERTIES LABELS "sim;logs" TIMEOUT 60)
  foreach(s walk push obstacle)
    add_test(NAME log_csv_${s}_test
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/csv_columns_test.py ${LOG_TEST_ARGS}
                     ${CMAKE_CURRENT_BINARY_DIR}/csv_${s} ${s})
    set_tests_properties(log_csv_${s}_test PROPERTIES LABELS "sim;logs" TIMEOUT 60)
  endforeach()
endif()
