// SPDX-License-Identifier: MIT
// The whole-body controller at DRACO3 configurations: torques against the model's inverse dynamics, contact
// constraints, friction and torque limits, swing tracking, bad input, no allocation.
#include "control/wbc/whole_body_controller.hpp"

#include <gtest/gtest.h>

#include <random>

#include "control/model/knee_coupling.hpp"
#include "firmware/alloc_counter/alloc_counter.hpp"
#include "firmware/loaders/urdf_loader.hpp"
#include "firmware/loaders/params.hpp"
#include "tests/support/test_paths.hpp"

namespace strider::wbc {
namespace {

using core::Vec3;

class WholeBodyControllerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    desc_ = config::LoadUrdf(test::ModelPath());
    params_ = firmware::DefaultParams(desc_);
    ASSERT_EQ(model_.Init(desc_), core::Status::kOk);
    cfg_ = params_.wbc;
    cfg_.left_sole_frame = model_.FrameIndex("l_foot_contact");
    cfg_.right_sole_frame = model_.FrameIndex("r_foot_contact");
    cfg_.torso_frame = model_.FrameIndex("torso_link");
    ASSERT_EQ(wbc_.Init(cfg_), core::Status::kOk);
    // Nominal stance with the soles on z = 0, then a small random perturbation of the joints and velocities.
    model::ReducedConfigVector qr = model::ReducedConfigVector::Zero();
    qr(6) = 1.0;
    qr.tail<core::kNumActuated>() = params_.posture;
    q_ = model::ExpandConfiguration(qr);
    ASSERT_EQ(data_.Update(q_), core::Status::kOk);
    q_.head<3>() = -0.5 * (data_.FramePose(cfg_.left_sole_frame).p + data_.FramePose(cfg_.right_sole_frame).p);
    v_.setZero();
    Update();
  }
  void Update() { ASSERT_EQ(data_.Update(q_, v_), core::Status::kOk); }
  core::ActuatedVector Joints() const { return model::ReduceConfiguration(q_).tail<core::kNumActuated>(); }
  core::ActuatedVector Rates() const { return model::ReduceVelocity(v_).tail<core::kNumActuated>(); }

  // A reference that asks for the current state (a static hold).
  WbcReference Hold() {
    WbcReference r;
    r.com_pos = data_.com_position();
    const core::Transform X = data_.FramePose(cfg_.torso_frame);
    r.base_ori = core::Quat(X.R);
    r.posture = Joints();
    for (int f = 0; f < 2; ++f) {
      const auto i = static_cast<std::size_t>(f);
      r.foot_pos[i] = data_.FramePose(f == 0 ? cfg_.left_sole_frame : cfg_.right_sole_frame).p;
      r.force[i] = Vec3(0, 0, 0.5 * model_.total_mass() * model::kGravity);
    }
    return r;
  }

  core::RobotDescription desc_;
  firmware::ControllerParams params_;
  model::RobotModel model_;
  model::RobotData data_{model_};
  WbcConfig cfg_;
  WholeBodyController wbc_;
  core::ConfigVector q_;
  core::VelocityVector v_;
};

// Independent check of the torque map: tau_full = RNEA(q, v, G qdd) - sum_c J_c^T f_c with the corner Jacobians
// taken from the model's point-Jacobian path; its knee reduction must be [0 (base); the WBC's tau (actuated)].
void ExpectDynamicsConsistent(model::RobotData& data, const WbcConfig& cfg, const WbcOutput& out) {
  core::VelocityVector tau_full;
  data.ComputeInverseDynamics(model::ExpandVelocity(out.qdd), &tau_full);
  model::Matrix6xNv J;
  for (int f = 0; f < 2; ++f) {
    for (int c = 0; c < core::kWbcPointsPerFoot; ++c) {
      data.ComputeFrameJacobian(f == 0 ? cfg.left_sole_frame : cfg.right_sole_frame,
                                 cfg.corners[static_cast<std::size_t>(c)], &J);
      tau_full -= J.topRows<3>().transpose() * out.corner_force[static_cast<std::size_t>(f)][static_cast<std::size_t>(c)];
    }
  }
  const core::ReducedVector tau_r = model::ReduceForce(tau_full);
  const double scale = 1.0 + out.tau.cwiseAbs().maxCoeff();
  EXPECT_LT(tau_r.head<6>().cwiseAbs().maxCoeff(), 1e-7 * scale) << "base rows: " << tau_r.head<6>().transpose();
  EXPECT_LT((tau_r.tail<core::kNumActuated>() - out.tau).cwiseAbs().maxCoeff(), 1e-7 * scale);
}

void ExpectContactLimits(const WbcConfig& cfg, const WbcOutput& out, const std::array<bool, 2>& stance) {
  for (int f = 0; f < 2; ++f) {
    for (const Vec3& fc : out.corner_force[static_cast<std::size_t>(f)]) {
      if (!stance[static_cast<std::size_t>(f)]) {
        EXPECT_EQ(fc.norm(), 0.0);
        continue;
      }
      EXPECT_GE(fc.z(), cfg.fz_min - 1e-7);
      EXPECT_LE(fc.z(), cfg.fz_max + 1e-7);
      EXPECT_LE(std::abs(fc.x()), cfg.mu * fc.z() + 1e-7);
      EXPECT_LE(std::abs(fc.y()), cfg.mu * fc.z() + 1e-7);
    }
  }
  for (int a = 0; a < core::kNumActuated; ++a) EXPECT_LE(std::abs(out.tau(a)), cfg.tau_limit(a) + 1e-6) << a;
}

TEST_F(WholeBodyControllerTest, TorquesMatchTheModelsInverseDynamicsAtRandomStates) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 30; ++trial) {
    core::ReducedVector vr = core::ReducedVector::Zero();
    for (int k = 0; k < core::kNvReduced; ++k) vr(k) = (k < 6 ? 0.05 : 0.3) * u(rng);
    v_ = model::ExpandVelocity(vr);
    Update();
    WbcReference ref = Hold();
    ref.com_pos += Vec3(0.02 * u(rng), 0.02 * u(rng), 0.01 * u(rng));
    WbcOutput out;
    ASSERT_EQ(wbc_.Step(data_, ref, Joints(), Rates(), &out), core::Status::kOk) << trial;
    ExpectDynamicsConsistent(data_, cfg_, out);
    ExpectContactLimits(cfg_, out, {true, true});
  }
}

TEST_F(WholeBodyControllerTest, AStaticHoldCarriesTheWeightWithStillFeet) {
  WbcOutput out;
  ASSERT_EQ(wbc_.Step(data_, Hold(), Joints(), Rates(), &out), core::Status::kOk);
  const double weight = model_.total_mass() * model::kGravity;
  EXPECT_NEAR(out.foot_force[0].z() + out.foot_force[1].z(), weight, 0.02 * weight);
  EXPECT_NEAR(out.foot_force[0].z(), out.foot_force[1].z(), 0.1 * weight);
  // The stance constraint: zero sole accelerations at rest.
  model::Matrix6xNv J;
  model::Matrix6xNr Jr;
  for (int sole : {cfg_.left_sole_frame, cfg_.right_sole_frame}) {
    data_.ComputeFrameJacobian(sole, &J);
    model::ReduceJacobian<6>(J, &Jr);
    EXPECT_LT((Jr * out.qdd + data_.FrameBias(sole, Vec3::Zero())).norm(), 1e-8);
  }
  ExpectDynamicsConsistent(data_, cfg_, out);
}

TEST_F(WholeBodyControllerTest, ASwingFootFollowsItsAccelerationAndCarriesNoForce) {
  WbcReference ref = Hold();
  ref.stance = {true, false};
  ref.force[1].setZero();
  // Lift the right foot at 2 m/s^2 from rest at the current pose.
  ref.foot_acc[1] = Vec3(0, 0, 2.0);
  ref.com_pos.y() = data_.FramePose(cfg_.left_sole_frame).p.y();  // CoM over the stance foot
  WbcOutput out;
  ASSERT_EQ(wbc_.Step(data_, ref, Joints(), Rates(), &out), core::Status::kOk);
  model::Matrix6xNv J;
  model::Matrix6xNr Jr;
  data_.ComputeFrameJacobian(cfg_.right_sole_frame, &J);
  model::ReduceJacobian<6>(J, &Jr);
  const Eigen::Matrix<double, 6, 1> a = Jr * out.qdd + data_.FrameBias(cfg_.right_sole_frame, Vec3::Zero());
  EXPECT_NEAR(a(2), 2.0, 0.3);  // soft task: close, not exact
  EXPECT_EQ(out.foot_force[1].norm(), 0.0);
  ExpectContactLimits(cfg_, out, {true, false});
  ExpectDynamicsConsistent(data_, cfg_, out);
  // The command for the swing leg uses the swing gains.
  EXPECT_DOUBLE_EQ(out.cmd.joint[6].kp, cfg_.kp_swing(6));
}

TEST_F(WholeBodyControllerTest, RejectsBadInputWithoutTouchingTheOutput) {
  WbcOutput out;
  out.tau.setConstant(7.0);
  WbcReference ref = Hold();
  ref.com_pos.x() = std::nan("");
  EXPECT_EQ(wbc_.Step(data_, ref, Joints(), Rates(), &out), core::Status::kInvalidInput);
  ref = Hold();
  ref.stance = {false, false};
  EXPECT_EQ(wbc_.Step(data_, ref, Joints(), Rates(), &out), core::Status::kInvalidInput);
  EXPECT_EQ(out.tau(0), 7.0);
  WholeBodyController uninitialised;
  EXPECT_EQ(uninitialised.Step(data_, Hold(), Joints(), Rates(), &out), core::Status::kNotInitialised);
  WbcConfig bad = cfg_;
  bad.mu = -1.0;
  EXPECT_EQ(uninitialised.Init(bad), core::Status::kInvalidInput);
}

// The QP cap's fall-back: a capped iterate is commanded only within capped_accept_violation (then it is exact on
// the dynamics), else Step returns kIterationLimit without touching the output; both are counted in stats().
TEST_F(WholeBodyControllerTest, ACappedQpIsCheckedCountedAndEitherCommandedOrHeld) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  core::ReducedVector vr = core::ReducedVector::Zero();
  for (int k = 6; k < core::kNvReduced; ++k) vr(k) = 0.3 * u(rng);
  v_ = model::ExpandVelocity(vr);
  Update();
  WbcReference ref = Hold();
  ref.com_pos += Vec3(0.02, -0.015, 0.01);
  WbcOutput free_out;
  ASSERT_EQ(wbc_.Step(data_, ref, Joints(), Rates(), &free_out), core::Status::kOk);
  ASSERT_GE(free_out.qp_iterations, 3) << "the test needs a tick with active-set changes";
  EXPECT_FALSE(free_out.qp_capped);
  EXPECT_EQ(wbc_.stats().solves, 1u);
  EXPECT_EQ(wbc_.stats().capped, 0u);

  WbcConfig capped_cfg = cfg_;
  capped_cfg.qp.max_iterations = 1;
  capped_cfg.qp.warm_start = false;
  WholeBodyController strict;
  ASSERT_EQ(strict.Init(capped_cfg), core::Status::kOk);
  WbcOutput held;
  held.tau.setConstant(7.0);
  EXPECT_EQ(strict.Step(data_, ref, Joints(), Rates(), &held), core::Status::kIterationLimit);
  EXPECT_TRUE(held.qp_capped);
  EXPECT_EQ(held.qp_iterations, 1);
  EXPECT_GT(held.qp_violation, capped_cfg.capped_accept_violation);
  EXPECT_EQ(held.tau(0), 7.0);  // no command from a rejected iterate: the caller holds its previous one
  EXPECT_EQ(strict.stats().capped, 1u);
  EXPECT_EQ(strict.stats().capped_held, 1u);
  EXPECT_EQ(strict.stats().capped_used, 0u);

  capped_cfg.capped_accept_violation = 1e9;  // accept any capped iterate: it is still dynamically consistent
  WholeBodyController lenient;
  ASSERT_EQ(lenient.Init(capped_cfg), core::Status::kOk);
  WbcOutput used;
  EXPECT_EQ(lenient.Step(data_, ref, Joints(), Rates(), &used), core::Status::kOk);
  EXPECT_TRUE(used.qp_capped);
  EXPECT_EQ(lenient.stats().capped_used, 1u);
  EXPECT_EQ(lenient.stats().max_violation_used, used.qp_violation);
  ExpectDynamicsConsistent(data_, cfg_, used);
  EXPECT_GT((used.tau - free_out.tau).cwiseAbs().maxCoeff(), 0.0);
}

// With the default warm start the next tick continues from the previous working set (same problem: no change).
TEST_F(WholeBodyControllerTest, TheQpIsWarmStartedAcrossTicksOfOneContactState) {
  ASSERT_TRUE(cfg_.qp.warm_start);
  WbcReference ref = Hold();
  ref.com_pos += Vec3(0.02, -0.015, 0.01);
  WbcOutput a, b;
  ASSERT_EQ(wbc_.Step(data_, ref, Joints(), Rates(), &a), core::Status::kOk);
  EXPECT_FALSE(a.qp_warm_started);
  ASSERT_EQ(wbc_.Step(data_, ref, Joints(), Rates(), &b), core::Status::kOk);
  EXPECT_TRUE(b.qp_warm_started);
  EXPECT_EQ(b.qp_iterations, 0);
  EXPECT_LE((a.tau - b.tau).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + a.tau.cwiseAbs().maxCoeff()));
  ref.stance = {true, false};  // a contact switch changes the QP's size: cold
  ref.force[1].setZero();
  ASSERT_EQ(wbc_.Step(data_, ref, Joints(), Rates(), &b), core::Status::kOk);
  EXPECT_FALSE(b.qp_warm_started);
  EXPECT_EQ(wbc_.stats().solves, 3u);
  EXPECT_EQ(wbc_.stats().warm_started, 1u);
  EXPECT_EQ(wbc_.stats().IterationsQuantile(1.0), wbc_.stats().max_iterations_seen);
}

TEST_F(WholeBodyControllerTest, StepDoesNotAllocate) {
  const WbcReference ref = Hold();
  WbcOutput out;
  const core::ActuatedVector q = Joints(), qd = Rates();
  ASSERT_EQ(wbc_.Step(data_, ref, q, qd, &out), core::Status::kOk);  // warm-up
  firmware::ScopedAllocCount count;
  for (int i = 0; i < 500; ++i) {
    (void)data_.Update(q_, v_);
    (void)wbc_.Step(data_, ref, q, qd, &out);
  }
  EXPECT_EQ(count.Stop(), 0u);
}

}  // namespace
}  // namespace strider::wbc
