// SPDX-License-Identifier: MIT
// One fixed-size record per control tick (RT -> log worker through an SPSC ring). log.csv holds the deterministic
// columns (the same seed and build give a byte-identical file); timing.csv the wall-clock ones
// (t, cycle, tick_us, wbc_us, planner_us, mpc_solve_ms). Columns of log.csv, in order:
//   t [s], cycle, mode (0 init 1 damping 2 stand 3 walk), faults (bit mask of core::FaultId),
//   est_x est_y est_z [m] (estimated base), roll pitch yaw [rad] (estimated torso),
//   com_x com_y com_z, com_ref_x com_ref_y com_ref_z [m],
//   lfoot_x lfoot_y lfoot_z, rfoot_x rfoot_y rfoot_z [m] (estimated soles), stance_l stance_r (0/1),
//   lfoot_ref_x lfoot_ref_y lfoot_ref_z, rfoot_ref_x rfoot_ref_y rfoot_ref_z [m],
//   fz_l fz_r [N] (WBC contact forces), mpc_seq, mpc_age [s], plan_seq, mpc_solved (0/1), mpc_iterations,
//   planner_ran (0/1), planner_iterations, planner_clearance [m], planner_safe (0/1), wbc_iterations, wbc_status,
//   true_x true_y true_z [m] (ground-truth base, sim only), true_com_x true_com_y true_com_z [m],
//   true_lfoot_x true_lfoot_y true_lfoot_z true_rfoot_x true_rfoot_y true_rfoot_z [m],
//   clearance [m] (robot-obstacle distance now, sim only), obstacles, o0_x o0_y o0_z, o1_x o1_y o1_z [m]
#pragma once

#include <array>
#include <cstdint>

#include "control/core/robot_dims.hpp"

namespace strider::firmware {

struct LogRecord {
  double t = 0.0;
  std::uint64_t cycle = 0;
  std::uint8_t mode = 0;
  std::uint64_t faults = 0;
  core::Vec3 est_base = core::Vec3::Zero();
  core::Vec3 rpy = core::Vec3::Zero();
  core::Vec3 com = core::Vec3::Zero();
  core::Vec3 com_ref = core::Vec3::Zero();
  std::array<core::Vec3, 2> foot{};
  std::array<std::uint8_t, 2> stance{};
  std::array<core::Vec3, 2> foot_ref{};
  std::array<double, 2> fz{};
  std::uint64_t mpc_seq = 0;
  double mpc_age = 0.0;
  std::uint32_t plan_seq = 0;
  std::uint8_t mpc_solved = 0;
  double mpc_solve_ms = 0.0;
  int mpc_iterations = 0;
  std::uint8_t planner_ran = 0;
  double planner_us = 0.0;
  int planner_iterations = 0;
  double planner_clearance = 0.0;
  std::uint8_t planner_safe = 1;
  double wbc_us = 0.0;
  int wbc_iterations = 0;
  int wbc_status = 0;
  double tick_us = 0.0;
  // Simulation ground truth (zeros on hardware).
  core::Vec3 true_base = core::Vec3::Zero();
  core::Vec3 true_com = core::Vec3::Zero();
  std::array<core::Vec3, 2> true_foot{};
  double clearance = 0.0;
  int obstacles = 0;
  std::array<core::Vec3, 2> obstacle{};
};

}  // namespace strider::firmware
