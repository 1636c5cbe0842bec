// SPDX-License-Identifier: MIT
// Configuration of the SRBD nonlinear MPC (paper Sec. IV-V): model constants, cost weights and Ipopt options.
#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "control/core/robot_dims.hpp"

namespace strider::mpc {

/// Cost weights. Every weight multiplies a squared norm summed over the nodes (node terms, k = 1..N) or over the
/// intervals (input terms, k = 0..N-1); see srbd_problem.hpp for the exact objective.
struct MpcWeights {
  // --- the paper's terms ---
  double com_height = 2.0e3;  ///< Lambda_CoM,z, eq. 14 [1/m^2]
  double foot_xy = 20.0;      ///< Lambda_c,xy, eq. 15, per contact point [1/m^2]; must be < foot_z
  double foot_z = 2.0e3;      ///< Lambda_c,z, eq. 15, per contact point [1/m^2]
  double com_acc = 2.0e-2;    ///< Lambda_rddot, eq. 16 [s^4/m^2]
  double force = 2.0e-6;      ///< Lambda_W, eq. 16, per contact point [1/N^2]
  double ang_vel = 2.0;       ///< Lambda_omega, eq. 16 [s^2/rad^2]
  // --- beyond the paper (control/mpc/FORMULATION.md says why) ---
  double ray_reg = 1.0e-4;     ///< on the null-space weight n . lambda of each point's 4 rays (no force effect) [1/N^2]
  /// Quaternion (x, y, z, w) toward upright with the plan's heading, q_ref = (0, 0, sin(yaw/2), cos(yaw/2)): the
  /// heading components z, w take `orientation`, the tilt components x, y (roll and pitch to first order) `tilt`.
  double orientation = 2.0e2;  ///< on (q_z - q_ref,z)^2 + (q_w - q_ref,w)^2 [-]
  double tilt = 2.0e2;         ///< on q_x^2 + q_y^2 [-]
  /// `tilt` in a solve whose input is marked open floor (MpcInput::open_floor: no obstacles around, so walking the
  /// controller's capture rules own the footholds, not the footstep planner) [-].
  double tilt_open_floor = 2.0e3;
  double com_xy = 5.0;         ///< weak CoM x-y reference: mid-point of the feet references [1/m^2]
};

/// The weight of the tilt components (q_x, q_y) in a solve, on the open floor or not. @rt safe
inline double TiltWeight(const MpcWeights& w, bool open_floor) noexcept {
  return open_floor ? w.tilt_open_floor : w.tilt;
}

/// The weight of quaternion component c (x, y, z, w) in the orientation term. @rt safe
inline double QuatWeight(const MpcWeights& w, int c, bool open_floor) noexcept {
  return c < 2 ? TiltWeight(w, open_floor) : w.orientation;
}

/// Ipopt options and the receding-horizon policy.
struct MpcSolverOptions {
  /// Iteration cap of a warm-started solve: above the most any solve of the paper's scenarios needs (9 in the ODE
  /// simulation), so that a cap is the exception; a capped iterate is still published when it meets the dynamics.
  int max_iter_warm = 15;
  int max_iter_cold = 100;  ///< iteration cap of a cold solve
  // Converged ("optimal", Solve_Succeeded): scaled NLP error <= tol, defects <= constr_viol_tol, complementarity
  // <= compl_inf_tol. Acceptable (the usual stop, Solved_To_Acceptable_Level): the first iterate with defects <=
  // acceptable_constr_viol_tol, complementarity <= 1e-2 (Ipopt's acceptable_compl_inf_tol) and dual infeasibility
  // <= acceptable_dual_inf_tol: a feasible plan, as far from optimal as one more receding-horizon solve corrects.
  double tol = 1e-2;                      ///< Ipopt `tol` (scaled NLP error)
  double compl_inf_tol = 1e-2;            ///< Ipopt `compl_inf_tol` (its 1e-4 lies below mu_init_warm: never met)
  double acceptable_tol = 1.0;            ///< Ipopt `acceptable_tol`
  double acceptable_dual_inf_tol = 1.0;   ///< Ipopt `acceptable_dual_inf_tol` (its default, 1e10, checks nothing)
  int acceptable_iter = 1;                ///< Ipopt `acceptable_iter` (consecutive acceptable iterates to stop)
  double constr_viol_tol = 1e-4;          ///< Ipopt `constr_viol_tol` (dynamics defects) [m, rad, m/s]
  /// Ipopt `acceptable_constr_viol_tol`; also the dynamics defect up to which an iterate stopped by a cap or budget
  /// is published (1 cm, 1 cm/s, 0.01 rad/s: fine for a plan replaced a few tens of ms later).
  double acceptable_constr_viol_tol = 1e-2;
  double mu_init_warm = 3e-3;     ///< Ipopt `mu_init` for warm starts (FORMULATION.md §2 has the measured sweep)
  double bound_push_warm = 1e-6;  ///< warm_start_bound_push / _frac / slack_bound_push / mult_bound_push
  /// Wall-clock budget per solve, checked by Ipopt once per iteration (intermediate callback) [s]. <= 0 disables
  /// (lockstep simulation: only the iteration caps bound the solve, which keeps it deterministic).
  double time_budget_s = 0.05;
  /// CPU-time limit per solve [s]: process CPU time (all threads, like Ipopt's `max_cpu_time`), checked once per
  /// iteration by the intermediate callback. <= 0 disables.
  double max_cpu_time_s = 0.06;
  /// A warm solve whose wall time exceeds this is "late" and treated as failed [s]. <= 0 disables.
  double late_after_s = 0.075;
  /// Budgets of a cold solve (start-up, or after K failures): it needs several times the warm iterations, and a
  /// late cold plan is still the best one available (it is time-stamped; the RT loop evaluates it at its own time).
  double time_budget_cold_s = 0.4;    ///< [s], <= 0 disables
  double max_cpu_time_cold_s = 0.5;   ///< [s], <= 0 disables
  int cold_start_after_failures = 3;  ///< K: consecutive failures after which the next solve starts cold
  double max_warm_shift_s = 0.6;      ///< an older previous solution is not used as warm start [s]
  std::string linear_solver = "mumps";
  // MUMPS (see FORMULATION.md for the measurements behind these defaults).
  int mumps_pivot_order = 0;        ///< ICNTL(7): 0 AMD, 2 AMF, 3 SCOTCH, 4 PORD, 5 METIS, 6 QAMD, 7 auto
  int mumps_permuting_scaling = 0;  ///< ICNTL(6): 0 none (Ipopt's default 7 costs ~8 ms of analysis per solve here)
  int mumps_scaling = 0;            ///< ICNTL(8): 0 none (Ipopt's default 77 = automatic)
  double mumps_pivtol = 1e-6;       ///< Ipopt `mumps_pivtol`
  int mumps_mem_percent = 100;      ///< Ipopt `mumps_mem_percent` (its default 1000 over-allocates every factorisation)
  int print_level = 0;              ///< Ipopt `print_level`
  bool print_timing_statistics = false;  ///< Ipopt `print_timing_statistics`
  bool fast_step_computation = true;     ///< Ipopt `fast_step_computation` (no residual check of the KKT solve)
  /// Further Ipopt options, applied last (tests: derivative_test, output_file, ...). Init-time data.
  std::vector<std::pair<std::string, std::string>> string_options;
  std::vector<std::pair<std::string, double>> numeric_options;
  std::vector<std::pair<std::string, int>> integer_options;
};

/// Lockstep / bus-paced time: no wall-clock budget, CPU-time limit or lateness check, only the iteration caps, so
/// the trajectory does not depend on the machine's speed.
inline void DisableWallClockBudgets(MpcSolverOptions* o) noexcept {
  o->time_budget_s = 0.0;
  o->max_cpu_time_s = 0.0;
  o->late_after_s = 0.0;
  o->time_budget_cold_s = 0.0;
  o->max_cpu_time_cold_s = 0.0;
}

/// Model constants and policy of the MPC. Validated by MpcSolver::Init (ConfigError names the field).
struct MpcConfig {
  double mass = 39.15;  ///< robot mass m [kg]
  /// Constant centroidal inertia in the body (torso) frame B [kg m^2]. The firmware computes it from the robot model
  /// in the nominal stance; until then this documented placeholder (DRACO3-sized, symmetric positive definite) is used.
  core::Mat3 inertia_B = (core::Mat3() << 3.6, 0, 0, 0, 3.3, 0, 0, 0, 0.75).finished();
  double gravity = 9.81;  ///< [m/s^2], along -z of W
  double dt = 0.075;      ///< node spacing T/N [s] (paper: T = 1.5 s, N = 20)
  double mu = 0.5;        ///< static friction coefficient of eq. 17
  /// Line-contact points (paper Fig. 1, N_v = 2) relative to the sole centre, in the contact frame S (x = heading,
  /// z = normal) [m]. The two feet's lines are not parallel: the left foot's runs from rear-outer to front-inner, the
  /// right foot's mirrors it.
  std::array<std::array<core::Vec3, core::kMpcPointsPerFoot>, core::kNumFeet> point_offset_S = {{
      {{core::Vec3(0.08, -0.03, 0.0), core::Vec3(-0.08, 0.03, 0.0)}},
      {{core::Vec3(0.08, 0.03, 0.0), core::Vec3(-0.08, -0.03, 0.0)}},
  }};
  /// Free footholds stay within this x-y distance of the plan's contact [m] (variable bounds, no KKT rows): the MPC
  /// still adapts steps after a push (paper Fig. 3: about +0.1 m) but cannot undo the planner's obstacle clearance
  /// (d_th = 0.2 m). <= 0 disables the box.
  double foothold_box_m = 0.15;
  double foothold_box_min_m = 0.02;  ///< the box at touchdown [m] ...
  double foothold_reach_mps = 0.8;   ///< ... growing this fast with the time to touchdown, up to foothold_box_m
  double com_height = 0.70;  ///< r_z,ref of eq. 14 above the mean sole height of the references [m]
  MpcWeights weights;
  MpcSolverOptions solver;
};

/// Throws core::ConfigError naming the first invalid field and its allowed range. @rt init-only
void ValidateConfig(const MpcConfig& config);

}  // namespace strider::mpc
