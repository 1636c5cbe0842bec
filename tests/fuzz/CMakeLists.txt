# SPDX-License-Identifier: MIT
# libFuzzer targets (frame decoder, topology parser; [ops]: the operator link's decoders of external messages), built
# with clang in a separate configuration by the test and run for a fixed number of inputs from a fixed seed
# (deterministic; about 20 s each here, 120 s at most).
add_test(NAME fuzz_can_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${PROJECT_SOURCE_DIR}
         ${CMAKE_CURRENT_BINARY_DIR}/work 120 20000)
set_tests_properties(fuzz_can_test PROPERTIES LABELS "unit;fuzz" TIMEOUT 900 SKIP_RETURN_CODE 77)
add_test(NAME fuzz_ops_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${PROJECT_SOURCE_DIR}
         ${CMAKE_CURRENT_BINARY_DIR}/work_ops 120 20000 ops)
set_tests_properties(fuzz_ops_test PROPERTIES LABELS "unit;fuzz;ops" TIMEOUT 900 SKIP_RETURN_CODE 77)
# [logs] The flight log reader from real logs (seeds written by strider-sim, cut by strider-log): 3000 inputs from
# seed 1 (~12 s here) after a ~25 s build; 30 s at most fuzzing.
if(STRIDER_WITH_ODE)
  add_test(NAME fuzz_flight_log_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${PROJECT_SOURCE_DIR}
           ${CMAKE_CURRENT_BINARY_DIR}/work_flog 30 3000 flog $<TARGET_FILE:strider-sim> $<TARGET_FILE:strider-log>)
  set_tests_properties(fuzz_flight_log_test PROPERTIES LABELS "unit;fuzz;logs" TIMEOUT 120 SKIP_RETURN_CODE 77)
endif()
