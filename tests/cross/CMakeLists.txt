# SPDX-License-Identifier: MIT
# The cross test (label cross): control libraries + unit tests built for aarch64 and run under qemu-aarch64-static;
# the sysroot and the cross build are cached under <build>/cross. Skipped (77) only when arm64 packages cannot be
# fetched. It builds with 2 jobs, so it holds both of CTest's slots.
if(CMAKE_CROSSCOMPILING OR STRIDER_CONTROL_ONLY)
  return()
endif()
add_test(NAME cross_aarch64_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cross_aarch64_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/cross)
set_tests_properties(cross_aarch64_test PROPERTIES LABELS "cross" TIMEOUT 2400 SKIP_RETURN_CODE 77 PROCESSORS 2)
