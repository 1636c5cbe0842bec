# SPDX-License-Identifier: MIT
# strider-view-bridge: strider-view --live's LCM end (the project's own protocol code: hal/lcm), JSON lines on stdout.
strider_add_executable(NAME strider-view-bridge SRCS bridge_main.cpp
                       DEPS strider::hal_lcm_protocol strider::loaders ${LCM_LIBRARY})
