# SPDX-License-Identifier: MIT
# hal/socketcan: the SocketCAN backend of strider-fw (codec, topology and bus load, transports, joint bus + IMU,
# bus-paced clock). Linux headers are allowed in backends only.
strider_add_library(NAME hal_socketcan
  SRCS codec.cpp topology.cpp transport.cpp socketcan_joint_bus.cpp
  DEPS strider::hal strider::core)
