// SPDX-License-Identifier: MIT
// The estimator against synthetic ground truth: a base swaying over feet on the ground, IMU and leg kinematics
// generated exactly from that motion (optionally with noise and bias).
#include "control/estimation/state_estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <random>

#include "firmware/alloc_counter/alloc_counter.hpp"

namespace strider::estimation {
namespace {

using core::Quat;
using core::Vec3;

// Base trajectory: position, velocity, acceleration at t; orientation a slow yaw/pitch wobble.
struct Truth {
  Vec3 p, v, a;
  Quat q;
  Vec3 w_B;
};

Truth At(double t) {
  Truth s;
  const double w = 2.0 * M_PI * 0.8;
  s.p = Vec3(0.1 * t + 0.03 * std::sin(w * t), 0.04 * std::sin(0.5 * w * t), 0.8 + 0.01 * std::cos(w * t));
  s.v = Vec3(0.1 + 0.03 * w * std::cos(w * t), 0.02 * w * std::cos(0.5 * w * t), -0.01 * w * std::sin(w * t));
  s.a = Vec3(-0.03 * w * w * std::sin(w * t), -0.01 * w * w * std::sin(0.5 * w * t), -0.01 * w * w * std::cos(w * t));
  const double yaw = 0.1 * std::sin(0.3 * t), pitch = 0.05 * std::sin(w * t);
  const double yawd = 0.03 * std::cos(0.3 * t), pitchd = 0.05 * w * std::cos(w * t);
  s.q = Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY());
  // w_W = yawd z + pitchd (Rz y); expressed in B.
  const Vec3 w_W = yawd * Vec3::UnitZ() + pitchd * (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Vec3::UnitY());
  s.w_B = s.q.conjugate() * w_W;
  return s;
}

class StateEstimatorTest : public ::testing::Test {
 protected:
  // Feet fixed on the ground; the left one lifts (swings) during [2, 2.6) s and lands 0.1 m further.
  Vec3 Foot(int f, double t) const {
    const double phase = std::clamp((t - 2.0) / 0.6, 0.0, 1.0);
    const double x = f == 0 ? 0.1 * (1.0 - std::cos(M_PI * phase)) / 2.0 : 0.0;
    const double z = f == 0 && t >= 2.0 && t < 2.6 ? 0.05 * std::sin(M_PI * (t - 2.0) / 0.6) : 0.0;
    // Optionally the right foot slides 12 mm toward the left one during [1.0, 1.1) s while in stance (the trailing
    // foot of a double stance, lightly loaded), with trust slide_trust_ over the slide.
    const double slide = f == 1 && slide_ ? 0.012 * std::clamp((t - 1.0) / 0.1, 0.0, 1.0) : 0.0;
    return Vec3(x, (f == 0 ? 0.1 : -0.1) + slide, z);
  }
  bool slide_ = false;
  double slide_trust_ = 1.0;
  bool Stance(int f, double t) const { return !(f == 0 && t >= 2.0 && t < 2.6); }

  EstimatorInput Measure(double t, double dt, std::mt19937* rng, double noise) const {
    std::normal_distribution<double> n(0.0, 1.0);
    const Truth s = At(t);
    EstimatorInput in;
    in.quat_WI = s.q;  // IMU at the base origin, aligned (config R_IB = identity)
    in.w_I = s.w_B;
    in.a_I = s.q.conjugate() * (s.a + Vec3(0, 0, 9.81));
    for (int f = 0; f < 2; ++f) {
      const auto fs = static_cast<std::size_t>(f);
      const Vec3 pf = Foot(f, t);
      const Vec3 vf = (Foot(f, t + 1e-6) - Foot(f, t - 1e-6)) / 2e-6;
      in.p_BF[fs] = s.q.conjugate() * (pf - s.p);
      // v_W,foot = v_B + w x (p_F - p_B) + R v_BF  =>  v_BF = R^T (v_foot - v_B) - w_B x p_BF
      in.v_BF[fs] = s.q.conjugate() * (vf - s.v) - s.w_B.cross(in.p_BF[fs]);
      in.stance[fs] = Stance(f, t);
      if (f == 1 && t >= 0.95 && t < 1.15) in.trust[fs] = slide_trust_;
      if (noise > 0.0) {
        in.p_BF[fs] += noise * Vec3(n(*rng), n(*rng), n(*rng));
        in.v_BF[fs] += 10.0 * noise * Vec3(n(*rng), n(*rng), n(*rng));
      }
    }
    if (noise > 0.0) in.a_I += 50.0 * noise * Vec3(n(*rng), n(*rng), n(*rng));
    (void)dt;
    return in;
  }

  // Runs 4 s and returns the max position / velocity error after the first 0.2 s.
  std::pair<double, double> Run(double noise, Vec3 p0_error) {
    EstimatorConfig cfg;
    cfg.dt = 0.001;
    StateEstimator est;
    EXPECT_EQ(est.Init(cfg), core::Status::kOk);
    std::mt19937 rng(7);
    EXPECT_EQ(est.Reset(Measure(0, cfg.dt, &rng, noise), At(0).p + p0_error, At(0).v), core::Status::kOk);
    double max_p = 0, max_v = 0;
    for (int k = 1; k <= 4000; ++k) {
      const double t = k * cfg.dt;
      EstimatorOutput out;
      EXPECT_EQ(est.Update(Measure(t, cfg.dt, &rng, noise), &out), core::Status::kOk);
      if (t > 0.2) {
        max_p = std::max(max_p, (out.p_WB - At(t).p).norm());
        max_v = std::max(max_v, (out.v_WB - At(t).v).norm());
      }
    }
    return {max_p, max_v};
  }
};

TEST_F(StateEstimatorTest, TracksTheBaseExactlyWithPerfectSensors) {
  const auto [p, v] = Run(0.0, Vec3::Zero());
  EXPECT_LT(p, 2e-3);
  EXPECT_LT(v, 2e-2);
}

TEST_F(StateEstimatorTest, StaysBoundedWithNoiseThroughASwingPhase) {
  const auto [p, v] = Run(0.001, Vec3::Zero());
  EXPECT_LT(p, 0.01);
  EXPECT_LT(v, 0.08);
}

TEST_F(StateEstimatorTest, RecoversTheHeightFromAWrongStartUsingTheGroundPlane) {
  const auto [p, v] = Run(0.0, Vec3(0, 0, 0.05));
  EXPECT_LT(p, 0.05);  // the error shrinks from 5 cm...
  EXPECT_LT(v, 0.3);
}

TEST_F(StateEstimatorTest, AnUntrustedSlidingStanceFootDoesNotDragTheBase) {
  // Trusted, the sliding foot's kinematics pull the base estimate by several mm; untrusted (trust 0 around the
  // slide), the base follows the other foot and the IMU.
  slide_ = true;
  slide_trust_ = 1.0;
  const double trusted = Run(0.0, Vec3::Zero()).first;
  slide_trust_ = 0.0;
  const double untrusted = Run(0.0, Vec3::Zero()).first;
  EXPECT_GT(trusted, 4e-3);
  EXPECT_LT(untrusted, 2e-3);
}

TEST(StanceTrust, RampsWithTheLoadBetweenTheConfiguredForces) {
  EstimatorConfig c;
  EXPECT_EQ(StanceTrust(c, 0.0), 1.0);  // off by default
  c.load_trust = true;
  c.trust_load_lo_n = 40.0;
  c.trust_load_hi_n = 190.0;
  EXPECT_EQ(StanceTrust(c, 0.0), 0.0);
  EXPECT_EQ(StanceTrust(c, 40.0), 0.0);
  EXPECT_NEAR(StanceTrust(c, 115.0), 0.5, 1e-12);
  EXPECT_EQ(StanceTrust(c, 190.0), 1.0);
  EXPECT_EQ(StanceTrust(c, 600.0), 1.0);
  EXPECT_EQ(StanceTrust(c, std::nan("")), 0.0);
  StateEstimator est;
  c.trust_load_hi_n = 40.0;  // the ramp needs hi > lo
  EXPECT_EQ(est.Init(c), core::Status::kInvalidInput);
}

TEST_F(StateEstimatorTest, RejectsNonFiniteInputAndKeepsItsState) {
  StateEstimator est;
  EstimatorConfig cfg;
  ASSERT_EQ(est.Init(cfg), core::Status::kOk);
  std::mt19937 rng(1);
  EstimatorInput in = Measure(0, 0.001, &rng, 0.0);
  EXPECT_EQ(est.Update(in, nullptr), core::Status::kNotInitialised);
  ASSERT_EQ(est.Reset(in, At(0).p, At(0).v), core::Status::kOk);
  const Vec3 before = est.output().p_WB;
  in.a_I.x() = std::nan("");
  EXPECT_EQ(est.Update(in, nullptr), core::Status::kInvalidInput);
  EXPECT_EQ(est.output().p_WB, before);
  in.a_I.x() = 0.0;
  in.trust[0] = 1.5;  // outside [0, 1]
  EXPECT_EQ(est.Update(in, nullptr), core::Status::kInvalidInput);
  in.trust[0] = std::nan("");
  EXPECT_EQ(est.Update(in, nullptr), core::Status::kInvalidInput);
  EXPECT_EQ(est.output().p_WB, before);
  cfg.dt = 0.0;
  EXPECT_EQ(est.Init(cfg), core::Status::kInvalidInput);
}

TEST_F(StateEstimatorTest, UpdateDoesNotAllocate) {
  StateEstimator est;
  ASSERT_EQ(est.Init(EstimatorConfig{}), core::Status::kOk);
  std::mt19937 rng(1);
  ASSERT_EQ(est.Reset(Measure(0, 0.001, &rng, 0.0), At(0).p, At(0).v), core::Status::kOk);
  const EstimatorInput in = Measure(0.001, 0.001, &rng, 0.0);
  firmware::ScopedAllocCount count;
  for (int i = 0; i < 1000; ++i) (void)est.Update(in, nullptr);
  EXPECT_EQ(count.Stop(), 0u);
}

}  // namespace
}  // namespace strider::estimation
