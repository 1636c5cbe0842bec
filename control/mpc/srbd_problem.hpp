// SPDX-License-Identifier: MIT
// The SRBD optimal control problem of paper eq. 22 as a sparse NLP (no solver dependency): variable layout, bounds,
// objective, constraints and their exact sparse derivatives (hand-written, checked against finite differences).
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "control/core/robot_dims.hpp"
#include "control/mpc/mpc_config.hpp"

namespace strider::mpc {

// Transcription (equivalent to paper eq. 8-22, see DESIGN notes in the .cpp):
//
// Per node k = 0..N (state, 25 values)          Per interval k = 0..N-1 (input, 22 values)
//   r      CoM position, W            3           a_i        sole acceleration of foot i, W        2 x 3
//   q      quat_WB (x y z w)          4           lambda_ijr friction-pyramid ray weights >= 0     2 x 2 x 4
//   p_i    sole centre of foot i, W   2 x 3       (force of point j of foot i: W_ij = E_i lambda_ij, eq. 17)
//   v      CoM velocity, W            3
//   w      angular velocity, body B   3
//   pd_i   sole velocity of foot i, W 2 x 3
//
// Rows of interval k (25, equalities, ordered like the state of node k+1):
//   r_{k+1} = r_k + dt v_k + dt^2/2 rdd_k          rdd_k = sum W / m + g            (eq. 8, exact ZOH integration)
//   q_{k+1} = q_k (x) h(dt/4 (w_k + w_{k+1}))      unit-preserving midpoint update
//   p_{i,k+1} = p_{i,k} + dt pd_{i,k} + dt^2/2 a_{i,k}
//   v_{k+1} = v_k + dt rdd_k
//   w_{k+1} = w_k + dt I^-1 (R_k^T tau_k - w_k x I w_k)   tau_k = sum_ij (p_i + D_ij - r_k) x W_ij   (eq. 8)
//   pd_{i,k+1} = pd_{i,k} + dt a_{i,k}
// Bounds: x_0 fixed to the measured state (eq. 22 closed loop); lambda >= 0 (eq. 17); lambda = 0 on swinging feet
// (eq. 18); pd_i = 0 at nodes adjacent to a stance interval of foot i (eq. 22f).
class SrbdProblem {
 public:
  static constexpr int kN = core::kMpcIntervals;
  static constexpr int kNx = 25;
  static constexpr int kNu = 22;
  static constexpr int kStride = kNx + kNu;
  static constexpr int kNumVars = kStride * kN + kNx;
  static constexpr int kNumRows = kNx * kN;
  static constexpr int kRays = 4;
  static constexpr int kLamPerFoot = core::kMpcPointsPerFoot * kRays;
  // Offsets inside a node state.
  static constexpr int kR = 0, kQ = 3, kP = 7, kV = 13, kW = 16, kPd = 19;
  // Offsets inside an interval input.
  static constexpr int kA = 0, kLam = 6;

  static constexpr int X(int k) { return k * kStride; }            ///< first variable of node k
  static constexpr int U(int k) { return k * kStride + kNx; }      ///< first variable of interval k
  static constexpr int Lam(int i, int j, int r) { return kLam + kLamPerFoot * i + kRays * j + r; }

  using Rays = Eigen::Matrix<double, 3, kRays>;

  /// Schedule-dependent data of one interval.
  struct IntervalParams {
    std::array<bool, core::kNumFeet> stance{};  ///< foot may push over this interval (else eq. 18)
    std::array<Rays, core::kNumFeet> ray_W{};   ///< columns: edges (+-mu, +-mu, 1) of the pyramid, rotated by the yaw
    /// Line-contact point offsets D_ij from the sole centre, W [m] (rigid foot, eq. 19).
    std::array<std::array<core::Vec3, core::kMpcPointsPerFoot>, core::kNumFeet> offset_W{};
  };
  /// References and fixed-velocity flags of one node.
  struct NodeParams {
    std::array<bool, core::kNumFeet> foot_fixed{};  ///< sole velocity fixed to zero (eq. 22f)
    std::array<core::Vec3, core::kNumFeet> p_ref{};  ///< sole reference (contact or swing reference), W [m]
    double com_z_ref = 0.7;                          ///< r_z,ref of eq. 14 [m]
    Eigen::Vector2d com_xy_ref = Eigen::Vector2d::Zero();  ///< weak x-y reference (mid-feet) [m]
    Eigen::Vector4d quat_ref = Eigen::Vector4d(0, 0, 0, 1);  ///< upright with the plan's heading
  };
  struct Params {
    std::array<double, kNx> x0{};  ///< measured state in the node layout (w in B)
    std::array<IntervalParams, kN> interval{};
    std::array<NodeParams, kN + 1> node{};
    std::array<std::array<bool, core::kNumFeet>, kN + 1> stance_at{};  ///< interval flags + the virtual one after N
  };

  /// Sizes the sparsity patterns (allocates). ValidateConfig(config) must have passed. @rt init-only
  void Init(const MpcConfig& config);

  Params& params() noexcept { return params_; }
  const Params& params() const noexcept { return params_; }
  const MpcConfig& config() const noexcept { return cfg_; }
  int nnz_jac() const noexcept { return static_cast<int>(jac_rows_.size()); }
  int nnz_hess() const noexcept { return static_cast<int>(hess_rows_.size()); }

  /// Variable bounds from params() (fixed variables have x_l == x_u). Arrays of kNumVars. @rt worker
  void Bounds(double* x_l, double* x_u) const noexcept;
  /// Objective (22a) at x (kNumVars). @rt worker
  double Objective(const double* x) const noexcept;
  /// Objective gradient (kNumVars). @rt worker
  void Gradient(const double* x, double* grad) const noexcept;
  /// Constraint residuals (kNumRows), zero at a feasible point. @rt worker
  void Constraints(const double* x, double* g) const noexcept;
  /// Jacobian structure (nnz_jac() entries, 0-based, no duplicates). @rt worker
  void JacobianStructure(int* rows, int* cols) const noexcept;
  /// Jacobian values at x in the order of JacobianStructure. @rt worker
  void JacobianValues(const double* x, double* values) const noexcept;
  /// Lower triangle (row >= col) of the Lagrangian Hessian, no duplicates. @rt worker
  void HessianStructure(int* rows, int* cols) const noexcept;
  /// Values of obj_factor * Hess f + sum_i mult_i Hess g_i at x. @rt worker
  void HessianValues(const double* x, double obj_factor, const double* mult, double* values) const noexcept;

  /// Contact forces W_ij = E_i lambda_ij of interval k from x, W [N]. @rt safe
  core::Vec3 PointForce(const double* x, int k, int foot, int point) const noexcept;

 private:
  template <class Sink>
  void EmitJacobian(const double* x, Sink& sink) const;
  template <class Sink>
  void EmitHessian(const double* x, double obj_factor, const double* mult, Sink& sink) const;

  MpcConfig cfg_;
  core::Mat3 inertia_ = core::Mat3::Identity();
  core::Mat3 inertia_inv_ = core::Mat3::Identity();
  Params params_;
  // Unique sorted patterns and the map from emission order to unique slot.
  std::vector<int> jac_rows_, jac_cols_, jac_slot_;
  std::vector<int> hess_rows_, hess_cols_, hess_slot_;
};

}  // namespace strider::mpc
