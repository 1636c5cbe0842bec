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
