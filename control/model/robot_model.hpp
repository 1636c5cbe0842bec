// SPDX-License-Identifier: MIT
// Fixed-size rigid-body model of DRACO3 (RobotModel, constant) and its workspace (RobotData): kinematics, Jacobians,
// CRBA, RNEA, CoM and centroidal quantities.
#pragma once

#include <array>
#include <string>
#include <string_view>

#include "control/core/robot_description.hpp"
#include "control/core/robot_dims.hpp"
#include "control/core/status.hpp"
#include "control/model/spatial.hpp"

namespace strider::model {

/// Magnitude of gravity [m/s^2]; the world acceleration of gravity is (0, 0, -kGravity) in W.
inline constexpr double kGravity = 9.81;

using Vec6 = Eigen::Matrix<double, 6, 1>;
using MatrixNv = Eigen::Matrix<double, core::kNv, core::kNv>;  ///< mass matrix (kNv x kNv)
using Matrix6xNv = Eigen::Matrix<double, 6, core::kNv>;        ///< frame Jacobian, centroidal map
using Matrix3xNv = Eigen::Matrix<double, 3, core::kNv>;        ///< CoM Jacobian

/// Rigid-body model of the full 27-joint tree on a floating base: its structure and inertial parameters, constant
/// after Init (Pinocchio's Model). Every computation runs on a RobotData workspace bound to the model (Pinocchio's
/// Data): one model serves any number of workspaces, one per user and thread (the controller's estimator and its
/// whole-body controller each own one).
/// Coordinates (control/core/frames.hpp): q = [p_WB, quat_WB (x y z w), joint angles], v = [v_B, w_B (base
/// frame), joint rates]; joints in core::kJointNames order. Body 0 is the base (torso_link), body j + 1 is moved
/// by joint j. Generalised forces are the duals of v: [force on the base in B, moment about B's origin in B,
/// joint torques]. Accelerations are dv/dt of these coordinates (for the base: the time derivative of the body
/// twist coordinates, as in Pinocchio and DART).
class RobotModel {
 public:
  RobotModel() = default;

  /// Validates the description and sizes the model: every mass > 0, every body inertia symmetric positive
  /// definite, every joint's parent body before its own body, unit joint axes, rotations orthonormal, frames on
  /// existing bodies, all values finite. On failure the model stays uninitialised and init_error() names the body,
  /// joint or frame.
  /// @return kOk, or kInvalidInput.
  /// @rt init-only
  [[nodiscard]] core::Status Init(const core::RobotDescription& desc);

  /// Message describing why Init() failed (empty after success). @rt init-only
  std::string_view init_error() const { return init_error_; }
  /// True after a successful Init(). @rt safe
  bool initialised() const noexcept { return initialised_; }

  /// Index of the named frame (every URDF link is a frame: "l_foot_contact", "torso_imu", ...), or -1.
  /// @rt init-only
  int FrameIndex(std::string_view name) const;
  /// Number of named frames. @rt safe
  int num_frames() const noexcept { return num_frames_; }
  /// Body the frame is attached to (0..kNumBodies-1). @pre 0 <= frame < num_frames(). @rt safe
  int frame_body(int frame) const noexcept { return frame_body_[Index(frame)]; }
  /// Total mass [kg]. @rt safe
  double total_mass() const noexcept { return total_mass_; }

 private:
  friend class RobotData;
  static constexpr int kNb = core::kNumBodies;
  static std::size_t Index(int i) noexcept { return static_cast<std::size_t>(i); }
  core::Status Fail(const std::string& what);

  // Model (constant after Init). Joint of body i (i >= 1) is i - 1; its velocity index is 5 + i.
  bool initialised_ = false;
  std::string init_error_;
  std::array<int, kNb> parent_{};   // parent body of each body (parent_[0] = -1)
  std::array<Mat3, kNb> R_PJ_{};    // joint frame rotation in the parent body
  std::array<Vec3, kNb> p_PJ_{};    // joint frame origin in the parent body
  std::array<Vec3, kNb> axis_{};    // joint axis in the body (= joint) frame
  std::array<double, kNb> mass_{};  // [kg]
  std::array<Vec3, kNb> com_B_{};   // CoM in the body frame
  std::array<Mat3, kNb> I_C_B_{};   // rotational inertia about the CoM, body axes
  double total_mass_ = 0.0;
  int num_frames_ = 0;
  std::array<core::Name, core::kMaxFrames> frame_name_{};
  std::array<int, core::kMaxFrames> frame_body_{};
  std::array<core::Transform, core::kMaxFrames> X_BF_{};
};

/// Workspace of one user of a RobotModel (Pinocchio's Data): the state of the last Update and every quantity computed
/// from it. Usage per tick: `Update(q, v)` once, then any of the queries below; they all refer to that state.
/// Velocity-dependent queries see v = 0 after `Update(q)`. Copying a workspace copies its state and its model binding.
class RobotData {
 public:
  /// A workspace for `model`, which must outlive it (it may be initialised later, before the first Update).
  /// @rt init-only
  explicit RobotData(const RobotModel& model) noexcept;

  /// The model this workspace computes with. @rt safe
  const RobotModel& model() const noexcept { return *m_; }
  /// True after a successful Update (queries are meaningful). @rt safe
  bool state_valid() const noexcept { return state_valid_; }

  // ----------------------------------------------------------------------------------------------------------
  // State update
  // ----------------------------------------------------------------------------------------------------------

  /// Forward kinematics at configuration q (dim kNq) and velocity v (dim kNv): body poses, joint axes, body
  /// inertias in W, body twists, drift (v-dot = 0) accelerations, CoM, CoM velocity and centroidal momentum.
  /// The base quaternion is normalised here.
  /// @return kOk; kNotInitialised; kInvalidInput if q or v is not finite or the quaternion norm is outside
  ///         [0.5, 2] (the previous state is then marked invalid and queries must not be used).
  /// @rt safe
  [[nodiscard]] core::Status Update(const core::ConfigVector& q, const core::VelocityVector& v) noexcept;
  /// Same with v = 0 (skips the velocity pass). @rt safe
  [[nodiscard]] core::Status Update(const core::ConfigVector& q) noexcept;

  // ----------------------------------------------------------------------------------------------------------
  // Kinematics (valid after a successful Update)
  // ----------------------------------------------------------------------------------------------------------

  /// Pose X_WB of body `body` (0..kNumBodies-1): body frame = URDF frame of the link moved by the joint. @rt safe
  const core::Transform& body_pose(int body) const noexcept { return X_WB_[Index(body)]; }

  /// Pose X_WF of a named frame. @pre 0 <= frame < num_frames(). @rt safe
  core::Transform FramePose(int frame) const noexcept;

  /// Jacobian of the point P fixed in frame F at offset p_FP (in F, [m]), world-aligned (Pinocchio
  /// LOCAL_WORLD_ALIGNED): J v = [velocity of P in W (3); angular velocity of F in W (3)]. Columns of joints that
  /// do not move F are zero.
  /// @param J out, 6 x kNv. @pre 0 <= frame < num_frames(). @rt safe
  void ComputeFrameJacobian(int frame, const Vec3& p_FP, Matrix6xNv* J) const noexcept;
  /// Same at the frame origin. @rt safe
  void ComputeFrameJacobian(int frame, Matrix6xNv* J) const noexcept { ComputeFrameJacobian(frame, Vec3::Zero(), J); }

  /// J v for the same point: [velocity of P in W [m/s]; angular velocity of F in W [rad/s]]. @rt safe
  Vec6 FrameVelocity(int frame, const Vec3& p_FP) const noexcept;

  /// Bias term Jdot v of ComputeFrameJacobian for the same point: [classical acceleration of P in W [m/s^2];
  /// angular acceleration of F in W [rad/s^2]] when v-dot = 0 (includes the centripetal and Coriolis terms).
  /// @rt safe
  Vec6 FrameBias(int frame, const Vec3& p_FP) const noexcept;

  // ----------------------------------------------------------------------------------------------------------
  // Dynamics (valid after a successful Update). Equation of motion: M(q) v-dot + h(q, v) = tau.
  // ----------------------------------------------------------------------------------------------------------

  /// Joint-space mass matrix by the composite-rigid-body algorithm (RBDA §6.2), symmetric, kNv x kNv. @rt safe
  void ComputeMassMatrix(MatrixNv* M) noexcept;

  /// Nonlinear effects h(q, v) = C(q, v) v + g(q) (RNEA with v-dot = 0, RBDA §5.3), dim kNv [N, N m]. @rt safe
  void ComputeNonlinearEffects(core::VelocityVector* h) noexcept;

  /// Generalised gravity g(q) (h at v = 0), dim kNv. @rt safe
  void ComputeGravity(core::VelocityVector* g) noexcept;

  /// Inverse dynamics tau = M(q) a + h(q, v) by the recursive Newton-Euler algorithm (RBDA §5.3).
  /// @param a generalised acceleration, dim kNv. @param tau out, dim kNv. @rt safe
  void ComputeInverseDynamics(const core::VelocityVector& a, core::VelocityVector* tau) noexcept;

  // ----------------------------------------------------------------------------------------------------------
  // Centre of mass and centroidal quantities (valid after a successful Update)
  // ----------------------------------------------------------------------------------------------------------

  /// CoM position p_WC [m]. @rt safe
  const Vec3& com_position() const noexcept { return p_WC_; }
  /// CoM velocity in W [m/s] (zero after Update(q)). @rt safe
  const Vec3& com_velocity() const noexcept { return v_WC_; }
  /// Centroidal momentum h_G = [linear momentum (3) [kg m/s]; angular momentum about the CoM (3) [kg m^2/s]],
  /// both in W. @rt safe
  const Vec6& centroidal_momentum() const noexcept { return h_G_; }

  /// CoM Jacobian J_C (3 x kNv, W): v_WC = J_C v. @rt safe
  void ComputeComJacobian(Matrix3xNv* J) noexcept;
  /// CoM bias Jdot_C v: CoM acceleration in W [m/s^2] when v-dot = 0 (gravity excluded). @rt safe
  Vec3 ComputeComBias() noexcept;

  /// Centroidal momentum matrix A_G (6 x kNv, Orin & Goswami): h_G = A_G v, rows as centroidal_momentum().
  /// @rt safe
  void ComputeCentroidalMatrix(Matrix6xNv* A_G) noexcept;
  /// Centroidal bias Adot_G v: rate of change of h_G when v-dot = 0, dim 6, W (gravity excluded). @rt safe
  Vec6 ComputeCentroidalBias() noexcept;

  /// Composite (locked) rotational inertia of the whole robot about its CoM at the current configuration,
  /// axes of W [kg m^2]. @rt safe
  Mat3 ComputeLockedInertiaWorld() noexcept;
  /// Same, in base-frame axes: R_WB^T I_W R_WB [kg m^2] (constant while the joints do not move). @rt safe
  Mat3 ComputeLockedInertiaBase() noexcept;

 private:
  static constexpr int kNb = core::kNumBodies;

  static std::size_t Index(int i) noexcept { return static_cast<std::size_t>(i); }
  void ForwardPositions(const core::ConfigVector& q) noexcept;
  void ForwardVelocities(const core::VelocityVector& v) noexcept;
  void EnsureComposite() noexcept;
  Force DriftForceSum() const noexcept;
  void BackwardPass(core::VelocityVector* tau) noexcept;

  const RobotModel* m_;
  // Workspace. Spatial quantities are in frame A: axes of W, origin at the base origin p_WB (frozen at this
  // instant, so it is an inertial frame); this keeps the numbers independent of where the robot stands.
  bool state_valid_ = false;
  bool has_velocity_ = false;
  bool composite_valid_ = false;
  std::array<core::Transform, kNb> X_WB_{};
  std::array<Motion, kNb> S_{};        // joint motion subspace (unit twist) of body i's joint, in A
  std::array<Inertia, kNb> I_{};       // body inertia about A's origin
  std::array<Motion, kNb> V_{};        // body twist in A
  std::array<Motion, kNb> A_drift_{};  // body spatial acceleration at v-dot = 0, no gravity
  std::array<Inertia, kNb> Ic_{};      // composite inertia of the subtree rooted at each body
  std::array<Force, kNb> F_{};         // Ic_i S_i: subtree momentum per unit joint rate (i >= 1)
  std::array<Force, 6> F_base_{};      // Ic_0 S_base: whole-robot momentum per unit base velocity
  std::array<Force, kNb> f_drift_{};   // I_i A_drift_i + V_i x* I_i V_i: body force at v-dot = 0, no gravity
  std::array<Force, kNb> f_{};         // RNEA body forces (backward-pass workspace)
  std::array<Motion, kNb> A_{};        // RNEA accelerations (workspace)
  core::VelocityVector v_ = core::VelocityVector::Zero();
  Vec3 p_AC_ = Vec3::Zero();  // CoM relative to A's origin
  Vec3 p_WC_ = Vec3::Zero();
  Vec3 v_WC_ = Vec3::Zero();
  Vec6 h_G_ = Vec6::Zero();
};

}  // namespace strider::model
