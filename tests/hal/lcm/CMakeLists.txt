# SPDX-License-Identifier: MIT
# [ops] The LCM operator link: protocol (HMAC checked against OpenSSL's), the comms thread over memq://, the RT
# side's allocation proof, and strider-ctl end to end over UDP multicast on loopback in a network namespace against
# a stand-in robot (ops_fake_robot: the real link, a toy base) and a publisher of bad commands (ops_inject).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
strider_add_test(NAME lcm_protocol_test SRCS protocol_test.cpp LABELS unit ops
                 DEPS strider::hal_lcm_protocol OpenSSL::Crypto)
strider_add_test(NAME lcm_comms_test SRCS lcm_comms_test.cpp LABELS unit ops DEPS strider::hal_lcm)
strider_add_test(NAME operator_link_no_alloc_test SRCS operator_link_no_alloc_test.cpp LABELS no_alloc ops
                 DEPS strider::hal_lcm)

foreach(t ops_fake_robot ops_inject)
  strider_add_executable(NAME ${t} SRCS ${t}.cpp DEPS strider::hal_lcm strider::loaders)
endforeach()
add_test(NAME ctl_udpm_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_ctl_udpm.py --ctl $<TARGET_FILE:strider-ctl>
                 --robot $<TARGET_FILE:ops_fake_robot> --inject $<TARGET_FILE:ops_inject>
                 --work ${CMAKE_CURRENT_BINARY_DIR}/ctl_udpm)
set_tests_properties(ctl_udpm_test PROPERTIES LABELS "ops" TIMEOUT 300 SKIP_RETURN_CODE 77)
