# SPDX-License-Identifier: MIT
strider_add_test(NAME urdf_loader_test SRCS urdf_loader_test.cpp LABELS unit DEPS strider::config)
