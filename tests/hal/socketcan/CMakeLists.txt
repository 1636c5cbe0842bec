# SPDX-License-Identifier: MIT
# SocketCAN backend: codec, topology and bus load, and the joint bus over socketpair transports.
strider_add_test(NAME codec_test SRCS codec_test.cpp LABELS unit DEPS strider::hal_socketcan)
strider_add_test(NAME topology_test SRCS topology_test.cpp LABELS unit DEPS strider::loaders)
strider_add_test(NAME socketcan_joint_bus_test SRCS socketcan_joint_bus_test.cpp LABELS unit no_alloc
  DEPS strider::hal_socketcan strider::busim_driver strider::loaders Threads::Threads)
