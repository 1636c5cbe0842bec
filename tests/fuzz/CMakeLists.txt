# SPDX-License-Identifier: MIT
# libFuzzer targets (frame decoder, topology parser), built with clang in a separate configuration by the test and
# run briefly (20 s each). Label unit: it runs in CI with the other fast tests.
add_test(NAME fuzz_can_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${PROJECT_SOURCE_DIR}
         ${CMAKE_CURRENT_BINARY_DIR}/work 20)
set_tests_properties(fuzz_can_test PROPERTIES LABELS "unit;fuzz" TIMEOUT 900 SKIP_RETURN_CODE 77)
