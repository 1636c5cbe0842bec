# SPDX-License-Identifier: MIT
# HAL interfaces (header-only), the SocketCAN backend and the LCM operator link.
strider_add_library(NAME hal DEPS strider::core)
add_subdirectory(socketcan)
add_subdirectory(lcm)
