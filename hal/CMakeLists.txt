# SPDX-License-Identifier: MIT
# HAL interfaces (header-only) and the SocketCAN backend.
strider_add_library(NAME hal DEPS strider::core)
add_subdirectory(socketcan)
