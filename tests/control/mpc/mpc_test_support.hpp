// SPDX-License-Identifier: MIT
// Shared fixtures of the MPC tests: a forward-walking ContactPlan, a standing SRBD state and the test configuration.
#pragma once

#include <cmath>
#include <limits>

#include "control/core/messages/contact_plan.hpp"
#include "control/mpc/mpc_config.hpp"
#include "control/mpc/mpc_input.hpp"

namespace strider::mpc::test {

/// Forward walk (DESIGN.md §6 scenario semantics): initial stance L0 at (0, +w/2), R0 at (0, -w/2); footstep n
/// = 1..steps alternates L, R, L, ... at x = n * step_length (so each foot advances 2 step lengths per stride, the
/// first one step); the swing of step n lifts off at t_start + (n-1) step_time and lands swing_time later; one closing
/// step brings the trailing foot beside the last one. Contacts sorted by touchdown.
inline core::ContactPlan MakeWalkPlan(int steps, double step_length = 0.2, double width = 0.2, double step_time = 0.75,
                                      double swing_time = 0.6, double t_start = 0.5, double swing_height = 0.08) {
  core::ContactPlan plan;
  plan.seq = 1;
  plan.swing_height = swing_height;
  const double inf = std::numeric_limits<double>::infinity();
  // index of the latest contact of each foot
  int latest[2] = {0, 1};
  plan.contact[0] = {core::kLeft, core::Vec3(0, 0.5 * width, 0), 0.0, -inf, inf};
  plan.contact[1] = {core::kRight, core::Vec3(0, -0.5 * width, 0), 0.0, -inf, inf};
  plan.count = 2;
  const int total = steps + 1;  // + closing step
  for (int n = 1; n <= total; ++n) {
    const int foot = (n % 2 == 1) ? core::kLeft : core::kRight;
    const double lo = t_start + (n - 1) * step_time;
    const double x = n <= steps ? n * step_length : steps * step_length;
    core::Contact& prev = plan.contact[static_cast<std::size_t>(latest[foot])];
    prev.t_liftoff = lo;
    core::Contact c;
    c.foot = static_cast<std::uint8_t>(foot);
    c.p_WS = core::Vec3(x, foot == core::kLeft ? 0.5 * width : -0.5 * width, 0.0);
    c.yaw = 0.0;
    c.t_touchdown = lo + swing_time;
    c.t_liftoff = inf;
    latest[foot] = plan.count;
    plan.contact[static_cast<std::size_t>(plan.count++)] = c;
  }
  return plan;
}

/// Standing still on the plan's initial contacts at the configured CoM height.
inline SrbdState StandingState(const core::ContactPlan& plan, const MpcConfig& cfg, double t = 0.0) {
  SrbdState s;
  s.t = t;
  s.p_foot[0] = plan.contact[0].p_WS;
  s.p_foot[1] = plan.contact[1].p_WS;
  s.r = 0.5 * (s.p_foot[0] + s.p_foot[1]) + core::Vec3(0, 0, cfg.com_height);
  return s;
}

/// The library defaults, with the solver time limits disabled so that results are deterministic (lockstep).
inline MpcConfig DeterministicConfig() {
  MpcConfig cfg;
  DisableWallClockBudgets(&cfg.solver);  // the cold-start budgets too: under qemu-aarch64 a cold solve runs ~10x slower
  return cfg;
}

/// The solver options this project used before its timing change set (side-by-side benchmarks in one run): a 30
/// iteration cap, tol 1e-3 with Ipopt's compl_inf_tol (never met: no solve ended optimal), acceptable at a scaled
/// error of 1e-2 with no dual-infeasibility limit, mu_init 1e-3 for warm starts, Ipopt's gradient-based scaling. The
/// warm-start and Ipopt-timer changes of that set are not options: both sides have them.
inline void UsePreviousSolverOptions(MpcConfig* cfg) {
  MpcSolverOptions& s = cfg->solver;
  s.max_iter_warm = 30;
  s.tol = 1e-3;
  s.compl_inf_tol = 1e-4;
  s.acceptable_tol = 1e-2;
  s.acceptable_dual_inf_tol = 1e10;
  s.mu_init_warm = 1e-3;
  s.string_options.emplace_back("nlp_scaling_method", "gradient-based");
}

}  // namespace strider::mpc::test
