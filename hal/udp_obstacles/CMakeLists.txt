# SPDX-License-Identifier: MIT
# hal/udp_obstacles: obstacle states over UDP datagrams on 127.0.0.1 (hal::ObstacleSource) and the matching sender.
strider_add_library(NAME hal_udp_obstacles SRCS udp_obstacle_source.cpp DEPS strider::hal)
