# SPDX-License-Identifier: MIT
# control/wbc: whole-body QP (tasks, contacts, torque limits) and its own dense QP solver (std + Eigen only).
# Explicit source list, one file per line: append new WBC sources (and deps such as strider::model) here.
strider_add_library(NAME wbc
  SRCS
    qp_solver.cpp
    standing_controller.cpp
    whole_body_controller.cpp
  DEPS strider::core strider::model)
