// SPDX-License-Identifier: MIT
// Multi-second ODE runs: the robot stands 10 s under the test's standing controller with the rolling-knee
// constraint held, and rides out the paper's push.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "firmware/loaders/urdf_loader.hpp"
#include "sim_hal/world/kinematics.hpp"
#include "sim_hal/world/world.hpp"
#include "tests/sim_hal/stand_helper.hpp"
#include "tests/support/test_paths.hpp"

namespace strider::sim {
namespace {

using core::Vec3;

const core::RobotDescription& Desc() {
  static const core::RobotDescription desc = config::LoadUrdf(strider::test::ModelPath());
  return desc;
}

Vec3 FootPosition(const World& w, int foot) {
  const int body = core::JointIndex(foot == 0 ? core::JointId::kLAnkleIe : core::JointId::kRAnkleIe) + 1;
  return w.body_pose(body).p;
}

struct StandResult {
  double max_knee_error = 0.0;  // max |q_jp - q_jd| over both knees and all steps [rad]
  double max_com_drop = 0.0;    // max |com_z - com_z(0)| [m]
  double max_foot_slip = 0.0;   // max horizontal foot displacement [m]
  double max_tilt = 0.0;        // [rad]
  double min_base_height = 10.0;
};

StandResult Stand(World* w, int steps) {
  const core::ConfigVector q = PlaceOnGround(Desc(), NominalStanceJoints());
  EXPECT_EQ(w->SetState(q, core::VelocityVector::Zero()), core::Status::kOk);
  EXPECT_EQ(w->SetCommand(standing::StandCommand(Desc(), q, standing::StandGains())), core::Status::kOk);
  const double com0 = w->ground_truth().com_W.z();
  const Vec3 feet0[2] = {FootPosition(*w, 0), FootPosition(*w, 1)};
  StandResult r;
  for (int i = 0; i < steps; ++i) {
    EXPECT_EQ(w->Step(), core::Status::kOk);
    const GroundTruth gt = w->ground_truth();
    for (int k = 0; k < 2; ++k) {
      r.max_knee_error = std::max(r.max_knee_error, std::fabs(gt.knee_jp[static_cast<std::size_t>(k)] -
                                                              gt.knee_jd[static_cast<std::size_t>(k)]));
      const Vec3 d = FootPosition(*w, k) - feet0[k];
      r.max_foot_slip = std::max(r.max_foot_slip, std::hypot(d.x(), d.y()));
    }
    r.max_com_drop = std::max(r.max_com_drop, std::fabs(gt.com_W.z() - com0));
    r.max_tilt = std::max(r.max_tilt, gt.torso_tilt);
    r.min_base_height = std::min(r.min_base_height, gt.base_height);
  }
  return r;
}

TEST(StandSimTest, StandsTenSecondsWithTheKneeCouplingHeld) {
  World w(Desc(), WorldConfig{});
  const StandResult r = Stand(&w, 10000);
  RecordProperty("max_knee_error_rad", std::to_string(r.max_knee_error));
  RecordProperty("max_foot_slip_m", std::to_string(r.max_foot_slip));
  EXPECT_LT(r.max_knee_error, 1e-3);
  EXPECT_LT(r.max_com_drop, 0.02);
  EXPECT_LT(r.max_foot_slip, 1e-3);
  EXPECT_GT(r.min_base_height, 0.5);
  EXPECT_LT(r.max_tilt, 0.1);
  EXPECT_EQ(w.time_ns(), 10'000'000'000);
  // Standing still at the end: the accelerometer reads +g along the world's up axis seen in I.
  const GroundTruth gt = w.ground_truth();
  const core::ImuSample& imu = w.imu();
  const Eigen::Quaterniond quat_WI(imu.quat_WI[3], imu.quat_WI[0], imu.quat_WI[1], imu.quat_WI[2]);
  EXPECT_LT((imu.a_I - quat_WI.toRotationMatrix().transpose() * Vec3(0, 0, 9.81)).norm(), 0.05);
  EXPECT_LT(imu.w_I.norm(), 0.01);
  const double weight = Desc().total_mass() * 9.81;
  EXPECT_NEAR(gt.foot_force_W[0].z() + gt.foot_force_W[1].z(), weight, 0.02 * weight);
}

TEST(StandSimTest, StandingRobotRidesOutThePapersPush) {
  WorldConfig cfg;
  cfg.num_pushes = 1;
  cfg.pushes[0] = PushSpec{1.0, 0.1, Vec3(97.5, 0.0, 0.0)};  // 2.5 m_r for 0.1 s (DESIGN.md §6)
  World w(Desc(), cfg);
  const StandResult r = Stand(&w, 4000);
  EXPECT_LT(r.max_knee_error, 1e-3);
  EXPECT_GT(r.min_base_height, 0.5);
  EXPECT_LT(r.max_tilt, 0.5);
  const GroundTruth gt = w.ground_truth();
  EXPECT_LT(gt.com_velocity_W.norm(), 0.05);  // settled again
}

}  // namespace
}  // namespace strider::sim
