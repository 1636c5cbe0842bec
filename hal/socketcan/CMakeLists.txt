# SPDX-License-Identifier: MIT
# hal/socketcan: the SocketCAN backend of strider-fw (codec, topology and bus load, transports, joint bus + IMU,
# bus-paced clock, UDP obstacle input). Linux headers are allowed here and nowhere else in hal/.
strider_add_library(NAME hal_socketcan
  SRCS codec.cpp topology.cpp transport.cpp socketcan_joint_bus.cpp udp_obstacle_source.cpp
  DEPS strider::hal strider::core)
