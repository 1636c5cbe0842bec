# SPDX-License-Identifier: MIT
# control/model: fixed-size rigid-body model of DRACO3 (std + Eigen only).
strider_add_library(NAME model
  SRCS robot_model.cpp configuration.cpp
  DEPS strider::core)
