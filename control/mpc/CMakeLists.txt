# SPDX-License-Identifier: MIT
# control/mpc: SRBD nonlinear MPC (paper Sec. IV-V) as an Ipopt TNLP; the only Ipopt user. Without Ipopt the solver
# is mpc_unavailable.cpp (Status::kUnavailable); the problem, schedule, warm start and interpolation build either way.
set(MPC_SRCS
  mpc_config.cpp
  mpc_input.cpp
  srbd_problem.cpp
  contact_schedule.cpp
  foot_trajectory.cpp
  warm_start.cpp
  plan_interpolation.cpp
  mpc_worker.cpp)
if(STRIDER_WITH_IPOPT)
  strider_add_library(NAME mpc SRCS ${MPC_SRCS} mpc_solver.cpp DEPS strider::core PRIVATE_DEPS PkgConfig::IPOPT)
else()
  strider_add_library(NAME mpc SRCS ${MPC_SRCS} mpc_unavailable.cpp DEPS strider::core)
endif()
