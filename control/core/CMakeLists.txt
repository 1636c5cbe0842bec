# SPDX-License-Identifier: MIT
strider_add_library(NAME core DEPS Eigen3::Eigen Threads::Threads)
