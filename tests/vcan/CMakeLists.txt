# SPDX-License-Identifier: MIT
# The vcan test (label vcan): Debian's kernel under qemu-system-x86_64 with the CAN modules and a busybox initramfs
# holding strider-fw and strider-busim; stand + 4 steps and a bus-off fault on vcan0..vcan4 (CAN FD MTU). The
# kernel package is fetched by the test itself (apt-get download) into the build directory. Skipped (exit 77) only
# where qemu cannot run at all.
if(TARGET strider-fw AND TARGET strider-busim)
  add_test(NAME vcan_qemu_test
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vcan_qemu_test.sh $<TARGET_FILE:strider-fw> $<TARGET_FILE:strider-busim>
            ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/work)
  set_tests_properties(vcan_qemu_test PROPERTIES LABELS vcan TIMEOUT 600 SKIP_RETURN_CODE 77)
endif()
