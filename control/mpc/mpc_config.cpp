// SPDX-License-Identifier: MIT
// Validation of the MPC configuration (init time; throws core::ConfigError naming the field).
#include "control/mpc/mpc_config.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

#include "control/core/status.hpp"

namespace strider::mpc {

namespace {

void Require(bool ok, const char* field, const char* range) {
  if (ok) return;
  std::ostringstream os;
  os << "mpc config: " << field << " must be " << range;
  throw core::ConfigError(os.str());
}

bool Pos(double v) { return std::isfinite(v) && v > 0.0; }
bool NonNeg(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

void ValidateConfig(const MpcConfig& c) {
  Require(Pos(c.mass) && c.mass < 1e4, "mass", "in (0, 1e4) kg");
  Require(c.inertia_B.allFinite() && (c.inertia_B - c.inertia_B.transpose()).norm() <= 1e-9 * c.inertia_B.norm(),
          "inertia_B", "finite and symmetric");
  const Eigen::SelfAdjointEigenSolver<core::Mat3> es(c.inertia_B);
  Require(es.eigenvalues().minCoeff() > 1e-6, "inertia_B", "positive definite (eigenvalues > 1e-6 kg m^2)");
  Require(Pos(c.gravity) && c.gravity < 100.0, "gravity", "in (0, 100) m/s^2");
  Require(Pos(c.dt) && c.dt <= 0.5, "dt", "in (0, 0.5] s");
  Require(Pos(c.mu) && c.mu <= 2.0, "mu", "in (0, 2]");
  for (const auto& foot : c.point_offset_S)
    for (const auto& d : foot) Require(d.allFinite() && d.norm() < 0.5, "point_offset_S", "finite, |d| < 0.5 m");
  Require(Pos(c.com_height) && c.com_height < 3.0, "com_height", "in (0, 3) m");
  Require(std::isfinite(c.foothold_box_m) && c.foothold_box_m < 2.0, "foothold_box_m", "finite, < 2 m (<= 0 disables)");
  Require(std::isfinite(c.foothold_box_min_m) && c.foothold_box_min_m >= 0.0 && c.foothold_box_min_m < 2.0,
          "foothold_box_min_m", "in [0, 2) m");
  Require(std::isfinite(c.foothold_reach_mps) && c.foothold_reach_mps >= 0.0 && c.foothold_reach_mps < 10.0,
          "foothold_reach_mps", "in [0, 10) m/s");
  const MpcWeights& w = c.weights;
  Require(NonNeg(w.com_height), "weights.com_height", ">= 0");
  Require(NonNeg(w.foot_xy), "weights.foot_xy", ">= 0");
  Require(NonNeg(w.foot_z) && w.foot_z > w.foot_xy, "weights.foot_z", "> weights.foot_xy (paper eq. 15)");
  Require(NonNeg(w.com_acc), "weights.com_acc", ">= 0");
  Require(Pos(w.force), "weights.force", "> 0 (with ray_reg it makes the ray Hessian positive definite)");
  Require(NonNeg(w.ang_vel), "weights.ang_vel", ">= 0");
  Require(Pos(w.ray_reg), "weights.ray_reg", "> 0 (null space of the 4 rays: the KKT is singular without it)");
  Require(NonNeg(w.orientation), "weights.orientation", ">= 0");
  Require(NonNeg(w.tilt), "weights.tilt", ">= 0");
  Require(NonNeg(w.tilt_open_floor), "weights.tilt_open_floor", ">= 0");
  Require(NonNeg(w.com_xy), "weights.com_xy", ">= 0");
  const MpcSolverOptions& s = c.solver;
  Require(s.max_iter_warm >= 0 && s.max_iter_warm <= 10000, "solver.max_iter_warm", "in [0, 10000]");
  Require(s.max_iter_cold >= 0 && s.max_iter_cold <= 10000, "solver.max_iter_cold", "in [0, 10000]");
  Require(Pos(s.tol), "solver.tol", "> 0");
  Require(Pos(s.compl_inf_tol), "solver.compl_inf_tol", "> 0");
  Require(Pos(s.acceptable_tol), "solver.acceptable_tol", "> 0");
  Require(Pos(s.acceptable_dual_inf_tol), "solver.acceptable_dual_inf_tol", "> 0");
  Require(s.acceptable_iter >= 0, "solver.acceptable_iter", ">= 0");
  Require(Pos(s.constr_viol_tol), "solver.constr_viol_tol", "> 0");
  Require(Pos(s.acceptable_constr_viol_tol), "solver.acceptable_constr_viol_tol", "> 0");
  Require(Pos(s.mu_init_warm), "solver.mu_init_warm", "> 0");
  Require(Pos(s.bound_push_warm) && s.bound_push_warm < 0.5, "solver.bound_push_warm", "in (0, 0.5)");
  Require(std::isfinite(s.time_budget_s), "solver.time_budget_s", "finite (<= 0 disables)");
  Require(std::isfinite(s.max_cpu_time_s), "solver.max_cpu_time_s", "finite (<= 0 disables)");
  Require(std::isfinite(s.late_after_s), "solver.late_after_s", "finite (<= 0 disables)");
  Require(std::isfinite(s.time_budget_cold_s), "solver.time_budget_cold_s", "finite (<= 0 disables)");
  Require(std::isfinite(s.max_cpu_time_cold_s), "solver.max_cpu_time_cold_s", "finite (<= 0 disables)");
  Require(s.cold_start_after_failures >= 1, "solver.cold_start_after_failures", ">= 1");
  Require(NonNeg(s.max_warm_shift_s), "solver.max_warm_shift_s", ">= 0");
  Require(!s.linear_solver.empty(), "solver.linear_solver", "an Ipopt linear solver name");
  Require(s.mumps_pivot_order >= 0 && s.mumps_pivot_order <= 7 && s.mumps_pivot_order != 1, "solver.mumps_pivot_order",
          "0, 2..7");
  Require(s.mumps_permuting_scaling >= 0 && s.mumps_permuting_scaling <= 7, "solver.mumps_permuting_scaling",
          "in [0, 7]");
  Require(s.mumps_scaling >= -2 && s.mumps_scaling <= 77, "solver.mumps_scaling", "in [-2, 77]");
  Require(s.mumps_pivtol >= 0.0 && s.mumps_pivtol <= 1.0, "solver.mumps_pivtol", "in [0, 1]");
  Require(s.mumps_mem_percent >= 0, "solver.mumps_mem_percent", ">= 0");
  Require(s.print_level >= 0 && s.print_level <= 12, "solver.print_level", "in [0, 12]");
}

}  // namespace strider::mpc
