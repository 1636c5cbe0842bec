// SPDX-License-Identifier: MIT
// Whole-body controller: one QP per control tick over the knee-reduced joint accelerations and the sole-corner
// contact forces; torques are recovered from the floating-base dynamics. Outputs the driver impedance command.
#pragma once

#include <array>
#include <cstdint>

#include "control/core/messages/joint_io.hpp"
#include "control/core/robot_dims.hpp"
#include "control/core/status.hpp"
#include "control/model/knee_coupling.hpp"
#include "control/model/robot_model.hpp"
#include "control/wbc/qp_solver.hpp"

namespace strider::wbc {

inline constexpr int kWbcMaxVars = core::kNvReduced + core::kNumFeet * core::kWbcPointsPerFoot * 3;  // 55
inline constexpr int kWbcMaxEq = 6 + 6 * core::kNumFeet;                                              // 18
inline constexpr int kWbcMaxIneq = 5 * core::kNumFeet * core::kWbcPointsPerFoot + core::kNumActuated;  // 65
// The QP of this size is compiled once, in whole_body_controller.cpp.
extern template class QpSolver<kWbcMaxVars, kWbcMaxEq, kWbcMaxIneq>;

/// Task gains: desired acceleration = a_ref + kp (x_ref - x) + kd (v_ref - v).
struct TaskGains {
  core::Vec3 kp = core::Vec3::Constant(50.0);
  core::Vec3 kd = core::Vec3::Constant(10.0);
};

/// The WBC's QP settings: warm started from the previous tick's working set (the problem changes little from tick
/// to tick; a contact switch changes its size and starts cold), at most 60 active-set changes per tick. The cap is
/// taken from the measured distribution (obstacles_short, 10 runs, cold start: p99 <= 28 per walking run, max 47
/// outside a fall, 109 while falling; warm: see README) and bounds the QP's work per tick: ~30 us fixed part +
/// ~2-3 us per change at n = 55 on the development VM (BM_WbcQpHard).
inline QpSolverConfig DefaultWbcQpConfig() noexcept {
  QpSolverConfig c;
  c.max_iterations = 60;
  c.warm_start = true;
  return c;
}

/// Per-tick QP counters since Init (allocation-free: the iteration histogram has fixed bins).
struct WbcStats {
  static constexpr int kIterationBins = 256;  ///< bins 0..254 exact, 255 = 255 or more
  std::uint64_t solves = 0;        ///< QP solves (Step calls that built a problem)
  std::uint64_t warm_started = 0;  ///< of those, warm started from the previous working set
  std::uint64_t capped = 0;        ///< stopped at qp.max_iterations
  std::uint64_t capped_used = 0;   ///< capped, iterate within capped_accept_violation: commanded
  std::uint64_t capped_held = 0;   ///< capped, iterate rejected: Step returned kIterationLimit (caller holds)
  std::uint64_t failed = 0;        ///< any other non-kOk QP status
  int max_iterations_seen = 0;
  double max_violation_used = 0.0;  ///< largest violation of a capped iterate that was commanded
  std::array<std::uint64_t, kIterationBins> iterations{};
  /// Smallest k such that at least a fraction p of the solves took <= k iterations (0 without solves).
  int IterationsQuantile(double p) const noexcept {
    if (solves == 0) return 0;
    const double target = p * static_cast<double>(solves);
    std::uint64_t acc = 0;
    for (int k = 0; k < kIterationBins; ++k) {
      acc += iterations[static_cast<std::size_t>(k)];
      if (static_cast<double>(acc) >= target) return k;
    }
    return kIterationBins - 1;
  }
};

struct WbcConfig {
  // Frames (model frame indices, resolved at init by the caller).
  int left_sole_frame = -1;
  int right_sole_frame = -1;
  int torso_frame = -1;
  /// Sole-corner contact points in the sole frame [m] (x forward, y left): a rectangle inside the foot box.
  std::array<core::Vec3, core::kWbcPointsPerFoot> corners = {core::Vec3(0.10, 0.045, 0), core::Vec3(0.10, -0.045, 0),
                                                             core::Vec3(-0.10, 0.045, 0), core::Vec3(-0.10, -0.045, 0)};
  double mu = 0.5;          ///< friction coefficient (pyramid)
  double fz_min = 2.0;      ///< minimum normal force per corner in stance [N]
  double fz_max = 600.0;    ///< maximum normal force per corner [N]
  core::ActuatedVector tau_limit = core::ActuatedVector::Constant(50.0);  ///< [N m]
  /// Joint velocity limits [rad/s]: the QP bounds qdd so that |qd + qdd h| <= fraction x limit over the horizon h.
  core::ActuatedVector qd_limit = core::ActuatedVector::Constant(10.0);
  double velocity_limit_fraction = 0.9;
  double velocity_horizon_s = 0.02;

  // Task weights (cost = sum w |J a + Jdot v - a_des|^2).
  double w_com = 100.0;
  core::Vec3 w_com_axes = core::Vec3(1.0, 1.0, 1.0);
  double w_base_ori = 60.0;
  double w_swing_pos = 300.0;
  double w_swing_ori = 60.0;
  double w_force = 2e-3;     ///< per-foot total force tracking [1/N^2 scale]
  double w_moment = 2e-2;    ///< per-foot moment tracking about the sole centre
  double w_posture = 1.0;
  double w_arm_posture = 20.0;  ///< arms and neck: holds them near the posture
  double w_angular_momentum = 0.5;  ///< damps centroidal angular momentum
  double reg_qdd = 1e-4;
  double reg_force = 1e-6;

  TaskGains com{core::Vec3(60, 60, 80), core::Vec3(14, 14, 16)};
  TaskGains base_ori{core::Vec3(120, 120, 60), core::Vec3(20, 20, 12)};
  TaskGains swing_pos{core::Vec3(500, 500, 600), core::Vec3(45, 45, 50)};
  TaskGains swing_ori{core::Vec3(200, 200, 200), core::Vec3(25, 25, 25)};
  double posture_kp = 80.0;
  double posture_kd = 12.0;
  double angular_momentum_kd = 4.0;
  double stance_damping = 20.0;  ///< stance foot velocity damping in the contact constraint [1/s]

  // Joint command: q_des/qd_des integrate the QP accelerations and leak toward the measurement.
  core::ActuatedVector kp_stance = core::ActuatedVector::Constant(60.0);
  core::ActuatedVector kd_stance = core::ActuatedVector::Constant(2.0);
  core::ActuatedVector kp_swing = core::ActuatedVector::Constant(60.0);
  core::ActuatedVector kd_swing = core::ActuatedVector::Constant(2.0);
  double integrator_vel_leak_hz = 2.0;
  double integrator_pos_leak_hz = 2.0;
  double integrator_max_pos_err = 0.2;  ///< [rad]
  double dt = 0.001;                    ///< control period [s]
  /// A QP stopped at qp.max_iterations is commanded when its iterate (dual feasible, exact on the equalities: the
  /// dynamics and the stance feet) violates no inequality by more than this, in the solver's normalised units (N for
  /// the force rows, rad/s^2 for the velocity-limit bounds); otherwise Step returns kIterationLimit and the caller
  /// holds its previous command. Either way the next tick's QP continues from the capped working set.
  double capped_accept_violation = 1e-3;
  QpSolverConfig qp = DefaultWbcQpConfig();
};

/// References for one tick, all in the world frame.
struct WbcReference {
  core::Vec3 com_pos = core::Vec3::Zero();
  core::Vec3 com_vel = core::Vec3::Zero();
  core::Vec3 com_acc = core::Vec3::Zero();
  core::Quat base_ori = core::Quat::Identity();  ///< torso orientation
  core::Vec3 base_w = core::Vec3::Zero();        ///< world frame [rad/s]
  core::Vec3 base_wdot = core::Vec3::Zero();
  std::array<bool, core::kNumFeet> stance{true, true};
  std::array<core::Vec3, core::kNumFeet> foot_pos{};   ///< swing feet: sole centre trajectory
  std::array<core::Vec3, core::kNumFeet> foot_vel{};
  std::array<core::Vec3, core::kNumFeet> foot_acc{};
  std::array<double, core::kNumFeet> foot_yaw{};       ///< swing feet: target heading (sole flat)
  std::array<core::Vec3, core::kNumFeet> force{};      ///< stance feet: total contact force reference [N]
  std::array<core::Vec3, core::kNumFeet> moment{};     ///< stance feet: moment about the sole centre [N m]
  core::ActuatedVector posture = core::ActuatedVector::Zero();  ///< joint posture [rad]
  double force_weight_scale = 1.0;  ///< 0 = ignore the force references (e.g. no MPC plan yet)
};

struct WbcOutput {
  core::JointCommandSet cmd;
  core::ReducedVector qdd = core::ReducedVector::Zero();
  core::ActuatedVector tau = core::ActuatedVector::Zero();
  std::array<core::Vec3, core::kNumFeet> foot_force{};  ///< solved total force per foot [N]
  /// Solved force at each sole corner (WbcConfig::corners), world frame [N]; zero for a swing foot.
  std::array<std::array<core::Vec3, core::kWbcPointsPerFoot>, core::kNumFeet> corner_force{};
  int qp_iterations = 0;
  core::Status qp_status = core::Status::kNotInitialised;
  bool qp_warm_started = false;
  bool qp_capped = false;      ///< the QP stopped at its cap (see WbcConfig::capped_accept_violation)
  double qp_violation = 0.0;   ///< capped: the iterate's largest normalised violation
};

/// @rt safe after Init: fixed-size workspaces, bounded QP iterations.
class WholeBodyController {
 public:
  using Qp = QpSolver<kWbcMaxVars, kWbcMaxEq, kWbcMaxIneq>;

  /// @rt init-only
  core::Status Init(const WbcConfig& config);
  /// Resets the joint-command integrator to the measured joints (call on mode entry). @rt safe
  void ResetIntegrator(const core::ActuatedVector& q, const core::ActuatedVector& qd) noexcept;

  /// One tick. `data` (the model's workspace) must be Update()d with the estimated (q, v). q/qd: measured actuated
  /// joints.
  /// On a QP failure the output keeps the previous accelerations' integrator and returns the QP status.
  core::Status Step(model::RobotData& data, const WbcReference& ref, const core::ActuatedVector& q,
                    const core::ActuatedVector& qd, WbcOutput* out) noexcept;

  const WbcConfig& config() const noexcept { return cfg_; }
  /// QP counters since Init. @rt safe
  const WbcStats& stats() const noexcept { return stats_; }

 private:
  using Problem = Qp::Problem;
  using Solution = Qp::Solution;
  // Adds w |A qdd - b|^2 to the objective (A acts on the joint accelerations only).
  template <int Rows>
  void AddAccelerationTask(const Eigen::Matrix<double, Rows, core::kNvReduced>& A,
                           const Eigen::Matrix<double, Rows, 1>& b, const Eigen::Matrix<double, Rows, 1>& w) noexcept;

  WbcConfig cfg_;
  bool ok_ = false;
  Qp qp_;
  Problem prob_;
  Solution sol_;
  model::MatrixNv M_;
  model::MatrixNr M_r_;
  model::Matrix6xNv J_;
  model::Matrix3xNv Jc_;
  std::array<model::Matrix6xNr, core::kNumFeet> J_sole_{};
  model::Matrix6xNr J_torso_;
  model::Matrix3xNr J_com_;
  model::Matrix6xNr A_G_;
  std::array<std::array<Eigen::Matrix<double, 3, core::kNvReduced>, core::kWbcPointsPerFoot>, core::kNumFeet> J_corner_{};
  core::ActuatedVector q_des_ = core::ActuatedVector::Zero();
  core::ActuatedVector qd_des_ = core::ActuatedVector::Zero();
  bool integrator_ok_ = false;
  WbcStats stats_;
};

}  // namespace strider::wbc
