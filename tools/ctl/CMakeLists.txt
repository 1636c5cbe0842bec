# SPDX-License-Identifier: MIT
# strider-ctl: the operator's command line over LCM, on hal/lcm's protocol; flags and --version from the loaders
# library (the one part of firmware/ tools may use).
strider_add_library(NAME ctl SRCS operator_client.cpp ctl_view.cpp
                    DEPS strider::hal_lcm_protocol ${LCM_LIBRARY} PRIVATE_DEPS PkgConfig::SODIUM)
strider_add_executable(NAME strider-ctl SRCS ctl_main.cpp DEPS strider::ctl strider::loaders)
