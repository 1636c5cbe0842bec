// SPDX-License-Identifier: MIT
// RobotModel without DART: init validation, and finite-difference / energy cross-checks of every derivative.
#include "control/model/robot_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cstdio>
#include <limits>
#include <string>

#include "control/model/configuration.hpp"
#include "tests/control/model/model_test_util.hpp"

namespace strider::model::test {
namespace {

// Tolerance of the central differences (kStep in model_test_util.hpp): truncation ~h^2, rounding ~eps/h.
constexpr double kFdTol = 1e-6;
constexpr int kSamples = 40;

RobotModel MakeModel() {
  RobotModel m;
  EXPECT_EQ(m.Init(Draco3()), core::Status::kOk) << m.init_error();
  return m;
}

// ------------------------------------------------------------------------------------------------------------
// Init validation
// ------------------------------------------------------------------------------------------------------------

TEST(RobotModelTest, InitAcceptsDraco3AndFindsNamedFrames) {
  RobotModel m;
  EXPECT_FALSE(m.initialised());
  ASSERT_EQ(m.Init(Draco3()), core::Status::kOk) << m.init_error();
  EXPECT_TRUE(m.initialised());
  EXPECT_TRUE(m.init_error().empty());
  EXPECT_EQ(m.num_frames(), Draco3().num_frames);
  for (const char* name : kCheckedFrames) {
    const int f = m.FrameIndex(name);
    ASSERT_GE(f, 0) << name;
    EXPECT_TRUE(Draco3().frames[static_cast<std::size_t>(f)].name == name);
  }
  EXPECT_EQ(m.FrameIndex("no_such_link"), -1);
  EXPECT_EQ(m.frame_body(m.FrameIndex("torso_imu")), 0);
  EXPECT_EQ(m.frame_body(m.FrameIndex("l_foot_contact")), core::JointIndex(core::JointId::kLAnkleIe) + 1);
  EXPECT_NEAR(m.total_mass(), Draco3().total_mass(), 1e-12);
}

core::Status InitWith(const core::RobotDescription& d, std::string* error) {
  RobotModel m;
  const core::Status s = m.Init(d);
  *error = std::string(m.init_error());
  EXPECT_EQ(m.initialised(), s == core::Status::kOk);
  return s;
}

TEST(RobotModelTest, InitRejectsNonPositiveOrNonFiniteMass) {
  std::string error;
  for (const double mass : {0.0, -1.0, std::nan("")}) {
    core::RobotDescription d = Draco3();
    d.bodies[5].mass = mass;
    EXPECT_EQ(InitWith(d, &error), core::Status::kInvalidInput) << mass;
    EXPECT_NE(error.find(std::string(d.bodies[5].name.view())), std::string::npos) << error;
    EXPECT_NE(error.find("mass"), std::string::npos) << error;
  }
}

TEST(RobotModelTest, InitRejectsInertiaThatIsNotSymmetricPositiveDefinite) {
  std::string error;
  core::RobotDescription d = Draco3();
  d.bodies[3].inertia = Eigen::Vector3d(0.01, 0.01, -1e-4).asDiagonal();
  EXPECT_EQ(InitWith(d, &error), core::Status::kInvalidInput);
  EXPECT_NE(error.find("positive definite"), std::string::npos) << error;
  d = Draco3();
  d.bodies[0].inertia = Mat3::Zero();
  EXPECT_EQ(InitWith(d, &error), core::Status::kInvalidInput);
  d = Draco3();
  d.bodies[7].inertia(0, 1) += 1e-3;  // no longer symmetric
  EXPECT_EQ(InitWith(d, &error), core::Status::kInvalidInput);
  EXPECT_NE(error.find("symmetric"), std::string::npos) << error;
}

TEST(RobotModelTest, InitRejectsParentThatDoesNotComeBeforeTheChild) {
  std::string error;
  for (const int parent : {4, 10, -1}) {  // joint 3 moves body 4
    core::RobotDescription d = Draco3();
    d.joints[3].parent_body = parent;
    EXPECT_EQ(InitWith(d, &error), core::Status::kInvalidInput) << parent;
    EXPECT_NE(error.find("l_knee_fe_jp"), std::string::npos) << error;
  }
}

TEST(RobotModelTest, InitRejectsBadAxesFramesAndJointOrder) {
  std::string error;
  core::RobotDescription d = Draco3();
  d.joints[2].axis = Vec3(0.0, 2.0, 0.0);
  EXPECT_EQ(InitWith(d, &error), core::Status::kInvalidInput);
  EXPECT_NE(error.find("unit"), std::string::npos) << error;
  d = Draco3();
  d.joints[2].X_PJ.R = 1.1 * Mat3::Identity();
  EXPECT_EQ(InitWith(d, &error), core::Status::kInvalidInput);
  d = Draco3();
  d.frames[0].body = core::kNumBodies;
  EXPECT_EQ(InitWith(d, &error), core::Status::kInvalidInput);
  d = Draco3();
  std::swap(d.joints[0].name, d.joints[1].name);
  EXPECT_EQ(InitWith(d, &error), core::Status::kInvalidInput);
  EXPECT_EQ(InitWith(Draco3(), &error), core::Status::kOk) << error;
}

TEST(RobotModelTest, UpdateRejectsUninitialisedModelAndNonFiniteInput) {
  RobotModel model;
  RobotData m(model);  // bound to the model before it is initialised
  std::mt19937 rng(11);
  const State s = RandomState(rng);
  EXPECT_EQ(m.Update(s.q, s.v), core::Status::kNotInitialised);
  ASSERT_EQ(model.Init(Draco3()), core::Status::kOk);
  EXPECT_EQ(m.Update(s.q, s.v), core::Status::kOk);
  EXPECT_TRUE(m.state_valid());
  core::ConfigVector q = s.q;
  q(10) = std::nan("");
  EXPECT_EQ(m.Update(q, s.v), core::Status::kInvalidInput);
  EXPECT_FALSE(m.state_valid());
  q = s.q;
  q.segment<4>(3).setZero();
  EXPECT_EQ(m.Update(q), core::Status::kInvalidInput);
  core::VelocityVector v = s.v;
  v(20) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(m.Update(s.q, v), core::Status::kInvalidInput);
  EXPECT_FALSE(m.state_valid());
}

TEST(RobotModelTest, UpdateNormalisesTheBaseQuaternion) {
  const RobotModel model = MakeModel();
  RobotData m(model);
  std::mt19937 rng(12);
  const State s = RandomState(rng);
  ASSERT_EQ(m.Update(s.q), core::Status::kOk);
  const core::Transform X = m.FramePose(model.FrameIndex("l_hand_contact"));
  core::ConfigVector q = s.q;
  q.segment<4>(3) *= 1.3;
  ASSERT_EQ(m.Update(q), core::Status::kOk);
  const core::Transform Y = m.FramePose(model.FrameIndex("l_hand_contact"));
  EXPECT_LE(RelError(Y.R, X.R), 1e-14);
  EXPECT_LE(RelError(Y.p, X.p), 1e-14);
}

// ------------------------------------------------------------------------------------------------------------
// Kinematics by finite differences
// ------------------------------------------------------------------------------------------------------------

TEST(RobotModelTest, FrameJacobianMatchesFiniteDifferenceOfPose) {
  const RobotModel model = MakeModel();
  RobotData m(model);
  std::mt19937 rng(21);
  Matrix6xNv J;
  double worst = 0.0;
  for (int i = 0; i < kSamples; ++i) {
    const State s = RandomState(rng);
    for (const char* name : kCheckedFrames) {
      const int f = model.FrameIndex(name);
      const Vec3 p(0.11, -0.05, 0.02);
      ASSERT_EQ(m.Update(Along(s.q, s.v, kStep)), core::Status::kOk);
      const core::Transform Xp = m.FramePose(f);
      ASSERT_EQ(m.Update(Along(s.q, s.v, -kStep)), core::Status::kOk);
      const core::Transform Xm = m.FramePose(f);
      Vec6 fd;
      fd.head<3>() = (Xp * p - Xm * p) / (2.0 * kStep);
      fd.tail<3>() = AngularRate(Xp.R, Xm.R, kStep);
      ASSERT_EQ(m.Update(s.q, s.v), core::Status::kOk);
      m.ComputeFrameJacobian(f, p, &J);
      const double e = RelError(Vec6(J * s.v), fd);
      worst = std::max(worst, e);
      ASSERT_LE(e, kFdTol) << name << " sample " << i;
      ASSERT_LE(RelError(m.FrameVelocity(f, p), Vec6(J * s.v)), 1e-13) << name;
    }
  }
  std::printf("  worst relative error J v vs d/dt pose: %.2e\n", worst);
}

TEST(RobotModelTest, FrameBiasMatchesDerivativeOfJacobianTimesVelocity) {
  const RobotModel model = MakeModel();
  RobotData m(model);
  std::mt19937 rng(22);
  Matrix6xNv Jp;
  Matrix6xNv Jm;
  double worst = 0.0;
  for (int i = 0; i < kSamples; ++i) {
    const State s = RandomState(rng);
    for (const char* name : kCheckedFrames) {
      const int f = model.FrameIndex(name);
      for (const Vec3& p : SoleCorners()) {
        ASSERT_EQ(m.Update(Along(s.q, s.v, kStep)), core::Status::kOk);
        m.ComputeFrameJacobian(f, p, &Jp);
        ASSERT_EQ(m.Update(Along(s.q, s.v, -kStep)), core::Status::kOk);
        m.ComputeFrameJacobian(f, p, &Jm);
        const Vec6 fd = (Jp - Jm) * s.v / (2.0 * kStep);
        ASSERT_EQ(m.Update(s.q, s.v), core::Status::kOk);
        const double e = RelError(m.FrameBias(f, p), fd);
        worst = std::max(worst, e);
        ASSERT_LE(e, kFdTol) << name << " sample " << i;
      }
    }
  }
  std::printf("  worst relative error Jdot v vs d/dt (J v): %.2e\n", worst);
}

TEST(RobotModelTest, ComJacobianMatchesFiniteDifferenceOfCom) {
  const RobotModel model = MakeModel();
  RobotData m(model);
  std::mt19937 rng(23);
  Matrix3xNv J;
  Matrix3xNv fd;
  for (int i = 0; i < 10; ++i) {
    const State s = RandomState(rng);
    for (int c = 0; c < core::kNv; ++c) {
      const core::VelocityVector e = core::VelocityVector::Unit(c);
      ASSERT_EQ(m.Update(Along(s.q, e, kStep)), core::Status::kOk);
      const Vec3 plus = m.com_position();
      ASSERT_EQ(m.Update(Along(s.q, e, -kStep)), core::Status::kOk);
      fd.col(c) = (plus - m.com_position()) / (2.0 * kStep);
    }
    ASSERT_EQ(m.Update(s.q, s.v), core::Status::kOk);
    m.ComputeComJacobian(&J);
    EXPECT_LE(RelError(J, fd), kFdTol) << "sample " << i;
    EXPECT_LE(RelError(m.com_velocity(), Vec3(J * s.v)), 1e-13);
  }
}

TEST(RobotModelTest, ComBiasMatchesDerivativeOfComJacobianTimesVelocity) {
  const RobotModel model = MakeModel();
  RobotData m(model);
  std::mt19937 rng(24);
  Matrix3xNv Jp;
  Matrix3xNv Jm;
  for (int i = 0; i < kSamples; ++i) {
    const State s = RandomState(rng);
    ASSERT_EQ(m.Update(Along(s.q, s.v, kStep)), core::Status::kOk);
    m.ComputeComJacobian(&Jp);
    ASSERT_EQ(m.Update(Along(s.q, s.v, -kStep)), core::Status::kOk);
    m.ComputeComJacobian(&Jm);
    const Vec3 fd = (Jp - Jm) * s.v / (2.0 * kStep);
    ASSERT_EQ(m.Update(s.q, s.v), core::Status::kOk);
    EXPECT_LE(RelError(m.ComputeComBias(), fd), kFdTol) << "sample " << i;
  }
}

// ------------------------------------------------------------------------------------------------------------
// Centroidal quantities
// ------------------------------------------------------------------------------------------------------------

TEST(RobotModelTest, CentroidalMomentumMatchesSumOverBodies) {
  const RobotModel model = MakeModel();
  RobotData m(model);
  const auto& d = Draco3();
  std::mt19937 rng(31);
  Matrix6xNv A_G;
  Matrix3xNv J_C;
  for (int i = 0; i < kSamples; ++i) {
    const State s = RandomState(rng);
    const BodyRates r = FiniteDifferenceBodyRates(&m, s.q, s.v);
    ASSERT_EQ(m.Update(s.q, s.v), core::Status::kOk);
    // h_G = sum_i [m_i v_i; I_i w_i + m_i (c_i - c) x v_i], body rates from finite differences only.
    Vec6 sum = Vec6::Zero();
    for (int b = 0; b < core::kNumBodies; ++b) {
      const auto k = static_cast<std::size_t>(b);
      const core::Transform& X = m.body_pose(b);
      const Vec3 c_i = X * d.bodies[k].com;
      const Mat3 I_W = X.R * d.bodies[k].inertia * X.R.transpose();
      sum.head<3>() += d.bodies[k].mass * r.v_com[k];
      sum.tail<3>() += I_W * r.w[k] + d.bodies[k].mass * (c_i - m.com_position()).cross(r.v_com[k]);
    }
    m.ComputeCentroidalMatrix(&A_G);
    m.ComputeComJacobian(&J_C);
    EXPECT_LE(RelError(m.centroidal_momentum(), sum), kFdTol) << "sample " << i;
    EXPECT_LE(RelError(Vec6(A_G * s.v), m.centroidal_momentum()), 1e-13) << "sample " << i;
    EXPECT_LE(RelError(Matrix3xNv(A_G.topRows<3>()), Matrix3xNv(model.total_mass() * J_C)), 1e-14);
  }
}

TEST(RobotModelTest, CentroidalBiasMatchesDerivativeOfCentroidalMomentum) {
  const RobotModel model = MakeModel();
  RobotData m(model);
  std::mt19937 rng(32);
  Matrix6xNv Ap;
  Matrix6xNv Am;
  for (int i = 0; i < kSamples; ++i) {
    const State s = RandomState(rng);
    ASSERT_EQ(m.Update(Along(s.q, s.v, kStep)), core::Status::kOk);
    m.ComputeCentroidalMatrix(&Ap);
    ASSERT_EQ(m.Update(Along(s.q, s.v, -kStep)), core::Status::kOk);
    m.ComputeCentroidalMatrix(&Am);
    const Vec6 fd = (Ap - Am) * s.v / (2.0 * kStep);
    ASSERT_EQ(m.Update(s.q, s.v), core::Status::kOk);
    EXPECT_LE(RelError(m.ComputeCentroidalBias(), fd), kFdTol) << "sample " << i;
  }
}

// ------------------------------------------------------------------------------------------------------------
// Dynamics: energy and algebraic consistency
// ------------------------------------------------------------------------------------------------------------

TEST(RobotModelTest, MassMatrixMatchesKineticEnergy) {
  const RobotModel model = MakeModel();
  RobotData m(model);
  std::mt19937 rng(41);
  MatrixNv M;
  for (int i = 0; i < kSamples; ++i) {
    const State s = RandomState(rng);
    const double T = KineticEnergy(&m, s.q, s.v);
    ASSERT_EQ(m.Update(s.q), core::Status::kOk);
    m.ComputeMassMatrix(&M);
    EXPECT_NEAR(0.5 * s.v.dot(M * s.v), T, kFdTol * T) << "sample " << i;
    EXPECT_EQ(M, M.transpose());
  }
}

// Along q(t) with constant v, d/dt (1/2 v^T M v) = 1/2 v^T Mdot v = v^T C v (Mdot - 2C is skew): checks the
// Coriolis part of h against finite differences of the mass matrix.
TEST(RobotModelTest, CoriolisPowerEqualsRateOfKineticEnergy) {
  const RobotModel model = MakeModel();
  RobotData m(model);
  std::mt19937 rng(42);
  MatrixNv Mp;
  MatrixNv Mm;
  core::VelocityVector h;
  core::VelocityVector g;
  for (int i = 0; i < kSamples; ++i) {
    const State s = RandomState(rng);
    ASSERT_EQ(m.Update(Along(s.q, s.v, kStep)), core::Status::kOk);
    m.ComputeMassMatrix(&Mp);
    ASSERT_EQ(m.Update(Along(s.q, s.v, -kStep)), core::Status::kOk);
    m.ComputeMassMatrix(&Mm);
    const double fd = 0.5 * s.v.dot((Mp - Mm) * s.v) / (2.0 * kStep);
    ASSERT_EQ(m.Update(s.q, s.v), core::Status::kOk);
    m.ComputeNonlinearEffects(&h);
    m.ComputeGravity(&g);
    EXPECT_NEAR(s.v.dot(h - g), fd, kFdTol * std::max(1.0, std::abs(fd))) << "sample " << i;
  }
}

// h(q, v) = sum_i J_i^T [m_i (a_i + g e_z); I_i alpha_i + w_i x I_i w_i] (Newton and Euler for each body, with
// J_i the world-aligned Jacobian of body i's CoM, and a_i, alpha_i = d/dt (J_i v) at v-dot = 0 by central
// differences): an independent check of the whole bias vector, gyroscopic terms included.
TEST(RobotModelTest, NonlinearEffectsEqualProjectedNewtonEulerEquationsOfEveryBody) {
  const RobotModel model = MakeModel();
  RobotData m(model);
  const auto& d = Draco3();
  // The frame of each body (its link frame, identity in the body).
  std::array<int, core::kNumBodies> body_frame{};
  for (int b = 0; b < core::kNumBodies; ++b) {
    body_frame[static_cast<std::size_t>(b)] = model.FrameIndex(d.bodies[static_cast<std::size_t>(b)].name.view());
    ASSERT_GE(body_frame[static_cast<std::size_t>(b)], 0);
  }
  std::mt19937 rng(45);
  Matrix6xNv J;
  core::VelocityVector h;
  for (int i = 0; i < kSamples; ++i) {
    const State s = RandomState(rng);
    core::VelocityVector expected = core::VelocityVector::Zero();
    for (int b = 0; b < core::kNumBodies; ++b) {
      const auto k = static_cast<std::size_t>(b);
      const Vec3& c = d.bodies[k].com;
      ASSERT_EQ(m.Update(Along(s.q, s.v, kStep)), core::Status::kOk);
      m.ComputeFrameJacobian(body_frame[k], c, &J);
      const Vec6 plus = J * s.v;
      ASSERT_EQ(m.Update(Along(s.q, s.v, -kStep)), core::Status::kOk);
      m.ComputeFrameJacobian(body_frame[k], c, &J);
      const Vec6 acc = (plus - J * s.v) / (2.0 * kStep);
      ASSERT_EQ(m.Update(s.q), core::Status::kOk);
      m.ComputeFrameJacobian(body_frame[k], c, &J);
      const Vec6 vel = J * s.v;
      const Mat3& R = m.body_pose(b).R;
      const Mat3 I_W = R * d.bodies[k].inertia * R.transpose();
      const Vec3 w = vel.tail<3>();
      Vec6 wrench;
      wrench.head<3>() = d.bodies[k].mass * (acc.head<3>() + Vec3(0.0, 0.0, kGravity));
      wrench.tail<3>() = I_W * acc.tail<3>() + w.cross(I_W * w);
      expected += J.transpose() * wrench;
    }
    ASSERT_EQ(m.Update(s.q, s.v), core::Status::kOk);
    m.ComputeNonlinearEffects(&h);
    EXPECT_LE(RelError(h, expected), kFdTol) << "sample " << i;
  }
}

// The generalised gravity is minus the gradient of the potential energy m g z_C: g(q) = m g J_C^T e_z.
TEST(RobotModelTest, GravityIsGradientOfPotentialEnergy) {
  const RobotModel model = MakeModel();
  RobotData m(model);
  std::mt19937 rng(43);
  core::VelocityVector g;
  core::VelocityVector h;
  Matrix3xNv J_C;
  for (int i = 0; i < kSamples; ++i) {
    const State s = RandomState(rng);
    ASSERT_EQ(m.Update(s.q), core::Status::kOk);
    m.ComputeGravity(&g);
    m.ComputeNonlinearEffects(&h);
    m.ComputeComJacobian(&J_C);
    const core::VelocityVector expected = model.total_mass() * kGravity * J_C.row(2).transpose();
    EXPECT_LE(RelError(g, expected), 1e-13) << "sample " << i;
    EXPECT_LE(RelError(h, g), 1e-15) << "sample " << i;  // v = 0
  }
}

TEST(RobotModelTest, InverseDynamicsEqualsMassMatrixTimesAccelerationPlusNonlinearEffects) {
  const RobotModel model = MakeModel();
  RobotData m(model);
  std::mt19937 rng(44);
  MatrixNv M;
  core::VelocityVector h;
  core::VelocityVector tau;
  for (int i = 0; i < kSamples; ++i) {
    const State s = RandomState(rng);
    ASSERT_EQ(m.Update(s.q, s.v), core::Status::kOk);
    m.ComputeMassMatrix(&M);
    m.ComputeNonlinearEffects(&h);
    m.ComputeInverseDynamics(s.a, &tau);
    EXPECT_LE(RelError(tau, core::VelocityVector(M * s.a + h)), 1e-13) << "sample " << i;
  }
}

// ------------------------------------------------------------------------------------------------------------
// Composite inertia and configuration space
// ------------------------------------------------------------------------------------------------------------

TEST(RobotModelTest, LockedInertiaAtNominalStanceIsSymmetricPositiveDefiniteAndFrameInvariant) {
  const RobotModel model = MakeModel();
  RobotData m(model);
  const auto& d = Draco3();
  const core::ConfigVector q = NominalStance(0.833);
  ASSERT_EQ(m.Update(q), core::Status::kOk);
  const Mat3 I = m.ComputeLockedInertiaBase();
  std::printf("  nominal stance: CoM z %.4f m (base at 0.833 m); locked inertia about the CoM, base axes:\n",
              m.com_position().z());
  for (int r = 0; r < 3; ++r) std::printf("    %10.6f %10.6f %10.6f\n", I(r, 0), I(r, 1), I(r, 2));
  EXPECT_EQ(I, I.transpose());
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(I);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.1);
  // Independent sum over bodies (parallel-axis theorem about the CoM).
  Mat3 sum = Mat3::Zero();
  for (int b = 0; b < core::kNumBodies; ++b) {
    const auto k = static_cast<std::size_t>(b);
    const core::Transform& X = m.body_pose(b);
    const Vec3 r = X * d.bodies[k].com - m.com_position();
    sum += X.R * d.bodies[k].inertia * X.R.transpose() +
           d.bodies[k].mass * (r.squaredNorm() * Mat3::Identity() - r * r.transpose());
  }
  EXPECT_LE(RelError(m.ComputeLockedInertiaWorld(), sum), 1e-13);
  // The base-axes inertia does not depend on where the base is or how it is turned.
  core::ConfigVector q2 = q;
  q2.head<3>() = Vec3(3.0, -2.0, 0.4);
  q2.segment<4>(3) = core::Quat(Eigen::AngleAxisd(0.7, Vec3(1.0, 2.0, 3.0).normalized())).coeffs();
  ASSERT_EQ(m.Update(q2), core::Status::kOk);
  EXPECT_LE(RelError(m.ComputeLockedInertiaBase(), I), 1e-12);
  // Symmetric stance: the robot's mirror plane x-z makes the xy and yz products of inertia small.
  EXPECT_LT(std::abs(I(0, 1)), 0.02);
  EXPECT_LT(std::abs(I(1, 2)), 0.02);
}

TEST(RobotModelTest, IntegrateFollowsAConstantTwist) {
  std::mt19937 rng(51);
  for (int i = 0; i < 20; ++i) {
    const State s = RandomState(rng);
    const core::VelocityVector dq = 0.3 * s.v;
    EXPECT_LE(RelError(Integrate(s.q, core::VelocityVector::Zero()), s.q), 1e-15);
    // exp(2x) = exp(x) exp(x) for a constant body twist.
    EXPECT_LE(RelError(Integrate(Integrate(s.q, dq), dq), Integrate(s.q, 2.0 * dq)), 1e-13);
    // Tiny rotations take the series branch and agree with the closed form.
    core::VelocityVector tiny = 1e-6 * s.v;
    const core::ConfigVector a = Integrate(s.q, tiny);
    const core::ConfigVector b = Integrate(Integrate(s.q, 0.5 * tiny), 0.5 * tiny);
    EXPECT_LE(RelError(a, b), 1e-15);
  }
}

}  // namespace
}  // namespace strider::model::test
