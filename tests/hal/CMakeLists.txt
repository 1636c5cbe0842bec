# SPDX-License-Identifier: MIT
add_subdirectory(socketcan)
add_subdirectory(lcm)
