// SPDX-License-Identifier: MIT
// RobotModel against DART 6.12 on the same URDF over 100+ random states (relative error: RelError, max norm).
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "control/model/robot_model.hpp"
#include "tests/control/model/dart_reference.hpp"
#include "tests/control/model/model_test_util.hpp"

namespace strider::model::test {
namespace {

constexpr int kSamples = 120;
constexpr double kTol = 1e-9;

class RobotModelDartTest : public ::testing::Test {
 protected:
  // Under ASan, Eigen switches to its own aligned allocator (no __SANITIZE_ADDRESS__ -> EIGEN_MALLOC_ALREADY_ALIGNED
  // 0), while the uninstrumented libdart allocates Eigen objects with plain malloc: freeing the dynamic matrices
  // DART returns by value would then corrupt the heap. The DART cross-check runs in the unsanitised builds.
  void SetUp() override {
#if defined(STRIDER_SANITIZED)
    GTEST_SKIP() << "DART reference is not compatible with Eigen's sanitizer allocator";
#endif
  }
  static void SetUpTestSuite() {
#if defined(STRIDER_SANITIZED)
    return;
#endif
    dart_ = std::make_unique<DartReference>(strider::test::ModelPath());
    model_ = std::make_unique<RobotModel>();
    ASSERT_EQ(model_->Init(Draco3()), core::Status::kOk) << model_->init_error();
    data_ = std::make_unique<RobotData>(*model_);
  }
  static void TearDownTestSuite() {
    dart_.reset();
    data_.reset();
    model_.reset();
  }
  // Sets the same state in both; returns it.
  State Set(std::mt19937& rng) {
    const State s = RandomState(rng);
    EXPECT_EQ(data_->Update(s.q, s.v), core::Status::kOk);
    dart_->SetState(s.q, s.v, s.a);
    return s;
  }
  // Tracks and prints the worst error of a quantity over the samples.
  struct Worst {
    const char* what;
    double err = 0.0;
    void See(double e) { err = std::max(err, e); }
    ~Worst() { std::printf("  worst relative error %-28s %.2e\n", what, err); }
  };

  static std::unique_ptr<DartReference> dart_;
  static std::unique_ptr<RobotModel> model_;
  static std::unique_ptr<RobotData> data_;
};

std::unique_ptr<DartReference> RobotModelDartTest::dart_;
std::unique_ptr<RobotModel> RobotModelDartTest::model_;
std::unique_ptr<RobotData> RobotModelDartTest::data_;

TEST_F(RobotModelDartTest, SkeletonHasTheSameDofsAndMass) {
  EXPECT_EQ(dart_->num_dofs(), core::kNv);
  EXPECT_NEAR(model_->total_mass(), dart_->TotalMass(), 1e-12 * dart_->TotalMass());
  EXPECT_NEAR(model_->total_mass(), 39.153, 1e-3);
}

TEST_F(RobotModelDartTest, MassMatrixMatchesDart) {
  std::mt19937 rng(1);
  Worst w{"mass matrix"};
  MatrixNv M;
  for (int i = 0; i < kSamples; ++i) {
    Set(rng);
    data_->ComputeMassMatrix(&M);
    const MatrixNv Md = dart_->MassMatrix();
    const double e = RelError(M, Md);
    w.See(e);
    ASSERT_LE(e, kTol) << "sample " << i;
    ASSERT_EQ(M, M.transpose());
  }
}

TEST_F(RobotModelDartTest, NonlinearEffectsAndGravityMatchDart) {
  std::mt19937 rng(2);
  Worst wh{"nonlinear effects C v + g"};
  Worst wg{"gravity g"};
  core::VelocityVector h;
  core::VelocityVector g;
  for (int i = 0; i < kSamples; ++i) {
    Set(rng);
    data_->ComputeNonlinearEffects(&h);
    data_->ComputeGravity(&g);
    const double eh = RelError(h, dart_->CoriolisAndGravity());
    const double eg = RelError(g, dart_->Gravity());
    wh.See(eh);
    wg.See(eg);
    ASSERT_LE(eh, kTol) << "sample " << i;
    ASSERT_LE(eg, kTol) << "sample " << i;
  }
}

TEST_F(RobotModelDartTest, InverseDynamicsMatchesDart) {
  std::mt19937 rng(3);
  Worst w{"inverse dynamics"};
  core::VelocityVector tau;
  for (int i = 0; i < kSamples; ++i) {
    const State s = Set(rng);
    data_->ComputeInverseDynamics(s.a, &tau);
    const double e = RelError(tau, dart_->InverseDynamics());
    w.See(e);
    ASSERT_LE(e, kTol) << "sample " << i;
  }
}

TEST_F(RobotModelDartTest, EveryFramePoseMatchesDart) {
  std::mt19937 rng(4);
  Worst w{"frame poses (all links)"};
  for (int i = 0; i < kSamples; ++i) {
    Set(rng);
    for (int f = 0; f < model_->num_frames(); ++f) {
      const core::Transform X = data_->FramePose(f);
      const core::Transform Xd = dart_->LinkPose(Draco3().frames[static_cast<std::size_t>(f)].name.view());
      const double e = std::max(RelError(X.R, Xd.R), RelError(X.p, Xd.p));
      w.See(e);
      ASSERT_LE(e, kTol) << "sample " << i << " frame " << Draco3().frames[static_cast<std::size_t>(f)].name.view();
    }
  }
}

TEST_F(RobotModelDartTest, FrameJacobiansVelocitiesAndBiasesMatchDart) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  Worst wj{"frame Jacobians"};
  Worst wv{"frame velocities"};
  Worst wb{"frame bias Jdot v"};
  Matrix6xNv J;
  for (int i = 0; i < kSamples; ++i) {
    Set(rng);
    for (const char* name : kCheckedFrames) {
      const int f = model_->FrameIndex(name);
      ASSERT_GE(f, 0) << name;
      // The origin, the sole corners (for the feet) or a random point, all fixed in the frame.
      std::array<Vec3, 5> points{Vec3::Zero(), Vec3(u(rng), u(rng), u(rng)), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
      if (std::string_view(name).find("foot") != std::string_view::npos) {
        const auto corners = SoleCorners();
        std::copy(corners.begin(), corners.end(), points.begin() + 1);
      }
      for (const Vec3& p : points) {
        data_->ComputeFrameJacobian(f, p, &J);
        const double ej = RelError(J, dart_->PointJacobian(name, p));
        const double ev = RelError(data_->FrameVelocity(f, p), dart_->PointVelocity(name, p));
        const double eb = RelError(data_->FrameBias(f, p), dart_->PointBias(name, p));
        wj.See(ej);
        wv.See(ev);
        wb.See(eb);
        ASSERT_LE(ej, kTol) << "sample " << i << " frame " << name;
        ASSERT_LE(ev, kTol) << "sample " << i << " frame " << name;
        ASSERT_LE(eb, kTol) << "sample " << i << " frame " << name;
      }
    }
  }
}

TEST_F(RobotModelDartTest, ComJacobianVelocityAndBiasMatchDart) {
  std::mt19937 rng(6);
  Worst wc{"CoM position"};
  Worst wj{"CoM Jacobian"};
  Worst wv{"CoM velocity"};
  Worst wb{"CoM bias Jdot_C v"};
  Matrix3xNv J;
  for (int i = 0; i < kSamples; ++i) {
    Set(rng);
    data_->ComputeComJacobian(&J);
    const double ec = RelError(data_->com_position(), dart_->Com());
    const double ej = RelError(J, dart_->ComJacobian());
    const double ev = RelError(data_->com_velocity(), dart_->ComVelocity());
    const double eb = RelError(data_->ComputeComBias(), dart_->ComBias());
    wc.See(ec);
    wj.See(ej);
    wv.See(ev);
    wb.See(eb);
    ASSERT_LE(ec, kTol) << "sample " << i;
    ASSERT_LE(ej, kTol) << "sample " << i;
    ASSERT_LE(ev, kTol) << "sample " << i;
    ASSERT_LE(eb, kTol) << "sample " << i;
  }
}

// DART's mass matrix base block, with its velocities [w_B; v_B], is the locked spatial inertia about the base
// origin in base axes: rotational block I_B, and the CoM offset from the coupling block. Moving I_B to the CoM by
// the parallel-axis theorem gives the composite inertia the SRBD MPC uses.
TEST_F(RobotModelDartTest, LockedInertiaAtNominalStanceMatchesDartBaseBlock) {
  const core::ConfigVector q = NominalStance(0.833);
  const core::VelocityVector zero = core::VelocityVector::Zero();
  ASSERT_EQ(data_->Update(q), core::Status::kOk);
  dart_->SetState(q, zero, zero);
  const MatrixNv M = dart_->MassMatrix();  // our order: [v_B, w_B, joints]
  const double m = M(0, 0);
  const Mat3 I_origin_B = M.block<3, 3>(3, 3);
  const core::Transform X_WB = data_->body_pose(0);
  const Vec3 c_B = X_WB.R.transpose() * (dart_->Com() - X_WB.p);
  const Mat3 I_dart = I_origin_B - m * (c_B.squaredNorm() * Mat3::Identity() - c_B * c_B.transpose());
  const Mat3 I_base = data_->ComputeLockedInertiaBase();
  const Mat3 I_world = data_->ComputeLockedInertiaWorld();
  std::printf("  locked inertia about the CoM at the nominal stance, base axes [kg m^2]:\n");
  for (int r = 0; r < 3; ++r) std::printf("    %10.6f %10.6f %10.6f\n", I_base(r, 0), I_base(r, 1), I_base(r, 2));
  std::printf("  CoM height above the base origin %.4f m, mass %.4f kg\n", c_B.z(), m);
  EXPECT_NEAR(m, model_->total_mass(), 1e-12 * m);
  EXPECT_LE(RelError(I_base, I_dart), kTol);
  EXPECT_LE(RelError(I_world, I_base), 1e-15);  // base upright: same axes
}

}  // namespace
}  // namespace strider::model::test
