// SPDX-License-Identifier: MIT
// Knee reduction: index functions equal the matrix G, round trips, and G^T M G against the kinetic energy of the
// reduced system.
#include "control/model/knee_coupling.hpp"

#include <gtest/gtest.h>

#include <random>

#include "control/model/robot_model.hpp"
#include "tests/control/model/model_test_util.hpp"

namespace strider::model::test {
namespace {

template <int R, int C>
Eigen::Matrix<double, R, C> RandomMatrix(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix<double, R, C> m;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) m(i, j) = u(rng);
  return m;
}

// A random configuration satisfying the rolling constraint q_jp = q_jd.
State CoupledState(std::mt19937& rng) {
  State s = RandomState(rng);
  s.q = ExpandConfiguration(ReduceConfiguration(s.q));
  s.v = ExpandVelocity(ReduceVelocity(s.v));
  s.a = ExpandVelocity(ReduceVelocity(s.a));
  return s;
}

TEST(KneeCouplingTest, IndexTablesFollowTheActuatedJointOrder) {
  EXPECT_EQ(kReducedKnee[0], 6 + 3);  // left knee = actuated joint 3
  EXPECT_EQ(kReducedKnee[1], 6 + 9);  // right knee = actuated joint 9
  EXPECT_EQ(kReducedToFull[static_cast<std::size_t>(kReducedKnee[0])], 6 + core::kKneeJd[0]);
  EXPECT_EQ(kReducedToFull[static_cast<std::size_t>(kReducedKnee[1])], 6 + core::kKneeJd[1]);
  EXPECT_EQ(kFullKneeJp[0], 6 + core::JointIndex(core::JointId::kLKneeFeJp));
  EXPECT_EQ(kFullKneeJp[1], 6 + core::JointIndex(core::JointId::kRKneeFeJp));
  for (int i = 0; i < 6; ++i) EXPECT_EQ(kReducedToFull[static_cast<std::size_t>(i)], i);
  const MatrixNvxNr G = KneeCouplingMatrix();
  // Every full coordinate is driven by exactly one reduced one; knee columns drive two (jp and jd).
  for (int r = 0; r < core::kNv; ++r) EXPECT_EQ(G.row(r).sum(), 1.0) << r;
  for (int c = 0; c < core::kNvReduced; ++c)
    EXPECT_EQ(G.col(c).sum(), (c == kReducedKnee[0] || c == kReducedKnee[1]) ? 2.0 : 1.0) << c;
}

TEST(KneeCouplingTest, IndexFunctionsEqualProductsWithG) {
  std::mt19937 rng(61);
  const MatrixNvxNr G = KneeCouplingMatrix();
  for (int i = 0; i < 20; ++i) {
    const core::ReducedVector vr = RandomMatrix<core::kNvReduced, 1>(rng);
    const core::VelocityVector h = RandomMatrix<core::kNv, 1>(rng);
    const Matrix6xNv J6 = RandomMatrix<6, core::kNv>(rng);
    const Matrix3xNv J3 = RandomMatrix<3, core::kNv>(rng);
    MatrixNv M = RandomMatrix<core::kNv, core::kNv>(rng);
    M = (M + M.transpose()).eval();
    EXPECT_EQ(ExpandVelocity(vr), G * vr);
    EXPECT_LE(RelError(ReduceForce(h), core::ReducedVector(G.transpose() * h)), 1e-15);
    Matrix6xNr J6r;
    Matrix3xNr J3r;
    ReduceJacobian<6>(J6, &J6r);
    ReduceJacobian<3>(J3, &J3r);
    EXPECT_LE(RelError(J6r, Matrix6xNr(J6 * G)), 1e-15);
    EXPECT_LE(RelError(J3r, Matrix3xNr(J3 * G)), 1e-15);
    MatrixNr Mr;
    ReduceMassMatrix(M, &Mr);
    EXPECT_LE(RelError(Mr, MatrixNr(G.transpose() * M * G)), 1e-15);
    EXPECT_EQ(Mr, Mr.transpose());
  }
}

TEST(KneeCouplingTest, ReduceAndExpandRoundTrip) {
  std::mt19937 rng(62);
  const MatrixNvxNr G = KneeCouplingMatrix();
  for (int i = 0; i < 20; ++i) {
    const core::ReducedVector vr = RandomMatrix<core::kNvReduced, 1>(rng);
    EXPECT_EQ(ReduceVelocity(ExpandVelocity(vr)), vr);
    const core::VelocityVector v = ExpandVelocity(vr);
    for (int leg = 0; leg < 2; ++leg)
      EXPECT_EQ(v(kFullKneeJp[static_cast<std::size_t>(leg)]), v(6 + core::kKneeJd[static_cast<std::size_t>(leg)]));
    const ReducedConfigVector qr = RandomMatrix<7 + core::kNumActuated, 1>(rng);
    const core::ConfigVector q = ExpandConfiguration(qr);
    EXPECT_EQ(ReduceConfiguration(q), qr);
    for (int leg = 0; leg < 2; ++leg)
      EXPECT_EQ(q(7 + core::kKneeJp[static_cast<std::size_t>(leg)]),
                q(7 + core::kKneeJd[static_cast<std::size_t>(leg)]));
    // Torques: the passive jp gets none, and G^T recovers the reduced generalised force.
    const core::ReducedVector tau_r = RandomMatrix<core::kNvReduced, 1>(rng);
    const core::VelocityVector tau = ExpandTorque(tau_r);
    EXPECT_EQ(tau(kFullKneeJp[0]), 0.0);
    EXPECT_EQ(tau(kFullKneeJp[1]), 0.0);
    EXPECT_EQ(ReduceForce(tau), tau_r);
    EXPECT_EQ(core::ReducedVector(G.transpose() * tau), tau_r);
  }
}

TEST(KneeCouplingTest, ReducedJacobianTimesReducedVelocityEqualsJacobianTimesExpandedVelocity) {
  RobotModel model;
  ASSERT_EQ(model.Init(Draco3()), core::Status::kOk);
  RobotData m(model);
  std::mt19937 rng(63);
  Matrix6xNv J;
  Matrix6xNr Jr;
  for (int i = 0; i < 20; ++i) {
    const State s = CoupledState(rng);
    ASSERT_EQ(m.Update(s.q, s.v), core::Status::kOk);
    const core::ReducedVector vr = ReduceVelocity(s.v);
    for (const char* name : kCheckedFrames) {
      m.ComputeFrameJacobian(model.FrameIndex(name), Vec3(0.11, 0.05, 0.0), &J);
      ReduceJacobian<6>(J, &Jr);
      EXPECT_LE(RelError(Vec6(Jr * vr), Vec6(J * ExpandVelocity(vr))), 1e-14) << name;
      EXPECT_LE(RelError(Vec6(Jr * vr), m.FrameVelocity(model.FrameIndex(name), Vec3(0.11, 0.05, 0.0))), 1e-13);
    }
  }
}

// M_r(a, b) by polarisation of the reduced system's kinetic energy: 2 T(e_a) on the diagonal and
// (T(e_a + e_b) - T(e_a - e_b)) / 2 off it, with T from finite differences of the body poses along the
// constrained motion q(t) = Integrate(q, t G v_r) (which keeps q_jp = q_jd).
TEST(KneeCouplingTest, ReducedMassMatrixMatchesKineticEnergyOfTheReducedSystem) {
  RobotModel model;
  ASSERT_EQ(model.Init(Draco3()), core::Status::kOk);
  RobotData m(model);
  std::mt19937 rng(64);
  for (int sample = 0; sample < 3; ++sample) {
    const State s = CoupledState(rng);
    MatrixNr fd;
    for (int a = 0; a < core::kNvReduced; ++a) {
      const core::ReducedVector ea = core::ReducedVector::Unit(a);
      fd(a, a) = 2.0 * KineticEnergy(&m, s.q, ExpandVelocity(ea));
      for (int b = 0; b < a; ++b) {
        const core::ReducedVector eb = core::ReducedVector::Unit(b);
        fd(a, b) =
            0.5 * (KineticEnergy(&m, s.q, ExpandVelocity(ea + eb)) - KineticEnergy(&m, s.q, ExpandVelocity(ea - eb)));
        fd(b, a) = fd(a, b);
      }
    }
    MatrixNv M;
    MatrixNr Mr;
    ASSERT_EQ(m.Update(s.q), core::Status::kOk);
    m.ComputeMassMatrix(&M);
    ReduceMassMatrix(M, &Mr);
    const double e = RelError(Mr, fd);
    std::printf("  sample %d: relative error G^T M G vs kinetic-energy polarisation %.2e\n", sample, e);
    EXPECT_LE(e, 1e-6);
  }
}

// The reduced equation of motion M_r a_r + h_r = tau_r is G^T of the full one along the constrained motion.
TEST(KneeCouplingTest, ReducedDynamicsEqualProjectedInverseDynamics) {
  RobotModel model;
  ASSERT_EQ(model.Init(Draco3()), core::Status::kOk);
  RobotData m(model);
  std::mt19937 rng(65);
  MatrixNv M;
  MatrixNr Mr;
  core::VelocityVector h;
  core::VelocityVector tau;
  for (int i = 0; i < 20; ++i) {
    const State s = CoupledState(rng);
    ASSERT_EQ(m.Update(s.q, s.v), core::Status::kOk);
    m.ComputeMassMatrix(&M);
    m.ComputeNonlinearEffects(&h);
    m.ComputeInverseDynamics(s.a, &tau);
    ReduceMassMatrix(M, &Mr);
    const core::ReducedVector ar = ReduceVelocity(s.a);
    EXPECT_LE(RelError(ReduceForce(tau), core::ReducedVector(Mr * ar + ReduceForce(h))), 1e-13);
  }
}

}  // namespace
}  // namespace strider::model::test
