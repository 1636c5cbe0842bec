// SPDX-License-Identifier: MIT
// Unit tests of the ODE world: mass properties, state round trip, contact rest height, driver law and saturation,
// determinism, IMU, pushes, obstacles and bad input.
#include "sim_hal/world/world.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include "firmware/loaders/urdf_loader.hpp"
#include "sim_hal/world/kinematics.hpp"
#include "tests/sim_hal/stand_helper.hpp"
#include "tests/support/test_paths.hpp"

namespace strider::sim {
namespace {

using core::ConfigVector;
using core::Vec3;
using core::VelocityVector;

const core::RobotDescription& Desc() {
  static const core::RobotDescription desc = config::LoadUrdf(strider::test::ModelPath());
  return desc;
}

constexpr int kNeck = 24;  // actuated index of neck_pitch
const int kNeckJoint = core::JointIndex(core::JointId::kNeckPitch);

// A robot floating at height z with the given joints, upright, at rest.
ConfigVector Floating(double z, const core::JointVector& joints = core::JointVector::Zero()) {
  ConfigVector q = PlaceOnGround(Desc(), joints);
  q[2] = z;
  return q;
}

// Rotational inertia of a body about its joint axis (body frame = joint frame at the joint origin).
double AxisInertia(int joint) {
  const auto& b = Desc().bodies[static_cast<std::size_t>(joint + 1)];
  const Vec3& a = Desc().joints[static_cast<std::size_t>(joint)].axis;
  const core::Mat3 I_o =
      b.inertia + b.mass * (b.com.squaredNorm() * core::Mat3::Identity() - b.com * b.com.transpose());
  return a.dot(I_o * a);
}

bool BitEqual(const GroundTruth& a, const GroundTruth& b) {
  return std::memcmp(a.q.data(), b.q.data(), sizeof(double) * core::kNq) == 0 &&
         std::memcmp(a.v.data(), b.v.data(), sizeof(double) * core::kNv) == 0;
}

bool BitEqual(const core::ImuSample& a, const core::ImuSample& b) {
  return std::memcmp(a.quat_WI.data(), b.quat_WI.data(), 4 * sizeof(double)) == 0 &&
         std::memcmp(a.w_I.data(), b.w_I.data(), 3 * sizeof(double)) == 0 &&
         std::memcmp(a.a_I.data(), b.a_I.data(), 3 * sizeof(double)) == 0;
}

// ---- mass properties and state ------------------------------------------------------------------------------------

TEST(WorldTest, TotalMassAndComMatchTheDescription) {
  World w(Desc(), WorldConfig{});
  EXPECT_NEAR(w.total_mass(), Desc().total_mass(), 1e-12 * Desc().total_mass());
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    ConfigVector q = ConfigVector::Zero();
    q.head<3>() = Vec3(u(rng), u(rng), 1.0 + u(rng));
    q.segment<4>(3) = Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized();
    for (int j = 0; j < core::kNumJoints; ++j) {
      const auto& jd = Desc().joints[static_cast<std::size_t>(j)];
      q[7 + j] = jd.lower + (jd.upper - jd.lower) * 0.5 * (1.0 + u(rng));
    }
    ASSERT_EQ(w.SetState(q, VelocityVector::Zero()), core::Status::kOk);
    // At the state just set: the CoM of the description's bodies placed by forward kinematics of q (no ODE).
    {
      LinkStates s;
      ConfigVector q_set = q;
      for (int k = 0; k < 2; ++k)
        q_set[7 + core::kKneeJp[static_cast<std::size_t>(k)]] = q[7 + core::kKneeJd[static_cast<std::size_t>(k)]];
      ComputeLinkStates(Desc(), q_set, VelocityVector::Zero(), &s);
      Vec3 mc = Vec3::Zero();
      for (int b = 0; b < core::kNumBodies; ++b)
        mc += Desc().bodies[static_cast<std::size_t>(b)].mass *
              (s[static_cast<std::size_t>(b)].X_WL * Desc().bodies[static_cast<std::size_t>(b)].com);
      EXPECT_LT((w.ground_truth().com_W - mc / Desc().total_mass()).norm(), 1e-12) << trial;
    }
    for (int step = 0; step < (trial % 4) * 50; ++step) ASSERT_EQ(w.Step(), core::Status::kOk);  // also in motion
    // Independent CoM: description masses and CoM offsets placed by the ODE link poses.
    Vec3 mc = Vec3::Zero();
    for (int b = 0; b < core::kNumBodies; ++b)
      mc += Desc().bodies[static_cast<std::size_t>(b)].mass *
            (w.body_pose(b) * Desc().bodies[static_cast<std::size_t>(b)].com);
    const GroundTruth gt = w.ground_truth();
    EXPECT_LT((gt.com_W - mc / Desc().total_mass()).norm(), 1e-12) << trial;
  }
}

TEST(WorldTest, SetStateRoundTripsThroughOdeWithJpForcedToJd) {
  World w(Desc(), WorldConfig{});
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    ConfigVector q = ConfigVector::Zero();
    q.head<3>() = Vec3(u(rng), u(rng), 2.0 + u(rng));
    q.segment<4>(3) = Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized();
    VelocityVector v;
    for (int i = 0; i < core::kNv; ++i) v[i] = u(rng);
    for (int j = 0; j < core::kNumJoints; ++j) {
      const auto& jd = Desc().joints[static_cast<std::size_t>(j)];
      q[7 + j] = jd.lower + (jd.upper - jd.lower) * 0.5 * (1.0 + 0.95 * u(rng));
    }
    ASSERT_EQ(w.SetState(q, v), core::Status::kOk);
    ConfigVector q_expect = q;
    VelocityVector v_expect = v;
    for (int k = 0; k < 2; ++k) {
      q_expect[7 + core::kKneeJp[static_cast<std::size_t>(k)]] = q[7 + core::kKneeJd[static_cast<std::size_t>(k)]];
      v_expect[6 + core::kKneeJp[static_cast<std::size_t>(k)]] = v[6 + core::kKneeJd[static_cast<std::size_t>(k)]];
    }
    const GroundTruth gt = w.ground_truth();
    if (gt.q[6] * q_expect[6] < 0) q_expect.segment<4>(3) *= -1.0;  // q and -q are the same rotation
    EXPECT_LT((gt.q - q_expect).cwiseAbs().maxCoeff(), 1e-9) << trial;
    EXPECT_LT((gt.v - v_expect).cwiseAbs().maxCoeff(), 1e-9) << trial;
    // Link poses from ODE equal the description's forward kinematics.
    LinkStates s;
    ComputeLinkStates(Desc(), q_expect, v_expect, &s);
    for (int b = 0; b < core::kNumBodies; ++b) {
      const core::Transform X = w.body_pose(b);
      EXPECT_LT((X.p - s[static_cast<std::size_t>(b)].X_WL.p).norm(), 1e-12);
      EXPECT_LT((X.R - s[static_cast<std::size_t>(b)].X_WL.R).norm(), 1e-12);
    }
  }
}

// ---- contact ------------------------------------------------------------------------------------------------------

TEST(WorldTest, DroppedRobotComesToRestOnTheGroundAtTheContactSpringDepth) {
  WorldConfig cfg;
  World w(Desc(), cfg);
  const core::JointVector stance = NominalStanceJoints();
  ConfigVector q = PlaceOnGround(Desc(), stance);
  q[2] += 0.03;  // dropped from 3 cm
  ASSERT_EQ(w.SetState(q, VelocityVector::Zero()), core::Status::kOk);
  ASSERT_EQ(w.SetCommand(standing::StandCommand(Desc(), q, standing::StandGains())), core::Status::kOk);
  for (int i = 0; i < 3000; ++i) ASSERT_EQ(w.Step(), core::Status::kOk);
  const GroundTruth gt = w.ground_truth();
  EXPECT_LT(gt.com_velocity_W.norm(), 1e-3);
  // Weight carried by the two feet.
  const double weight = Desc().total_mass() * 9.81;
  EXPECT_NEAR(gt.foot_force_W[0].z() + gt.foot_force_W[1].z(), weight, 0.01 * weight);
  // Each sole corner sinks by its share of the foot's load over the contact stiffness (4 corners per foot).
  const auto feet = FindFootBoxes(Desc());
  for (int f = 0; f < 2; ++f) {
    const auto& box = Desc().collisions[static_cast<std::size_t>(feet[static_cast<std::size_t>(f)])];
    const core::Transform X_WG = w.body_pose(box.body) * box.X_BG;
    double z_mean = 0.0;
    for (int c = 0; c < 4; ++c)
      z_mean +=
          (X_WG * Vec3((c & 1 ? 0.5 : -0.5) * box.size.x(), (c & 2 ? 0.5 : -0.5) * box.size.y(), -0.5 * box.size.z()))
              .z();
    z_mean /= 4.0;
    const double depth = gt.foot_force_W[static_cast<std::size_t>(f)].z() / (4.0 * cfg.contact_stiffness);
    EXPECT_GT(depth, 1e-4);
    EXPECT_NEAR(z_mean, -depth, 2e-5) << "foot " << f;
  }
  EXPECT_LT(gt.torso_tilt, 0.02);
}

// ---- drivers ------------------------------------------------------------------------------------------------------

// A world with the torso welded at the zero pose and every joint held by the stand gains (plus gravity
// feed-forward), so one joint can be probed alone.
struct HangingRig {
  explicit HangingRig(double g_z = -9.81) : w(Desc(), Config(g_z)) {
    q0 = Floating(2.0);
    EXPECT_EQ(w.SetState(q0, VelocityVector::Zero()), core::Status::kOk);
    hold = standing::StandCommand(Desc(), q0, standing::StandGains(), g_z, true);
  }
  static WorldConfig Config(double g_z) {
    WorldConfig c;
    c.fixed_base = true;
    c.gravity_W = Vec3(0, 0, g_z);
    return c;
  }
  World w;
  ConfigVector q0;
  core::JointCommandSet hold;
};

TEST(WorldTest, JointHeldAgainstGravityFollowsTheImpedanceLaw) {
  HangingRig rig;
  core::JointCommandSet cmd = rig.hold;
  auto& neck = cmd.joint[kNeck];
  neck = core::JointCommand{0.5, 0.3, 0.0, 20.0, 1.0};  // tau_ff, q_des, qd_des, kp, kd
  ASSERT_EQ(rig.w.SetCommand(cmd), core::Status::kOk);
  for (int i = 0; i < 3000; ++i) ASSERT_EQ(rig.w.Step(), core::Status::kOk);
  const GroundTruth gt = rig.w.ground_truth();
  const auto& m = rig.w.joints().joint[kNeck];
  EXPECT_NEAR(m.q, gt.q[7 + kNeckJoint], 1e-15);
  EXPECT_LT(std::fabs(m.qd), 1e-6);
  // The applied torque is the law...
  EXPECT_NEAR(m.tau, neck.tau_ff + neck.kp * (neck.q_des - m.q) + neck.kd * (neck.qd_des - m.qd), 1e-6);
  // ...and it holds the head's weight, computed independently from the description at the measured pose.
  const double tau_hold = standing::StaticTorques(Desc(), gt.q, -9.81, true)[kNeckJoint];
  EXPECT_GT(std::fabs(tau_hold), 0.1);
  EXPECT_NEAR(m.tau, tau_hold, 2e-3);
  EXPECT_GT(std::fabs(m.q - neck.q_des), 0.01);  // the load deflects the joint: the test sees the spring
}

TEST(WorldTest, TorqueSaturatesAtTheEffortLimitOnTheSum) {
  const double effort = Desc().joints[static_cast<std::size_t>(kNeckJoint)].effort;
  struct Case {
    core::JointCommand c;
    double expect;
  };
  const Case cases[] = {
      {{0.0, 1.0, 0.0, 1000.0, 2.0}, effort},   // stiffness alone far over the limit (implicit path)
      {{-100.0, 0.0, 0.0, 0.0, 2.0}, -effort},  // feed-forward alone (implicit path)
      {{50.0, 0.0, 0.0, 0.0, 0.0}, effort},     // explicit path (kd = 0)
      {{6.0, 0.6, 0.0, 10.0, 1.0}, effort},     // 6 + 6: each term under the limit, the sum over it
      {{3.0, 0.2, 0.0, 10.0, 1.0}, 5.0},        // unsaturated: 3 + 10 * 0.2
  };
  for (const auto& k : cases) {
    HangingRig rig(0.0);
    core::JointCommandSet cmd = rig.hold;
    cmd.joint[kNeck] = k.c;
    ASSERT_EQ(rig.w.SetCommand(cmd), core::Status::kOk);
    ASSERT_EQ(rig.w.Step(), core::Status::kOk);
    const auto& m = rig.w.joints().joint[kNeck];
    // Unsaturated with kd > 0 the damping term uses the end-of-step rate.
    const double expect = std::fabs(k.expect) < effort ? k.expect - k.c.kd * m.qd : k.expect;
    EXPECT_NEAR(m.tau, expect, 1e-9) << k.c.tau_ff << " " << k.c.kp;
    // And the joint accelerates accordingly: I * qd / h = tau (the head starts at rest, no gravity).
    EXPECT_NEAR(AxisInertia(kNeckJoint) * m.qd / 1e-3, m.tau, 1e-3 * std::fabs(m.tau));
  }
}

TEST(WorldTest, KdOnlyDampingIsImplicitAndStableBeyondTheExplicitLimit) {
  const double I = AxisInertia(kNeckJoint);
  const double h = 1e-3;
  const double effort = Desc().joints[static_cast<std::size_t>(kNeckJoint)].effort;
  for (const double ratio : {0.005, 5.0}) {  // h kd / I; an explicit damper diverges above 2
    const double kd = ratio * I / h;
    const double qd0 = std::min(0.5, 0.5 * effort * (1.0 + ratio) / kd);  // keep the damper under the effort limit
    const int steps = ratio < 1.0 ? 200 : 20;
    HangingRig rig(0.0);
    VelocityVector v = VelocityVector::Zero();
    v[6 + kNeckJoint] = qd0;
    ASSERT_EQ(rig.w.SetState(rig.q0, v), core::Status::kOk);
    core::JointCommandSet cmd = rig.hold;
    cmd.joint[kNeck] = core::JointCommand{0.0, 0.0, 0.0, 0.0, kd};
    ASSERT_EQ(rig.w.SetCommand(cmd), core::Status::kOk);
    double qd_pred = qd0;
    for (int i = 0; i < steps; ++i) {
      ASSERT_EQ(rig.w.Step(), core::Status::kOk);
      qd_pred /= 1.0 + ratio;  // backward Euler of I qd' = -kd qd
      const auto& m = rig.w.joints().joint[kNeck];
      // ODE's first-order position update leaves the head's CoM slightly off its circle; the joint ERP
      // correction perturbs the rate at the 1e-6 level.
      ASSERT_NEAR(m.qd, qd_pred, 1e-5 * qd0) << "ratio " << ratio << " step " << i;
      ASSERT_GE(m.qd, -1e-8 * qd0);  // never overshoots (an explicit damper would flip sign at ratio 5)
      ASSERT_NEAR(m.tau, -kd * m.qd, 1e-9 * effort);
    }
    if (ratio < 1.0) {
      EXPECT_NEAR(qd_pred, qd0 * std::exp(-ratio * steps), 0.01 * qd_pred);  // close to the exact decay
    }
  }
}

TEST(WorldTest, ExplicitFeedForwardAcceleratesTheJointByTauOverInertia) {
  HangingRig rig(0.0);
  core::JointCommandSet cmd = rig.hold;
  cmd.joint[kNeck] = core::JointCommand{0.1, 0.0, 0.0, 0.0, 0.0};
  ASSERT_EQ(rig.w.SetCommand(cmd), core::Status::kOk);
  for (int i = 0; i < 50; ++i) ASSERT_EQ(rig.w.Step(), core::Status::kOk);
  const auto& m = rig.w.joints().joint[kNeck];
  EXPECT_NEAR(m.tau, 0.1, 1e-12);
  EXPECT_NEAR(m.qd, 50 * 1e-3 * 0.1 / AxisInertia(kNeckJoint), 1e-5 * m.qd);
}

TEST(WorldTest, KneeTransmissionDrivesJpWithJd) {
  HangingRig rig;
  core::JointCommandSet cmd = rig.hold;
  const int a_knee = core::kJointToActuated[static_cast<std::size_t>(core::kKneeJd[0])];
  cmd.joint[static_cast<std::size_t>(a_knee)] = core::JointCommand{0.0, 0.6, 0.0, 300.0, 5.0};
  ASSERT_EQ(rig.w.SetCommand(cmd), core::Status::kOk);
  double max_err = 0.0;
  for (int i = 0; i < 1500; ++i) {
    ASSERT_EQ(rig.w.Step(), core::Status::kOk);
    const GroundTruth gt = rig.w.ground_truth();
    max_err = std::max(max_err, std::fabs(gt.knee_jp[0] - gt.knee_jd[0]));
  }
  const GroundTruth gt = rig.w.ground_truth();
  EXPECT_GT(gt.knee_jp[0], 0.4);  // the passive half moved with the driven one
  EXPECT_LT(max_err, 1e-4);
  EXPECT_NEAR(rig.w.joints().joint[static_cast<std::size_t>(a_knee)].q, gt.knee_jd[0], 1e-15);
}

// ---- determinism --------------------------------------------------------------------------------------------------

TEST(WorldTest, SameSeedGivesABitIdenticalTrajectoryForBothSteppers) {
  for (const Stepper stepper : {Stepper::kWorldStep, Stepper::kQuickStep}) {
    WorldConfig cfg;
    cfg.stepper = stepper;
    cfg.seed = 42;
    cfg.imu.enabled = true;
    cfg.num_pushes = 1;
    cfg.pushes[0] = PushSpec{0.1, 0.05, Vec3(60.0, -20.0, 0.0)};
    WorldConfig other = cfg;
    other.seed = 43;
    World a(Desc(), cfg), b(Desc(), cfg), c(Desc(), other);
    const ConfigVector q = PlaceOnGround(Desc(), NominalStanceJoints());
    const auto cmd = standing::StandCommand(Desc(), q, standing::StandGains());
    for (World* w : {&a, &b, &c}) {
      ASSERT_EQ(w->SetState(q, VelocityVector::Zero()), core::Status::kOk);
      ASSERT_EQ(w->SetCommand(cmd), core::Status::kOk);
    }
    bool imu_differs = false;
    for (int i = 0; i < 400; ++i) {
      // Interleaved stepping: QuickStep's global dRand state must not leak between worlds.
      ASSERT_EQ(a.Step(), core::Status::kOk);
      ASSERT_EQ(c.Step(), core::Status::kOk);
      ASSERT_EQ(b.Step(), core::Status::kOk);
      ASSERT_TRUE(BitEqual(a.ground_truth(), b.ground_truth())) << "step " << i;
      ASSERT_TRUE(BitEqual(a.imu(), b.imu())) << "step " << i;
      imu_differs = imu_differs || !BitEqual(a.imu(), c.imu());
    }
    EXPECT_TRUE(imu_differs);  // the seed does reach the noise
  }
}

// ---- IMU ----------------------------------------------------------------------------------------------------------

TEST(WorldTest, ImuAtRestReadsGravityUpZeroRatesAndTheTrueOrientation) {
  WorldConfig cfg;
  cfg.fixed_base = true;
  World w(Desc(), cfg);
  ConfigVector q = Floating(2.0);
  const Eigen::Quaterniond tilt(Eigen::AngleAxisd(0.4, Vec3(1.0, -2.0, 0.5).normalized()));
  q.segment<4>(3) = Eigen::Vector4d(tilt.x(), tilt.y(), tilt.z(), tilt.w());
  ASSERT_EQ(w.SetState(q, VelocityVector::Zero()), core::Status::kOk);
  ASSERT_EQ(w.SetCommand(standing::StandCommand(Desc(), q, standing::StandGains(), -9.81, true)), core::Status::kOk);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(w.Step(), core::Status::kOk);
  const GroundTruth gt = w.ground_truth();
  const core::ImuSample& imu = w.imu();
  const int f = Desc().FindFrame("torso_imu");
  const core::Mat3 R_BI = Desc().frames[static_cast<std::size_t>(f)].X_BF.R;
  const Eigen::Quaterniond quat_WB(gt.q[6], gt.q[3], gt.q[4], gt.q[5]);
  const core::Mat3 R_WI = quat_WB.toRotationMatrix() * R_BI;
  const Eigen::Quaterniond quat_WI(imu.quat_WI[3], imu.quat_WI[0], imu.quat_WI[1], imu.quat_WI[2]);
  EXPECT_LT((quat_WI.toRotationMatrix() - R_WI).norm(), 1e-9);
  EXPECT_LT((imu.a_I - R_WI.transpose() * Vec3(0, 0, 9.81)).norm(), 1e-3);
  EXPECT_NEAR(imu.a_I.norm(), 9.81, 1e-3);
  EXPECT_LT(imu.w_I.norm(), 1e-4);
}

TEST(WorldTest, ImuReadsZeroInFreeFallAndTheBodyRateWhenSpinning) {
  WorldConfig cfg;
  World w(Desc(), cfg);
  ASSERT_EQ(w.SetState(Floating(50.0), VelocityVector::Zero()), core::Status::kOk);
  for (int i = 0; i < 20; ++i) ASSERT_EQ(w.Step(), core::Status::kOk);
  EXPECT_LT(w.imu().a_I.norm(), 1e-6);  // specific force: the accelerometer falls with the robot

  WorldConfig zero_g;
  zero_g.gravity_W = Vec3::Zero();
  World s(Desc(), zero_g);
  VelocityVector v = VelocityVector::Zero();
  v.segment<3>(3) = Vec3(0.3, -0.5, 1.0);
  ASSERT_EQ(s.SetState(Floating(3.0), v), core::Status::kOk);
  ASSERT_EQ(s.SetCommand(standing::StandCommand(Desc(), Floating(3.0), standing::StandGains(), 0.0, true)),
            core::Status::kOk);
  const core::Mat3 R_BI = Desc().frames[static_cast<std::size_t>(Desc().FindFrame("torso_imu"))].X_BF.R;
  for (int i = 0; i < 50; ++i) {
    ASSERT_EQ(s.Step(), core::Status::kOk);
    const GroundTruth gt = s.ground_truth();
    EXPECT_LT((s.imu().w_I - R_BI.transpose() * gt.v.segment<3>(3)).norm(), 1e-12);
  }
  EXPECT_GT(s.imu().w_I.norm(), 0.1);
}

TEST(WorldTest, ImuNoiseHasTheConfiguredSpread) {
  WorldConfig cfg;
  cfg.fixed_base = true;
  cfg.gravity_W = Vec3::Zero();
  cfg.imu.enabled = true;
  cfg.imu.gyro_noise_std = 0.01;
  cfg.imu.accel_noise_std = 0.1;
  World w(Desc(), cfg);
  ASSERT_EQ(w.SetState(Floating(2.0), VelocityVector::Zero()), core::Status::kOk);
  constexpr int kN = 4000;
  Vec3 sum_w = Vec3::Zero(), sum_w2 = Vec3::Zero(), sum_a = Vec3::Zero(), sum_a2 = Vec3::Zero();
  for (int i = 0; i < kN; ++i) {
    ASSERT_EQ(w.Step(), core::Status::kOk);
    sum_w += w.imu().w_I;
    sum_w2 += w.imu().w_I.cwiseAbs2();
    sum_a += w.imu().a_I;
    sum_a2 += w.imu().a_I.cwiseAbs2();
  }
  for (int k = 0; k < 3; ++k) {
    const double mw = sum_w[k] / kN, ma = sum_a[k] / kN;
    EXPECT_NEAR(std::sqrt(sum_w2[k] / kN - mw * mw), 0.01, 0.001);
    EXPECT_NEAR(std::sqrt(sum_a2[k] / kN - ma * ma), 0.1, 0.01);
  }
}

// ---- pushes -------------------------------------------------------------------------------------------------------

TEST(WorldTest, PushesChangeTheMomentumByForceTimesDuration) {
  WorldConfig cfg;
  cfg.num_pushes = 2;
  cfg.pushes[0] = PushSpec{0.0105, 0.1, Vec3(97.5, 20.0, 0.0)};  // starts and ends mid-step
  cfg.pushes[1] = PushSpec{0.2, 0.05, Vec3(0.0, -40.0, 10.0)};
  World w(Desc(), cfg);
  ASSERT_EQ(w.SetState(Floating(10.0), VelocityVector::Zero()), core::Status::kOk);  // no ground contact
  const double m = Desc().total_mass();
  const Vec3 p0 = w.ground_truth().linear_momentum_W;
  for (int i = 0; i < 60; ++i) ASSERT_EQ(w.Step(), core::Status::kOk);
  Vec3 dp = w.ground_truth().linear_momentum_W - p0;
  // Tolerance: ODE's transmission joints are not exactly momentum-neutral (their two tangent rows differ by the
  // axes' drift), ~1e-9 N s per step while the limp robot flails.
  EXPECT_LT((dp - (cfg.pushes[0].force_W * (0.06 - 0.0105) + m * cfg.gravity_W * 0.06)).norm(), 1e-6);
  for (int i = 0; i < 240; ++i) ASSERT_EQ(w.Step(), core::Status::kOk);
  dp = w.ground_truth().linear_momentum_W - p0;
  const Vec3 expect = cfg.pushes[0].force_W * 0.1 + cfg.pushes[1].force_W * 0.05 + m * cfg.gravity_W * 0.3;
  EXPECT_LT((dp - expect).norm(), 1e-6) << dp.transpose() << " vs " << expect.transpose();
}

// ---- obstacles ----------------------------------------------------------------------------------------------------

// The torso box of the description (the only box on body 0) in world, with the robot floating upright at p.
core::CollisionDesc TorsoBox() {
  for (int c = 0; c < Desc().num_collisions; ++c)
    if (Desc().collisions[static_cast<std::size_t>(c)].body == 0) return Desc().collisions[static_cast<std::size_t>(c)];
  ADD_FAILURE() << "no torso box";
  return {};
}

WorldConfig ZeroGravityWith(const ObstacleSpec& o) {
  WorldConfig cfg;
  cfg.gravity_W = Vec3::Zero();
  cfg.num_obstacles = 1;
  cfg.obstacles[0] = o;
  return cfg;
}

TEST(WorldTest, ObstacleMovesInAStraightLineThenStops) {
  ObstacleSpec o;
  o.shape = core::ShapeType::kBox;
  o.size = Vec3(0.1, 0.2, 0.3);
  o.start_W = Vec3(3.0, 1.0, 0.5);
  o.stop_W = Vec3(2.0, -1.0, 0.5);
  o.move_start_s = 0.2;
  o.move_duration_s = 0.4;
  World w(Desc(), ZeroGravityWith(o));
  const Vec3 v = (o.stop_W - o.start_W) / 0.4;
  const auto at = [&](double t) { return w.obstacle_states(t).obstacle[0]; };
  EXPECT_EQ(w.obstacle_states(0.0).count, 1);
  EXPECT_LT((at(0.1).p_WO - o.start_W).norm(), 1e-15);
  EXPECT_LT(at(0.1).v_WO.norm(), 1e-15);
  EXPECT_LT((at(0.3).p_WO - (o.start_W + 0.1 * v)).norm(), 1e-12);
  EXPECT_LT((at(0.3).v_WO - v).norm(), 1e-12);
  EXPECT_LT((at(0.7).p_WO - o.stop_W).norm(), 1e-15);
  EXPECT_LT(at(0.7).v_WO.norm(), 1e-15);
  EXPECT_EQ(at(0.3).shape, core::ShapeType::kBox);
  EXPECT_EQ(at(0.3).size, o.size);
  // The ODE body follows the same motion.
  for (int i = 0; i < 800; ++i) {
    ASSERT_EQ(w.Step(), core::Status::kOk);
    EXPECT_LT((w.ground_truth().obstacle_p_W[0] - at(w.time()).p_WO).norm(), 1e-12) << i;
  }
}

TEST(WorldTest, MinClearanceMatchesTheHandComputedGapForSphereAndBox) {
  const core::CollisionDesc torso = TorsoBox();
  const Vec3 base(0.0, 0.0, 3.0);
  const double top = base.z() + torso.X_BG.p.z() + 0.5 * torso.size.z();
  const double back = base.x() + torso.X_BG.p.x() - 0.5 * torso.size.x();
  {  // a sphere comes down onto the torso and stops 5 cm above its top face
    ObstacleSpec o;
    o.size = Vec3(0.1, 0, 0);
    o.start_W = Vec3(torso.X_BG.p.x(), 0.0, top + 1.0);
    o.stop_W = Vec3(torso.X_BG.p.x(), 0.0, top + 0.05 + 0.1);
    o.move_start_s = 0.1;
    o.move_duration_s = 0.5;
    World w(Desc(), ZeroGravityWith(o));
    ConfigVector q = Floating(base.z());
    ASSERT_EQ(w.SetState(q, VelocityVector::Zero()), core::Status::kOk);
    EXPECT_NEAR(w.min_clearance(), 1.0 - 0.1, 1e-9);  // at rest before the motion: centre 1 m above, r 0.1
    for (int i = 0; i < 800; ++i) ASSERT_EQ(w.Step(), core::Status::kOk);
    EXPECT_NEAR(w.min_clearance(), 0.05, 1e-9);
    EXPECT_EQ(w.collision_count(), 0);
    EXPECT_EQ(w.contact_ticks(), 0);
  }
  {  // an axis-aligned box stops 4 cm behind the torso's back face (box-box: the GJK path)
    ObstacleSpec o;
    o.shape = core::ShapeType::kBox;
    o.size = Vec3(0.05, 0.05, 0.05);
    const double z = base.z() + torso.X_BG.p.z() + 0.1;
    o.start_W = Vec3(back - 1.0, 0.0, z);
    o.stop_W = Vec3(back - 0.04 - 0.05, 0.0, z);
    o.move_duration_s = 0.5;
    World w(Desc(), ZeroGravityWith(o));
    ASSERT_EQ(w.SetState(Floating(base.z()), VelocityVector::Zero()), core::Status::kOk);
    for (int i = 0; i < 700; ++i) ASSERT_EQ(w.Step(), core::Status::kOk);
    EXPECT_NEAR(w.min_clearance(), 0.04, 1e-9);
    EXPECT_EQ(w.collision_count(), 0);
  }
}

TEST(WorldTest, OverlappingFeetAreCounted) {
  // Floating without gravity: zero joints keep the feet 0.2 m apart; both hips adducted by 0.15 rad bring each foot
  // about 0.1 m inward, onto the midline, so the boxes overlap (links pass through each other in this model).
  WorldConfig cfg;
  cfg.gravity_W = Vec3::Zero();
  {
    World w(Desc(), cfg);
    ASSERT_EQ(w.SetState(Floating(3.0), VelocityVector::Zero()), core::Status::kOk);
    for (int i = 0; i < 20; ++i) ASSERT_EQ(w.Step(), core::Status::kOk);
    EXPECT_EQ(w.foot_overlap_ticks(), 0);
  }
  core::JointVector crossed = core::JointVector::Zero();
  crossed[core::JointIndex(core::JointId::kLHipAa)] = -0.15;
  crossed[core::JointIndex(core::JointId::kRHipAa)] = 0.15;
  World w(Desc(), cfg);
  ASSERT_EQ(w.SetState(Floating(3.0, crossed), VelocityVector::Zero()), core::Status::kOk);
  for (int i = 0; i < 20; ++i) ASSERT_EQ(w.Step(), core::Status::kOk);
  EXPECT_EQ(w.foot_overlap_ticks(), 20);
}

TEST(WorldTest, CollisionWithAnObstacleIsCountedOnce) {
  const core::CollisionDesc torso = TorsoBox();
  const double top = 3.0 + torso.X_BG.p.z() + 0.5 * torso.size.z();
  ObstacleSpec o;
  o.size = Vec3(0.1, 0, 0);
  o.start_W = Vec3(torso.X_BG.p.x(), 0.0, top + 0.5);
  o.stop_W = Vec3(torso.X_BG.p.x(), 0.0, top + 0.1 - 0.02);  // would sink 2 cm into the torso
  o.move_start_s = 0.1;
  o.move_duration_s = 1.0;
  World w(Desc(), ZeroGravityWith(o));
  const ConfigVector q = Floating(3.0);
  ASSERT_EQ(w.SetState(q, VelocityVector::Zero()), core::Status::kOk);
  ASSERT_EQ(w.SetCommand(standing::StandCommand(Desc(), q, standing::StandGains(), 0.0, true)), core::Status::kOk);
  for (int i = 0; i < 2000; ++i) ASSERT_EQ(w.Step(), core::Status::kOk);
  EXPECT_EQ(w.collision_count(), 1);
  EXPECT_GT(w.contact_ticks(), 0);
  EXPECT_EQ(w.min_clearance(), 0.0);
  EXPECT_LT(w.ground_truth().com_velocity_W.z(), -0.1);  // the robot was pushed away downwards
}

// ---- bad input ----------------------------------------------------------------------------------------------------

void ExpectConfigError(const WorldConfig& cfg, const std::string& field, const std::string& range) {
  try {
    World w(Desc(), cfg);
    ADD_FAILURE() << "no error for " << field;
  } catch (const core::ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(field), std::string::npos) << msg;
    EXPECT_NE(msg.find(range), std::string::npos) << msg;
  }
}

TEST(WorldTest, BadConfigIsAConfigErrorNamingFieldAndRange) {
  WorldConfig c;
  c.step_s = 0.0;
  ExpectConfigError(c, "step_s", "[0.0001, 0.01] s");
  c.step_s = std::nan("");
  ExpectConfigError(c, "step_s", "[0.0001, 0.01] s");
  c.step_s = 0.0010000000001;
  ExpectConfigError(c, "step_s", "whole number of nanoseconds");
  c = WorldConfig{};
  c.substeps = 0;
  ExpectConfigError(c, "substeps", "[1, 100]");
  c = WorldConfig{};
  c.ground_mu = -0.5;
  ExpectConfigError(c, "ground_mu", "[0, 10]");
  c = WorldConfig{};
  c.num_obstacles = 1;
  c.obstacles[0].size = Vec3::Zero();
  ExpectConfigError(c, "obstacles[0].size.x (sphere radius)", "(0, 100] m");
  c.obstacles[0].size = Vec3(0.3, 0, 0);
  c.obstacles[0].shape = static_cast<core::ShapeType>(7);
  ExpectConfigError(c, "obstacles[0].shape", "0 (sphere), 1 (vertical cylinder) or 2 (axis-aligned box)");
  c.obstacles[0].shape = core::ShapeType::kCylinder;
  ExpectConfigError(c, "obstacles[0].size.y (cylinder height)", "(0, 100] m");
  c = WorldConfig{};
  c.num_obstacles = core::kMaxObstacles + 1;
  ExpectConfigError(c, "num_obstacles", "[0, 8]");
  c = WorldConfig{};
  c.num_pushes = 1;
  c.pushes[0].duration_s = 0.0;
  ExpectConfigError(c, "pushes[0].duration_s", "(0, 1000000] s");
  c.pushes[0].duration_s = 0.1;
  c.pushes[0].force_W.y() = INFINITY;
  ExpectConfigError(c, "pushes[0].force_W.y", "finite");
}

TEST(WorldTest, DescriptionWithoutImuFrameIsAConfigError) {
  core::RobotDescription d = Desc();
  d.frames[static_cast<std::size_t>(d.FindFrame("torso_imu"))].name.Set("renamed");
  EXPECT_THROW(World(d, WorldConfig{}), core::ConfigError);
}

TEST(WorldTest, BadCommandIsRejectedNamingJointAndFieldAndTheOldCommandStays) {
  World w(Desc(), WorldConfig{});
  core::JointCommandSet good;
  good.joint[0].kp = 10.0;
  ASSERT_EQ(w.SetCommand(good), core::Status::kOk);
  EXPECT_TRUE(w.last_error().empty());
  core::JointCommandSet bad = good;
  bad.joint[3].q_des = std::nan("");
  EXPECT_EQ(w.SetCommand(bad), core::Status::kInvalidInput);
  const std::string msg(w.last_error());
  EXPECT_NE(msg.find("joint[3] (l_knee_fe_jd).q_des"), std::string::npos) << msg;
  EXPECT_NE(msg.find("finite"), std::string::npos) << msg;
  bad = good;
  bad.joint[24].kd = -1.0;
  EXPECT_EQ(w.SetCommand(bad), core::Status::kInvalidInput);
  EXPECT_NE(std::string(w.last_error()).find("joint[24] (neck_pitch).kd = -1; allowed: finite and >= 0"),
            std::string::npos)
      << w.last_error();
  EXPECT_EQ(w.command().joint[0].kp, 10.0);
  EXPECT_EQ(w.command().joint[24].kd, 0.0);
  EXPECT_EQ(w.Step(), core::Status::kOk);
}

TEST(WorldTest, BadStateIsRejected) {
  World w(Desc(), WorldConfig{});
  ConfigVector q = Floating(1.0);
  q[10] = INFINITY;
  EXPECT_EQ(w.SetState(q, VelocityVector::Zero()), core::Status::kInvalidInput);
  EXPECT_NE(std::string(w.last_error()).find("q[10]"), std::string::npos) << w.last_error();
  q = Floating(1.0);
  q[6] = 2.0;
  EXPECT_EQ(w.SetState(q, VelocityVector::Zero()), core::Status::kInvalidInput);
  EXPECT_NE(std::string(w.last_error()).find("quaternion"), std::string::npos) << w.last_error();
  VelocityVector v = VelocityVector::Zero();
  v[2] = std::nan("");
  EXPECT_EQ(w.SetState(Floating(1.0), v), core::Status::kInvalidInput);
}

TEST(WorldTest, TimeAdvancesByTheStepWithSubsteps) {
  WorldConfig cfg;
  cfg.step_s = 0.002;
  cfg.substeps = 4;
  World w(Desc(), cfg);
  const ConfigVector q = PlaceOnGround(Desc(), NominalStanceJoints());
  ASSERT_EQ(w.SetState(q, VelocityVector::Zero()), core::Status::kOk);
  ASSERT_EQ(w.SetCommand(standing::StandCommand(Desc(), q, standing::StandGains())), core::Status::kOk);
  for (int i = 0; i < 500; ++i) ASSERT_EQ(w.Step(), core::Status::kOk);
  EXPECT_EQ(w.time_ns(), 1'000'000'000);
  EXPECT_EQ(w.step_count(), 500);
  EXPECT_DOUBLE_EQ(w.time(), 1.0);
  EXPECT_NEAR(w.ground_truth().base_height, q[2], 5e-3);  // still standing
}

}  // namespace
}  // namespace strider::sim
