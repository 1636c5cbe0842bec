// SPDX-License-Identifier: MIT
// RtLoop's mode machine and overrun policy, driven deterministically by a manual clock with the null HAL and the
// real controller: INIT -> DAMPING -> STAND -> WALK, stop and walk requests, e-stop, latched faults -> DAMPING with
// kp = 0, kd > 0, tau_ff = 0, HAL read errors, non-finite measurements, overruns and a stale MPC plan.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "hal/null/null_hal.hpp"
#include "firmware/runtime/rt_loop.hpp"
#include "tests/firmware/runtime/rt_test_support.hpp"

namespace strider::firmware {
namespace {

using core::FaultId;

constexpr double kRate = 1000.0;
constexpr std::int64_t kPeriodNs = 1000000;

class RtLoopModeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    params_ = DefaultParams(test::Draco3());
    params_.rate_hz = kRate;
    mpc_ = std::make_unique<test::StandingPlanClient>(params_.mpc.mass, params_.mpc.dt);
    controller_.Init(test::Draco3(), params_, mpc_.get());
    hal_ = std::make_unique<hal::NullHal>(test::Draco3(), params_.posture, clock_);
    lc_.rate_hz = kRate;
    lc_.damping_s = 0.02;
    lc_.stand_ramp_s = 0.2;
    lc_.duration_s = 0.5;
    lc_.walk_after_stand = true;
    lc_.lockstep = true;
    // Every written command, per recorded tick (the observer runs after the HAL write).
    obs_.on_tick = [this](std::uint64_t cycle, double t, Mode mode) {
      if (commands_.size() < commands_.capacity()) commands_.push_back(hal_->joints.last_command);
      if (script_) script_(cycle, t, mode);
    };
    commands_.reserve(20000);
  }

  int Run() {
    loop_ = std::make_unique<RtLoop>(hal_->hal(), controller_, test::Draco3(), lc_, nullptr, &obs_);
    return loop_->Run();
  }

  // The damping command: kp = 0, kd = the damping gains (> 0), tau_ff = 0, qd_des = 0, finite q_des.
  void ExpectDamping(const core::JointCommandSet& cmd, const char* where) {
    for (int a = 0; a < core::kNumActuated; ++a) {
      const auto& j = cmd.joint[static_cast<std::size_t>(a)];
      ASSERT_EQ(j.kp, 0.0) << where << ", joint " << a;
      ASSERT_GT(j.kd, 0.0) << where << ", joint " << a;
      ASSERT_EQ(j.kd, params_.damping_kd(a)) << where << ", joint " << a;
      ASSERT_EQ(j.tau_ff, 0.0) << where << ", joint " << a;
      ASSERT_EQ(j.qd_des, 0.0) << where << ", joint " << a;
      ASSERT_TRUE(std::isfinite(j.q_des)) << where << ", joint " << a;
    }
  }
  static bool AllFinite(const core::JointCommandSet& cmd) {
    for (const auto& j : cmd.joint)
      if (!std::isfinite(j.tau_ff) || !std::isfinite(j.q_des) || !std::isfinite(j.qd_des) || !std::isfinite(j.kp) ||
          !std::isfinite(j.kd))
        return false;
    return true;
  }
  // Index of the recorded tick with this cycle number (-1: none).
  long TickOf(std::uint64_t cycle) const {
    for (std::size_t i = 0; i < obs_.ticks.size(); ++i)
      if (obs_.ticks[i].cycle == cycle) return static_cast<long>(i);
    return -1;
  }
  void ExpectDampingFrom(long first, const char* why) {
    ASSERT_GE(first, 0);
    for (std::size_t i = static_cast<std::size_t>(first); i < obs_.ticks.size(); ++i) {
      ASSERT_EQ(obs_.ticks[i].mode, Mode::kDamping) << why << ": tick " << i;
      ExpectDamping(commands_[i], why);
    }
  }

  ControllerParams params_;
  std::unique_ptr<test::StandingPlanClient> mpc_;
  locomotion::Controller controller_;
  hal::ManualClock clock_;
  std::unique_ptr<hal::NullHal> hal_;
  LoopConfig lc_;
  test::ScriptedObserver obs_;
  std::vector<core::JointCommandSet> commands_;
  std::function<void(std::uint64_t, double, Mode)> script_;
  std::unique_ptr<RtLoop> loop_;
};

TEST_F(RtLoopModeTest, GoesFromDampingThroughTheStandRampIntoWalk) {
  ASSERT_EQ(Run(), 0) << core::ToString(loop_->faults().first().id);
  const auto& ticks = obs_.ticks;
  // Ticks at t = 0, 1 ms, ..., duration_s (the loop returns once t + half a period reaches duration_s).
  ASSERT_EQ(ticks.size(), 501U);
  const long stand = obs_.First(Mode::kStand), walk = obs_.First(Mode::kWalk);
  // DAMPING for damping_s, then the ramp for stand_ramp_s, then WALK (one tick of tolerance for the t comparison).
  EXPECT_NEAR(static_cast<double>(stand), 20.0, 1.0);
  EXPECT_NEAR(static_cast<double>(walk - stand), 200.0, 1.0);
  for (long i = 0; i < static_cast<long>(ticks.size()); ++i) {
    const Mode expected = i < stand ? Mode::kDamping : (i < walk ? Mode::kStand : Mode::kWalk);
    ASSERT_EQ(ticks[static_cast<std::size_t>(i)].mode, expected) << "tick " << i;
  }
  // DAMPING ticks command damping, and so does the tick that flips to STAND (at its end).
  for (long i = 0; i <= stand; ++i) ExpectDamping(commands_[static_cast<std::size_t>(i)], "initial damping");
  // STAND and WALK hold the robot: stiffness on every joint, finite commands.
  for (std::size_t i = static_cast<std::size_t>(stand) + 1; i < ticks.size(); ++i) {
    ASSERT_TRUE(AllFinite(commands_[i])) << "tick " << i;
    double kp_sum = 0.0;
    for (const auto& j : commands_[i].joint) kp_sum += j.kp;
    ASSERT_GT(kp_sum, 0.0) << "tick " << i;
  }
  EXPECT_GT(mpc_->submits(), 0U);  // WALK asked the MPC
  EXPECT_EQ(loop_->mode(), Mode::kWalk);
  EXPECT_FALSE(loop_->faults().any());
  EXPECT_EQ(loop_->stats().overruns, 0U);
  EXPECT_EQ(loop_->stats().cycles, 501U);
}

TEST_F(RtLoopModeTest, StaysInStandUntilWalkIsRequested) {
  lc_.walk_after_stand = false;
  script_ = [this](std::uint64_t cycle, double, Mode) {
    if (cycle == 350) loop_->RequestWalk();
  };
  ASSERT_EQ(Run(), 0);
  const long walk = obs_.First(Mode::kWalk);
  EXPECT_EQ(walk, 351);  // requested after tick 350: the next tick enters WALK
  EXPECT_EQ(obs_.ticks[350].mode, Mode::kStand);
  EXPECT_EQ(loop_->mode(), Mode::kWalk);
}

TEST_F(RtLoopModeTest, StopRequestReturnsFromWalkToStandAndStaysThere) {
  script_ = [this](std::uint64_t cycle, double, Mode) {
    if (cycle == 300) loop_->RequestStop();
  };
  ASSERT_EQ(Run(), 0);
  ASSERT_EQ(obs_.ticks[300].mode, Mode::kWalk);
  // The WALK tick that sees the request switches to STAND; no walking again.
  EXPECT_EQ(obs_.ticks[301].mode, Mode::kStand);
  for (std::size_t i = 301; i < obs_.ticks.size(); ++i) ASSERT_EQ(obs_.ticks[i].mode, Mode::kStand) << i;
  EXPECT_EQ(loop_->mode(), Mode::kStand);
  EXPECT_FALSE(loop_->faults().any());
}

TEST_F(RtLoopModeTest, EstopLatchesAndDampsUntilTheEnd) {
  script_ = [this](std::uint64_t cycle, double, Mode) {
    if (cycle == 260) loop_->RequestEstop();
  };
  EXPECT_EQ(Run(), 1);
  ASSERT_TRUE(loop_->faults().has(FaultId::kEstop));
  const core::FaultRecord& r = loop_->faults().record(FaultId::kEstop);
  EXPECT_EQ(r.cycle, 261U);
  EXPECT_EQ(loop_->faults().first().id, FaultId::kEstop);
  EXPECT_EQ(obs_.ticks[260].mode, Mode::kWalk);
  ExpectDampingFrom(261, "after the e-stop");
  EXPECT_EQ(obs_.ticks.size(), 501U);  // the loop keeps running (damping), it does not stop commanding
}

TEST_F(RtLoopModeTest, JointLimitFaultDampsOnTheTickItIsSeen) {
  const int joint = 6;
  const double q_bad = 3.5;  // far outside every joint's range
  script_ = [this, joint, q_bad](std::uint64_t cycle, double, Mode) {
    if (cycle == 120) hal_->joints.sample.joint[joint].q = q_bad;  // read on tick 121
  };
  EXPECT_EQ(Run(), 1);
  ASSERT_TRUE(loop_->faults().has(FaultId::kJointPositionLimit));
  const core::FaultRecord& r = loop_->faults().record(FaultId::kJointPositionLimit);
  EXPECT_EQ(r.cycle, 121U);
  EXPECT_EQ(r.index, joint);
  EXPECT_EQ(r.value, q_bad);
  EXPECT_EQ(obs_.ticks[120].mode, Mode::kStand);
  ExpectDampingFrom(121, "after the limit fault");
  EXPECT_EQ(commands_[121].joint[joint].q_des, q_bad);  // damping holds no position: it is the measured one
}

TEST_F(RtLoopModeTest, HalReadErrorLatchesWithTheCycleAndDamps) {
  script_ = [this](std::uint64_t cycle, double, Mode) {
    if (cycle == 280) hal_->joints.read_status = core::Status::kIoError;
    if (cycle == 290) hal_->joints.read_status = core::Status::kOk;  // recovered: the fault stays latched
  };
  EXPECT_EQ(Run(), 1);
  ASSERT_TRUE(loop_->faults().has(FaultId::kHalReadError));
  const core::FaultRecord& r = loop_->faults().record(FaultId::kHalReadError);
  EXPECT_EQ(r.cycle, 281U);
  EXPECT_EQ(r.value, static_cast<double>(core::Status::kIoError));
  ExpectDampingFrom(281, "after the read error");
}

TEST_F(RtLoopModeTest, ImuReadErrorIsAHalReadErrorToo) {
  script_ = [this](std::uint64_t cycle, double, Mode) {
    if (cycle == 100) hal_->imu.read_status = core::Status::kIoError;
  };
  EXPECT_EQ(Run(), 1);
  ASSERT_TRUE(loop_->faults().has(FaultId::kHalReadError));
  EXPECT_EQ(loop_->faults().record(FaultId::kHalReadError).cycle, 101U);
  ExpectDampingFrom(101, "after the IMU error");
}

TEST_F(RtLoopModeTest, HalReadErrorAtInitNeverLeavesDamping) {
  hal_->joints.read_status = core::Status::kIoError;
  EXPECT_EQ(Run(), 1);
  ASSERT_TRUE(loop_->faults().has(FaultId::kHalReadError));
  EXPECT_EQ(loop_->faults().record(FaultId::kHalReadError).cycle, 0U);
  EXPECT_EQ(obs_.First(Mode::kStand), -1);
  ExpectDampingFrom(0, "after the INIT read error");
}

TEST_F(RtLoopModeTest, NonFiniteMeasurementFaultsAndNeverReachesTheDrivers) {
  script_ = [this](std::uint64_t cycle, double, Mode) {
    if (cycle == 240) {
      hal_->joints.sample.joint[3].q = std::numeric_limits<double>::quiet_NaN();
      hal_->joints.sample.joint[4].qd = std::numeric_limits<double>::infinity();
    }
  };
  EXPECT_EQ(Run(), 1);
  EXPECT_TRUE(loop_->faults().has(FaultId::kNonFiniteState));
  EXPECT_EQ(loop_->faults().record(FaultId::kNonFiniteState).cycle, 241U);
  EXPECT_EQ(loop_->faults().first().cycle, 241U);
  ExpectDampingFrom(241, "after the NaN measurement");  // includes: every written value finite
  EXPECT_EQ(commands_[241].joint[3].q_des, 0.0);  // the sanitiser's hold value for an unknown position
}

TEST_F(RtLoopModeTest, OverrunSkipsTheMissedPeriodsAndStaysOnTheGrid) {
  std::vector<std::int64_t> deadlines;
  deadlines.reserve(1000);
  script_ = [this, &deadlines](std::uint64_t cycle, double, Mode) {
    deadlines.push_back(clock_.last_deadline_ns);
    if (cycle == 150) clock_.Advance(5 * kPeriodNs / 2);  // this tick takes 2.5 periods
  };
  ASSERT_EQ(Run(), 0);
  // Tick 150 ends at 152.5 periods: deadlines 151 and 152 are missed and skipped; the next tick is cycle 153.
  const long i150 = TickOf(150);
  ASSERT_GE(i150, 0);
  EXPECT_EQ(obs_.ticks[static_cast<std::size_t>(i150) + 1].cycle, 153U);
  EXPECT_EQ(TickOf(151), -1);
  EXPECT_EQ(TickOf(152), -1);
  EXPECT_EQ(loop_->stats().overruns, 1U);
  EXPECT_EQ(loop_->stats().skipped_periods, 2U);
  EXPECT_EQ(loop_->stats().max_consecutive_overruns, 1);
  // Every deadline the loop slept to is on the original grid, and each tick's t is its cycle's grid time.
  for (const std::int64_t d : deadlines) ASSERT_EQ(d % kPeriodNs, 0);
  for (const auto& tick : obs_.ticks) ASSERT_NEAR(tick.t, static_cast<double>(tick.cycle) * 1e-3, 1e-12);
  EXPECT_FALSE(loop_->faults().any());
}

TEST_F(RtLoopModeTest, OverrunsInARowBeyondTheBoundLatchTickOverrun) {
  script_ = [this](std::uint64_t cycle, double, Mode) {
    if (cycle >= 200) clock_.Advance(3 * kPeriodNs / 2);  // every tick from here takes 1.5 periods
  };
  EXPECT_EQ(Run(), 1);
  ASSERT_TRUE(loop_->faults().has(FaultId::kTickOverrun));
  const core::FaultRecord& r = loop_->faults().record(FaultId::kTickOverrun);
  EXPECT_EQ(r.value, lc_.safety.max_consecutive_overruns + 1.0);
  EXPECT_EQ(loop_->faults().first().id, FaultId::kTickOverrun);
  // 1.5 periods per tick: each overrun skips one period, so ticks come every 2 cycles from 200 on.
  const long i200 = TickOf(200);
  ASSERT_GE(i200, 0);
  EXPECT_EQ(obs_.ticks[static_cast<std::size_t>(i200) + 1].cycle, 202U);
  // The fault latches on the tick after the 11th overrun in a row: tick 200 + 2 * 11.
  EXPECT_EQ(r.cycle, 222U);
  ExpectDampingFrom(TickOf(222), "after the overruns");
}

TEST_F(RtLoopModeTest, StaleMpcPlanInWalkLatchesAfterTheHold) {
  script_ = [this](std::uint64_t cycle, double, Mode) {
    if (cycle == 300) mpc_->frozen = true;  // the MPC stops publishing
  };
  lc_.duration_s = 1.2;
  EXPECT_EQ(Run(), 1);
  ASSERT_TRUE(loop_->faults().has(FaultId::kStalePlan));
  const core::FaultRecord& r = loop_->faults().record(FaultId::kStalePlan);
  // Stale above max_plan_age_s, held for stale_hold_s more: the fault trips at an age just above their sum.
  const double bound = lc_.safety.max_plan_age_s + lc_.safety.stale_hold_s;
  EXPECT_GT(r.value, bound);
  EXPECT_LT(r.value, bound + 0.01);
  EXPECT_EQ(loop_->faults().first().id, FaultId::kStalePlan);
  ExpectDampingFrom(TickOf(r.cycle), "after the stale plan");
}

}  // namespace
}  // namespace strider::firmware
