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

// Transcription, equivalent to paper eq. 8-22 (the equivalence is argued in control/mpc/FORMULATION.md):
//
// Per node k = 0..N (body state, 13)          Per interval k = 0..N-1 (input, 16)
//   r   CoM position, W              3           lambda_ijr >= 0   friction-pyramid ray weights, 2 feet x 2 points x 4
//   q   quat_WB (x y z w)            4           (point force W_ij = E_i lambda_ij, its cone IS eq. 17)
//   v   CoM velocity, W              3
//   w   angular velocity, W          3
// Per foothold slot s = 0..7 (4 per foot): F_s, the sole centre of one contact of the plan, W (3).
//
// Rows of interval k (13 equalities, ordered like the node state):
//   r_{k+1} = r_k + dt v_k + dt^2/2 rdd_k            rdd_k = sum W / m + g     (eq. 8; exact for piecewise-constant
//   q_{k+1} = h(dt/4 (w_k + w_{k+1})) (x) q_k        unit-preserving midpoint   forces, the paper's eq. 22b is Euler)
//   v_{k+1} = v_k + dt rdd_k
//   w_{k+1} = w_k + dt I_k^-1 (tau_k - w_k x I_k w_k)   tau_k = sum_ij (F_s(i,k) + D_ij - r_k) x W_ij   (eq. 8)
// with I_k the constant centroidal inertia of eq. 8 expressed in W along the plan's heading of interval k.
// Contacts: foot i pushes over interval k only in stance (eq. 18: lambda = 0 otherwise), through the foothold F_s(i,k)
// of its current contact; the two points sit at fixed offsets D_ij (rigid foot, eq. 19) and the sole does not move
// during a contact (zero contact velocity, eq. 22f), both by construction. Bounds: node 0 fixed to the measured state;
// lambda >= 0; footholds of contacts already on the ground fixed to the measured sole position.
class SrbdProblem {
 public:
  static constexpr int kN = core::kMpcIntervals;
  static constexpr int kNx = 13;
  static constexpr int kNu = 16;
  static constexpr int kStride = kNx + kNu;
  static constexpr int kSlotsPerFoot = 4;
  static constexpr int kSlots = kSlotsPerFoot * core::kNumFeet;
  static constexpr int kNumBodyVars = kStride * kN + kNx;
  static constexpr int kNumVars = kNumBodyVars + 3 * kSlots;
  static constexpr int kNumRows = kNx * kN;
  static constexpr int kRays = 4;
  static constexpr int kLamPerFoot = core::kMpcPointsPerFoot * kRays;
  // Offsets inside a node state / an interval input.
  static constexpr int kR = 0, kQ = 3, kV = 7, kW = 10;

  static constexpr int X(int k) { return k * kStride; }           ///< first variable of node k
  static constexpr int U(int k) { return k * kStride + kNx; }     ///< first variable (ray weight) of interval k
  static constexpr int F(int s) { return kNumBodyVars + 3 * s; }  ///< first variable of foothold slot s
  static constexpr int Lam(int i, int j, int r) { return kLamPerFoot * i + kRays * j + r; }

  using Rays = Eigen::Matrix<double, 3, kRays>;

  /// Schedule-dependent data of one interval.
  struct IntervalParams {
    std::array<bool, core::kNumFeet> stance{};       ///< foot may push over this interval (else eq. 18)
    std::array<int, core::kNumFeet> slot{{-1, -1}};  ///< foothold slot of the foot's contact (stance only)
    std::array<Rays, core::kNumFeet> ray_W{};  ///< columns: edges (+-mu, +-mu, 1) of the pyramid, rotated by the yaw
    /// Line-contact point offsets D_ij from the sole centre, W [m] (rigid foot, eq. 19).
    std::array<std::array<core::Vec3, core::kMpcPointsPerFoot>, core::kNumFeet> offset_W{};
    core::Mat3 inertia_W = core::Mat3::Identity();  ///< I of eq. 8 in W (plan heading) [kg m^2]
    core::Mat3 inertia_W_inv = core::Mat3::Identity();
  };
  /// References of one node.
  struct NodeParams {
    double com_z_ref = 0.7;                                  ///< r_z,ref of eq. 14 [m]
    Eigen::Vector2d com_xy_ref = Eigen::Vector2d::Zero();    ///< weak x-y reference (mid-feet) [m]
    Eigen::Vector4d quat_ref = Eigen::Vector4d(0, 0, 0, 1);  ///< upright with the plan's heading
  };
  /// One foothold slot: a contact of the plan that is in stance somewhere in the horizon.
  struct SlotParams {
    bool used = false;   ///< unused slots are fixed (removed by Ipopt)
    bool fixed = false;  ///< the foot is already on it (or about to be): value = measured
    int contact = -1;    ///< index into ContactPlan::contact
    int foot = 0;
    core::Vec3 value = core::Vec3::Zero();  ///< fixed value, or the initial guess [m]
    core::Vec3 ref = core::Vec3::Zero();    ///< the plan's p_WS (eq. 15 reference) [m]
    double nodes = 0.0;  ///< number of nodes 1..N in stance on this contact (eq. 15 is summed over nodes), >= 1
    double box = 0.0;    ///< free slots: x-y half-width of the foothold bound around ref [m] (0: unbounded)
  };
  struct Params {
    std::array<double, kNx> x0{};  ///< measured body state in the node layout (w in W)
    std::array<IntervalParams, kN> interval{};
    std::array<NodeParams, kN + 1> node{};
    std::array<SlotParams, kSlots> slot{};
    bool open_floor = false;  ///< the tilt terms take weights.tilt_open_floor (MpcInput::open_floor)
  };

  /// Sizes the body sparsity pattern and the slot-pattern capacity (allocates). ValidateConfig(config) must have
  /// passed. @rt init-only
  void Init(const MpcConfig& config);

  /// Per-solve data (x0, schedule, references). @rt worker
  Params& params() noexcept { return params_; }
  const Params& params() const noexcept { return params_; }
  const MpcConfig& config() const noexcept { return cfg_; }

  /// Builds the schedule-dependent part of the sparsity (stance interval -> foothold couplings) from params().
  /// Call after changing the schedule, before the structure or values are queried. @rt worker
  void Prepare() noexcept;
  /// Nonzeros of the Jacobian / lower-triangle Hessian for the current schedule. @rt worker
  int nnz_jac() const noexcept { return static_cast<int>(jac_rows_.size()) + jac_slot_n_; }
  int nnz_hess() const noexcept { return static_cast<int>(hess_rows_.size()) + hess_slot_n_; }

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

  /// Contact force W_ij = E_i lambda_ij of interval k, W [N]. @rt safe
  core::Vec3 PointForce(const double* x, int k, int foot, int point) const noexcept;

 private:
  template <class Sink>
  void EmitBodyJacobian(const double* x, Sink& sink) const;
  template <class Sink>
  void EmitBodyHessian(const double* x, double obj_factor, const double* mult, Sink& sink) const;
  template <class Sink>
  void EmitSlotJacobian(const double* x, Sink& sink) const;
  template <class Sink>
  void EmitSlotHessian(const double* x, double obj_factor, const double* mult, Sink& sink) const;

  MpcConfig cfg_;
  Params params_;
  // Body pattern: unique sorted entries and the map from emission order to unique slot.
  std::vector<int> jac_rows_, jac_cols_, jac_slot_;
  std::vector<int> hess_rows_, hess_cols_, hess_slot_;
  // Schedule-dependent foothold entries (unique by construction), capacity sized in Init.
  std::vector<int> jac_slot_rows_, jac_slot_cols_, hess_slot_rows_, hess_slot_cols_;
  int jac_slot_n_ = 0, hess_slot_n_ = 0;
};

}  // namespace strider::mpc
