# SPDX-License-Identifier: MIT
strider_add_test(NAME urdf_loader_test SRCS urdf_loader_test.cpp LABELS unit DEPS strider::loaders)
strider_add_test(NAME scenario_test SRCS scenario_test.cpp LABELS unit DEPS strider::loaders)
strider_add_test(NAME params_test SRCS params_test.cpp LABELS unit DEPS strider::loaders)
