# SPDX-License-Identifier: MIT
# control/mpc: SRBD nonlinear MPC (paper Sec. IV-V) as an Ipopt TNLP; the only Ipopt user. Without Ipopt the solver
# is mpc_unavailable.cpp (Status::kUnavailable); the problem, schedule and interpolation build either way.
set(MPC_SRCS
  mpc_config.cpp
  srbd_problem.cpp
  contact_schedule.cpp)
strider_add_library(NAME mpc SRCS ${MPC_SRCS} DEPS strider::core)
