# SPDX-License-Identifier: MIT
# HAL interfaces (header-only) and their backends, one folder each (ArduPilot AP_HAL style): SocketCAN joint drivers
# and IMU, the UDP obstacle input, the LCM operator link, the POSIX wall clock, and the null robot of the timing tool
# and the tests.
strider_add_library(NAME hal DEPS strider::core)
add_subdirectory(lcm)
add_subdirectory(null)
add_subdirectory(posix)
add_subdirectory(socketcan)
add_subdirectory(udp_obstacles)
