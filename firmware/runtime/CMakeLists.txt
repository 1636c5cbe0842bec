# SPDX-License-Identifier: MIT
# The runtime every program shares: the RT loop and its mode machine, real-time thread set-up, the MPC runtime
# (worker thread or lockstep), the log sink, and the start-up that builds the controller stack.
strider_add_library(NAME runtime
  SRCS rt_loop.cpp rt_setup.cpp log_sink.cpp flight_recorder.cpp log_flags.cpp mpc_runtime.cpp planner_runtime.cpp startup.cpp
  DEPS strider::loaders strider::hal strider::locomotion strider::mpc strider::safety strider::alloc_counter)
