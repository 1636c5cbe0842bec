// SPDX-License-Identifier: MIT
// RobotModel: validation at init; RobotData: fixed-size tree recursions (Featherstone, "Rigid Body Dynamics
// Algorithms" (RBDA), 2008: RNEA §5.3, CRBA §6.2) with every spatial quantity in one world-aligned frame.
#include "control/model/robot_model.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

namespace strider::model {
namespace {

using core::Transform;

// Why one world-aligned frame A (origin at the base, frozen at this instant) instead of body frames: joint motion
// subspaces, inertias and forces of all bodies are then directly comparable, so the recursions need no 6x6
// transforms (the "world-frame" variant of RNEA/CRBA, RBDA §5.3 remark and Pinocchio's choice). A is inertial,
// so a_i = a_parent + S_i qdd_i + v_i x S_i qd_i holds with dS_i/dt = v_i x S_i (RBDA eq. 5.7 in a fixed frame).

constexpr double kAxisTol = 1e-6;
constexpr double kRotationTol = 1e-6;

bool IsRotation(const Mat3& R) {
  return R.allFinite() && (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() <= kRotationTol &&
         R.determinant() > 0.0;
}

// Rotation by angle (sin s, cos c) about unit axis a (Rodrigues: R = c I + s [a]x + (1 - c) a a^T).
Mat3 AxisRotation(const Vec3& a, double s, double c) {
  Mat3 R = (1.0 - c) * (a * a.transpose());
  R.diagonal().array() += c;
  R(0, 1) -= s * a.z();
  R(0, 2) += s * a.y();
  R(1, 0) += s * a.z();
  R(1, 2) -= s * a.x();
  R(2, 0) -= s * a.y();
  R(2, 1) += s * a.x();
  return R;
}

// -m [c]x [c]x = m (|c|^2 I - c c^T): parallel-axis term moving an inertia from the CoM c to the origin.
Mat3 ParallelAxis(double m, const Vec3& c) {
  Mat3 P = -m * (c * c.transpose());
  P.diagonal().array() += m * c.squaredNorm();
  return P;
}

Motion Add(const Motion& a, const Motion& b) { return Motion{a.lin + b.lin, a.ang + b.ang}; }
Motion Scale(const Motion& a, double s) { return Motion{s * a.lin, s * a.ang}; }
Force Add(const Force& a, const Force& b) { return Force{a.lin + b.lin, a.ang + b.ang}; }

}  // namespace

core::Status RobotModel::Fail(const std::string& what) {
  initialised_ = false;
  init_error_ = what;
  return core::Status::kInvalidInput;
}

core::Status RobotModel::Init(const core::RobotDescription& d) {
  initialised_ = false;
  init_error_.clear();

  total_mass_ = 0.0;
  for (int b = 0; b < kNb; ++b) {
    const auto& body = d.bodies[Index(b)];
    const std::string name = "body " + std::to_string(b) + " ('" + std::string(body.name.view()) + "')";
    if (!(std::isfinite(body.mass) && body.mass > 0.0))
      return Fail(name + ": mass must be finite and > 0 kg (got " + std::to_string(body.mass) + ")");
    if (!body.com.allFinite()) return Fail(name + ": CoM is not finite");
    const Mat3& I = body.inertia;
    if (!I.allFinite()) return Fail(name + ": inertia is not finite");
    if ((I - I.transpose()).cwiseAbs().maxCoeff() > 1e-9 * (1.0 + I.cwiseAbs().maxCoeff()))
      return Fail(name + ": inertia is not symmetric");
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(I, Eigen::EigenvaluesOnly);
    if (!(eig.eigenvalues().minCoeff() > 0.0)) {
      std::ostringstream os;
      os << name << ": inertia must be positive definite (eigenvalues " << eig.eigenvalues().transpose() << " kg m^2)";
      return Fail(os.str());
    }
    mass_[Index(b)] = body.mass;
    com_B_[Index(b)] = body.com;
    I_C_B_[Index(b)] = 0.5 * (I + I.transpose());
    total_mass_ += body.mass;
  }

  parent_[0] = -1;
  R_PJ_[0].setIdentity();
  p_PJ_[0].setZero();
  axis_[0].setZero();
  for (int j = 0; j < core::kNumJoints; ++j) {
    const auto& joint = d.joints[Index(j)];
    const int body = j + 1;
    const std::string name = "joint " + std::to_string(j) + " ('" + std::string(joint.name.view()) + "')";
    if (!(joint.name == core::kJointNames[Index(j)]))
      return Fail(name + ": expected joint '" + std::string(core::kJointNames[Index(j)]) +
                  "' at this index (core::kJointNames order)");
    if (joint.parent_body < 0 || joint.parent_body >= body)
      return Fail(name + ": parent body " + std::to_string(joint.parent_body) + " must be in [0, " +
                  std::to_string(body - 1) + "] (parents come before children)");
    if (!joint.axis.allFinite() || std::abs(joint.axis.norm() - 1.0) > kAxisTol)
      return Fail(name + ": axis must be a unit vector");
    if (!IsRotation(joint.X_PJ.R) || !joint.X_PJ.p.allFinite())
      return Fail(name + ": joint frame X_PJ must be a finite rigid transform");
    parent_[Index(body)] = joint.parent_body;
    R_PJ_[Index(body)] = joint.X_PJ.R;
    p_PJ_[Index(body)] = joint.X_PJ.p;
    axis_[Index(body)] = joint.axis.normalized();
  }

  if (d.num_frames < 0 || d.num_frames > core::kMaxFrames)
    return Fail("num_frames " + std::to_string(d.num_frames) + " must be in [0, " + std::to_string(core::kMaxFrames) +
                "]");
  num_frames_ = d.num_frames;
  for (int f = 0; f < num_frames_; ++f) {
    const auto& frame = d.frames[Index(f)];
    const std::string name = "frame '" + std::string(frame.name.view()) + "'";
    if (frame.body < 0 || frame.body >= kNb)
      return Fail(name + ": body " + std::to_string(frame.body) + " must be in [0, " + std::to_string(kNb - 1) + "]");
    if (!IsRotation(frame.X_BF.R) || !frame.X_BF.p.allFinite())
      return Fail(name + ": pose X_BF must be a finite rigid transform");
    frame_name_[Index(f)] = frame.name;
    frame_body_[Index(f)] = frame.body;
    X_BF_[Index(f)] = frame.X_BF;
  }

  initialised_ = true;
  return core::Status::kOk;
}

int RobotModel::FrameIndex(std::string_view name) const {
  for (int f = 0; f < num_frames_; ++f)
    if (frame_name_[Index(f)] == name) return f;
  return -1;
}

// ------------------------------------------------------------------------------------------------------------
// Forward passes
// ------------------------------------------------------------------------------------------------------------

RobotData::RobotData(const RobotModel& model) noexcept : m_(&model) {
  // Deterministic workspace contents before the first Update.
  for (int i = 0; i < kNb; ++i) {
    const std::size_t k = Index(i);
    X_WB_[k] = Transform{};
    S_[k] = Motion{Vec3::Zero(), Vec3::Zero()};
    V_[k] = S_[k];
    A_drift_[k] = S_[k];
    A_[k] = S_[k];
    I_[k].SetZero();
    Ic_[k].SetZero();
    F_[k] = Force{Vec3::Zero(), Vec3::Zero()};
    f_drift_[k] = F_[k];
    f_[k] = F_[k];
  }
  for (auto& F : F_base_) F = Force{Vec3::Zero(), Vec3::Zero()};
}

core::Status RobotData::Update(const core::ConfigVector& q, const core::VelocityVector& v) noexcept {
  const core::Status s = Update(q);
  if (s != core::Status::kOk) return s;
  if (!v.allFinite()) {
    state_valid_ = false;
    return core::Status::kInvalidInput;
  }
  ForwardVelocities(v);
  return core::Status::kOk;
}

core::Status RobotData::Update(const core::ConfigVector& q) noexcept {
  if (!m_->initialised_) return core::Status::kNotInitialised;
  const double quat_norm = q.segment<4>(3).norm();
  if (!q.allFinite() || !(quat_norm >= 0.5 && quat_norm <= 2.0)) {
    state_valid_ = false;
    return core::Status::kInvalidInput;
  }
  ForwardPositions(q);
  // v = 0 until ForwardVelocities runs.
  v_.setZero();
  for (int i = 0; i < kNb; ++i) {
    const std::size_t k = Index(i);
    V_[k] = Motion{Vec3::Zero(), Vec3::Zero()};
    A_drift_[k] = V_[k];
    f_drift_[k] = Force{Vec3::Zero(), Vec3::Zero()};
  }
  v_WC_.setZero();
  h_G_.setZero();
  composite_valid_ = false;
  state_valid_ = true;
  return core::Status::kOk;
}

void RobotData::ForwardPositions(const core::ConfigVector& q) noexcept {
  // Base: q = [p_WB, quat (x y z w)].
  const core::Quat quat = core::Quat(q(6), q(3), q(4), q(5)).normalized();
  X_WB_[0].R = quat.toRotationMatrix();
  X_WB_[0].p = q.head<3>();
  const Vec3 p_WA = X_WB_[0].p;

  // X_WB_i = X_WB_parent * X_PJ_i * Rot(axis_i, q_i) (RBDA §4.1, positions only).
  for (int i = 1; i < kNb; ++i) {
    const std::size_t k = Index(i);
    const core::Transform& X_WP = X_WB_[Index(m_->parent_[k])];
    const double angle = q(6 + i);  // config index 7 + joint (i - 1)
    const Mat3 R_WJ = X_WP.R * m_->R_PJ_[k];
    X_WB_[k].R = R_WJ * AxisRotation(m_->axis_[k], std::sin(angle), std::cos(angle));
    X_WB_[k].p = X_WP.p + X_WP.R * m_->p_PJ_[k];
    // Unit twist of a revolute joint about axis w through r: angular w, velocity at A's origin r x w.
    const Vec3 w = R_WJ * m_->axis_[k];  // Rot(axis, q) leaves the axis unchanged
    const Vec3 r = X_WB_[k].p - p_WA;
    S_[k] = Motion{r.cross(w), w};
  }

  // Body inertias about A's origin, W axes: I_o = R I_C R^T + m (|c|^2 I - c c^T), c = CoM relative to A.
  Vec3 first_moment = Vec3::Zero();
  for (int i = 0; i < kNb; ++i) {
    const std::size_t k = Index(i);
    const Mat3& R = X_WB_[k].R;
    const Vec3 c = (X_WB_[k].p - p_WA) + R * m_->com_B_[k];
    Inertia& I = I_[k];
    I.m = m_->mass_[k];
    I.h = m_->mass_[k] * c;
    I.I_o = R * m_->I_C_B_[k] * R.transpose() + ParallelAxis(m_->mass_[k], c);
    first_moment += I.h;
  }
  p_AC_ = first_moment / m_->total_mass_;
  p_WC_ = p_WA + p_AC_;
}

void RobotData::ForwardVelocities(const core::VelocityVector& v) noexcept {
  v_ = v;
  const Mat3& R0 = X_WB_[0].R;
  // Base twist in A from the body coordinates [v_B, w_B]. Its drift acceleration is zero: with S_base = X_AB
  // (constant columns in B), d/dt(X_AB) v_B = V_0 x V_0 = 0.
  V_[0] = Motion{R0 * v.head<3>(), R0 * v.segment<3>(3)};
  A_drift_[0] = Motion{Vec3::Zero(), Vec3::Zero()};
  for (int i = 1; i < kNb; ++i) {
    const std::size_t k = Index(i);
    const std::size_t p = Index(m_->parent_[k]);
    const Motion vJ = Scale(S_[k], v(5 + i));
    V_[k] = Add(V_[p], vJ);
    A_drift_[k] = Add(A_drift_[p], CrossMotion(V_[k], vJ));  // RBDA eq. 5.7 with qdd = 0
  }
  // Body momenta, drift forces (RBDA eq. 5.9 without gravity) and the total momentum about A's origin.
  Force momentum{Vec3::Zero(), Vec3::Zero()};
  for (int i = 0; i < kNb; ++i) {
    const std::size_t k = Index(i);
    const Force hv = Apply(I_[k], V_[k]);
    f_drift_[k] = Add(Apply(I_[k], A_drift_[k]), CrossForce(V_[k], hv));
    momentum = Add(momentum, hv);
  }
  v_WC_ = momentum.lin / m_->total_mass_;
  h_G_.head<3>() = momentum.lin;
  h_G_.tail<3>() = momentum.ang - p_AC_.cross(momentum.lin);  // L_C = L_A - p_AC x P
}

// ------------------------------------------------------------------------------------------------------------
// Kinematics queries
// ------------------------------------------------------------------------------------------------------------

core::Transform RobotData::FramePose(int frame) const noexcept {
  const std::size_t f = Index(frame);
  return X_WB_[Index(m_->frame_body_[f])] * m_->X_BF_[f];
}

void RobotData::ComputeFrameJacobian(int frame, const Vec3& p_FP, Matrix6xNv* J) const noexcept {
  const std::size_t f = Index(frame);
  const int body = m_->frame_body_[f];
  const Vec3 r = FramePose(frame) * p_FP - X_WB_[0].p;  // point P relative to A's origin
  const Mat3& R0 = X_WB_[0].R;
  J->setZero();
  // Base columns: v_B moves P by R0 v_B; w_B by (R0 w_B) x r.
  J->block<3, 3>(0, 0) = R0;
  for (int c = 0; c < 3; ++c) {
    J->block<3, 1>(0, 3 + c) = R0.col(c).cross(r);
    J->block<3, 1>(3, 3 + c) = R0.col(c);
  }
  // Joint columns along the chain of ancestors: velocity of P is S.lin + S.ang x r.
  for (int k = body; k > 0; k = m_->parent_[Index(k)]) {
    const Motion& S = S_[Index(k)];
    J->block<3, 1>(0, 5 + k) = S.lin + S.ang.cross(r);
    J->block<3, 1>(3, 5 + k) = S.ang;
  }
}

Vec6 RobotData::FrameVelocity(int frame, const Vec3& p_FP) const noexcept {
  const Vec3 r = FramePose(frame) * p_FP - X_WB_[0].p;
  const Motion& V = V_[Index(m_->frame_body_[Index(frame)])];
  Vec6 out;
  out.head<3>() = V.lin + V.ang.cross(r);
  out.tail<3>() = V.ang;
  return out;
}

Vec6 RobotData::FrameBias(int frame, const Vec3& p_FP) const noexcept {
  const Vec3 r = FramePose(frame) * p_FP - X_WB_[0].p;
  const std::size_t b = Index(m_->frame_body_[Index(frame)]);
  const Motion& V = V_[b];
  const Motion& A = A_drift_[b];
  // Classical acceleration of a body-fixed point from the spatial acceleration (RBDA §2.11):
  // a_P = a.lin + a.ang x r + w x v_P.
  const Vec3 v_P = V.lin + V.ang.cross(r);
  Vec6 out;
  out.head<3>() = A.lin + A.ang.cross(r) + V.ang.cross(v_P);
  out.tail<3>() = A.ang;
  return out;
}

// ------------------------------------------------------------------------------------------------------------
// Dynamics
// ------------------------------------------------------------------------------------------------------------

void RobotData::EnsureComposite() noexcept {
  if (composite_valid_) return;
  // Composite inertias, leaves to root (RBDA Table 6.2). Bodies are ordered parent-before-child.
  for (int i = 0; i < kNb; ++i) Ic_[Index(i)] = I_[Index(i)];
  for (int i = kNb - 1; i > 0; --i) Ic_[Index(m_->parent_[Index(i)])].Add(Ic_[Index(i)]);
  for (int i = 1; i < kNb; ++i) F_[Index(i)] = Apply(Ic_[Index(i)], S_[Index(i)]);
  const Mat3& R0 = X_WB_[0].R;
  for (int c = 0; c < 3; ++c) {
    F_base_[Index(c)] = Apply(Ic_[0], Motion{R0.col(c), Vec3::Zero()});
    F_base_[Index(3 + c)] = Apply(Ic_[0], Motion{Vec3::Zero(), R0.col(c)});
  }
  composite_valid_ = true;
}

void RobotData::ComputeMassMatrix(MatrixNv* M) noexcept {
  EnsureComposite();
  const Mat3 R0t = X_WB_[0].R.transpose();
  M->setZero();
  // Base rows: S_base^T F = [R0^T F.lin; R0^T F.ang]. The 6x6 base block is symmetrised so that M == M^T
  // holds exactly (its two triangles are rounded differently).
  Eigen::Matrix<double, 6, 6> B;
  for (int c = 0; c < 6; ++c) {
    const Force& F = F_base_[Index(c)];
    B.block<3, 1>(0, c) = R0t * F.lin;
    B.block<3, 1>(3, c) = R0t * F.ang;
  }
  M->topLeftCorner<6, 6>() = 0.5 * (B + B.transpose());
  // H_ki = S_k . (Ic_i S_i) for every ancestor-or-self k of i (RBDA §6.2); the rest of the row is zero.
  for (int i = 1; i < kNb; ++i) {
    const Force& F = F_[Index(i)];
    const int col = 5 + i;
    M->block<3, 1>(0, col) = R0t * F.lin;
    M->block<3, 1>(3, col) = R0t * F.ang;
    M->block<1, 6>(col, 0) = M->block<6, 1>(0, col).transpose();
    for (int k = i; k > 0; k = m_->parent_[Index(k)]) {
      const double Hki = Dot(S_[Index(k)], F);
      (*M)(5 + k, col) = Hki;
      (*M)(col, 5 + k) = Hki;
    }
  }
}

void RobotData::BackwardPass(core::VelocityVector* tau) noexcept {
  // Leaves to root: joint torque = S . f, then the force is passed to the parent (RBDA Table 5.1).
  for (int i = kNb - 1; i > 0; --i) {
    const std::size_t k = Index(i);
    (*tau)(5 + i) = Dot(S_[k], f_[k]);
    const std::size_t p = Index(m_->parent_[k]);
    f_[p] = Add(f_[p], f_[k]);
  }
  const Mat3 R0t = X_WB_[0].R.transpose();
  tau->head<3>() = R0t * f_[0].lin;
  tau->segment<3>(3) = R0t * f_[0].ang;
}

void RobotData::ComputeNonlinearEffects(core::VelocityVector* h) noexcept {
  // Gravity enters as a fictitious upward acceleration of the base (RBDA §5.3): f_i = f_drift_i + I_i a_up.
  const Motion a_up{Vec3(0.0, 0.0, kGravity), Vec3::Zero()};
  for (int i = 0; i < kNb; ++i) f_[Index(i)] = Add(f_drift_[Index(i)], Apply(I_[Index(i)], a_up));
  BackwardPass(h);
}

void RobotData::ComputeGravity(core::VelocityVector* g) noexcept {
  const Motion a_up{Vec3(0.0, 0.0, kGravity), Vec3::Zero()};
  for (int i = 0; i < kNb; ++i) f_[Index(i)] = Apply(I_[Index(i)], a_up);
  BackwardPass(g);
}

void RobotData::ComputeInverseDynamics(const core::VelocityVector& a, core::VelocityVector* tau) noexcept {
  // Acceleration = drift part (stored by Update) + the part linear in a, accumulated root to leaves.
  const Mat3& R0 = X_WB_[0].R;
  A_[0] = Motion{R0 * a.head<3>() + Vec3(0.0, 0.0, kGravity), R0 * a.segment<3>(3)};
  f_[0] = Add(f_drift_[0], Apply(I_[0], A_[0]));
  for (int i = 1; i < kNb; ++i) {
    const std::size_t k = Index(i);
    A_[k] = Add(A_[Index(m_->parent_[k])], Scale(S_[k], a(5 + i)));
    f_[k] = Add(f_drift_[k], Apply(I_[k], A_[k]));
  }
  BackwardPass(tau);
}

// ------------------------------------------------------------------------------------------------------------
// CoM and centroidal quantities
// ------------------------------------------------------------------------------------------------------------

Force RobotData::DriftForceSum() const noexcept {
  Force sum{Vec3::Zero(), Vec3::Zero()};
  for (int i = 0; i < kNb; ++i) sum = Add(sum, f_drift_[Index(i)]);
  return sum;
}

void RobotData::ComputeComJacobian(Matrix3xNv* J) noexcept {
  // Linear momentum = m v_C, and F_i.lin is the linear momentum per unit rate of coordinate i.
  EnsureComposite();
  const double inv_m = 1.0 / m_->total_mass_;
  for (int c = 0; c < 6; ++c) J->col(c) = inv_m * F_base_[Index(c)].lin;
  for (int i = 1; i < kNb; ++i) J->col(5 + i) = inv_m * F_[Index(i)].lin;
}

Vec3 RobotData::ComputeComBias() noexcept { return DriftForceSum().lin / m_->total_mass_; }

void RobotData::ComputeCentroidalMatrix(Matrix6xNv* A_G) noexcept {
  // Momentum columns about A's origin moved to the CoM: L_C = L_A - p_AC x P (Orin, Briggs & Goswami 2013).
  EnsureComposite();
  for (int c = 0; c < core::kNv; ++c) {
    const Force& F = c < 6 ? F_base_[Index(c)] : F_[Index(c - 5)];
    A_G->block<3, 1>(0, c) = F.lin;
    A_G->block<3, 1>(3, c) = F.ang - p_AC_.cross(F.lin);
  }
}

Vec6 RobotData::ComputeCentroidalBias() noexcept {
  // d/dt h_A about the fixed point A is the sum of the body forces; d/dt L_C = d/dt L_A - p_AC x dP/dt because
  // v_C x P = 0.
  const Force sum = DriftForceSum();
  Vec6 out;
  out.head<3>() = sum.lin;
  out.tail<3>() = sum.ang - p_AC_.cross(sum.lin);
  return out;
}

Mat3 RobotData::ComputeLockedInertiaWorld() noexcept {
  EnsureComposite();
  const Mat3 I = Ic_[0].I_o - ParallelAxis(m_->total_mass_, p_AC_);
  return 0.5 * (I + I.transpose());  // exactly symmetric
}

Mat3 RobotData::ComputeLockedInertiaBase() noexcept {
  const Mat3& R0 = X_WB_[0].R;
  const Mat3 I = R0.transpose() * ComputeLockedInertiaWorld() * R0;
  return 0.5 * (I + I.transpose());
}

}  // namespace strider::model
