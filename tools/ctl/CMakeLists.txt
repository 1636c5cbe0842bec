# SPDX-License-Identifier: MIT
# strider-ctl: the operator's command line over LCM, on hal/lcm's protocol. firmware/cli.cpp (the CLI helper, the
# one firmware file tools may use) is compiled in rather than linking the controller runtime library it sits in.
strider_add_library(NAME ctl SRCS operator_client.cpp ctl_view.cpp
                    DEPS strider::hal_lcm_protocol ${LCM_LIBRARY} PRIVATE_DEPS PkgConfig::SODIUM)
strider_add_executable(NAME strider-ctl SRCS ctl_main.cpp ${PROJECT_SOURCE_DIR}/firmware/cli.cpp DEPS strider::ctl)
target_compile_definitions(strider-ctl PRIVATE STRIDER_VERSION="${PROJECT_VERSION}")
