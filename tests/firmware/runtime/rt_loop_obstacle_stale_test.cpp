// SPDX-License-Identifier: MIT
// [ops] RtLoop and an obstacle source with a staleness bound (hal::ObstacleSource::freshness, as LcmObstacleSource):
// the loop hands the source its t0 once before the first Read(); obstacle data going stale during an operator walk
// is one kObstaclesStale event and a stop at the next double stance (the walk leaves kWalking); staleness while
// standing is reported, nothing stopped; a source without a bound (the null/UDP/sim sources) changes nothing.
// Deterministic: manual clock, null HAL, the real controller, a scripted operator.
#include <gtest/gtest.h>

#include <memory>

#include "firmware/runtime/rt_loop.hpp"
#include "hal/null/null_hal.hpp"
#include "hal/scripted_operator_link.hpp"
#include "tests/firmware/runtime/rt_test_support.hpp"

namespace strider::firmware {
namespace {

constexpr double kRate = 1000.0;

/// One set at the first Read() (empty, "nothing around", unless `set` was given), fresh until loop time stale_at_s,
/// stale from then on.
class BoundedObstacleSource final : public hal::ObstacleSource {
 public:
  explicit BoundedObstacleSource(const hal::Clock& clock) : clock_(clock) {}
  core::Status Read(core::ObstacleSet* out) noexcept override {
    ++reads;
    if (sent_) return core::Status::kWouldBlock;
    sent_ = true;
    *out = set;
    return core::Status::kOk;
  }
  void SetLoopEpoch(std::int64_t clock_ns) noexcept override {
    epoch_ns = clock_ns;
    ++epoch_calls;
    reads_before_epoch = reads;
  }
  core::ObstacleFreshness freshness() const noexcept override {
    return LoopTime() >= stale_at_s ? core::ObstacleFreshness::kStale : core::ObstacleFreshness::kFresh;
  }
  double age_s() const noexcept override { return LoopTime(); }  // measured at loop time 0

  double stale_at_s = 1e9;
  core::ObstacleSet set{};
  std::int64_t epoch_ns = -1;
  int epoch_calls = 0, reads = 0, reads_before_epoch = -1;

 private:
  double LoopTime() const noexcept { return static_cast<double>(clock_.now_ns() - epoch_ns) * 1e-9; }
  const hal::Clock& clock_;
  bool sent_ = false;
};

class RtLoopObstacleStaleTest : public ::testing::Test {
 protected:
  void SetUp() override {
    params_ = DefaultParams(test::Draco3());
    params_.rate_hz = kRate;
    mpc_ = std::make_unique<test::StandingPlanClient>(params_.mpc.mass, params_.mpc.dt);
    controller_.Init(test::Draco3(), params_, mpc_.get());
    clock_.Advance(5'000'000'000);  // the clock does not start at 0: the epoch must be its reading at Run()
    hal_ = std::make_unique<hal::NullHal>(test::Draco3(), params_.posture, clock_);
    source_ = std::make_unique<BoundedObstacleSource>(clock_);
    lc_.rate_hz = kRate;
    lc_.damping_s = 0.02;
    lc_.stand_ramp_s = 0.2;
    lc_.duration_s = 0.9;
    lc_.lockstep = true;
    // The walk's phase in the last tick before the data went stale and in the tick it did (the observer runs after
    // the mode machine).
    obs_.on_tick = [this](std::uint64_t, double t, Mode) {
      if (t < source_->stale_at_s) {
        phase_before_stale_ = controller_.walk_status().phase;
      } else if (!stale_seen_) {
        stale_seen_ = true;
        phase_at_stale_ = controller_.walk_status().phase;
      }
    };
  }

  /// A goal walk commanded at 0.25 s (standing by then); the source goes stale at `stale_at_s`.
  int Run(double stale_at_s, hal::ObstacleSource* source) {
    source_->stale_at_s = stale_at_s;
    hal::ScriptStep step;
    step.at_s = 0.25;
    step.command.kind = core::OperatorCommandKind::kWalkToGoal;
    step.command.goal_x_m = 1.0;
    core::RejectReason why = core::RejectReason::kNone;
    EXPECT_EQ(link_.Load(&step, 1, hal::OperatorLimits{}, &why), -1);
    const hal::Hal h{hal_->joints, hal_->imu, *source, clock_};
    loop_ = std::make_unique<RtLoop>(h, controller_, test::Draco3(), lc_, nullptr, &obs_);
    loop_->SetOperatorLink(&link_);
    return loop_->Run();
  }
  int StaleEvents(std::int32_t* code = nullptr) const {
    int n = 0;
    for (std::size_t i = 0; i < link_.events(); ++i)
      if (link_.event(i).kind == core::OperatorEventKind::kObstaclesStale) {
        ++n;
        if (code != nullptr) *code = link_.event(i).code;
      }
    return n;
  }

  ControllerParams params_;
  std::unique_ptr<test::StandingPlanClient> mpc_;
  locomotion::Controller controller_;
  hal::ManualClock clock_;
  std::unique_ptr<hal::NullHal> hal_;
  std::unique_ptr<BoundedObstacleSource> source_;
  hal::ScriptedOperatorLink link_;
  LoopConfig lc_;
  test::ScriptedObserver obs_;
  std::unique_ptr<RtLoop> loop_;
  bool stale_seen_ = false;
  locomotion::WalkPhase phase_before_stale_ = locomotion::WalkPhase::kIdle;
  locomotion::WalkPhase phase_at_stale_ = locomotion::WalkPhase::kIdle;
};

TEST_F(RtLoopObstacleStaleTest, TheLoopHandsTheSourceItsStartTimeBeforeTheFirstRead) {
  const std::int64_t t0 = clock_.now_ns();
  ASSERT_EQ(Run(1e9, source_.get()), 0);
  EXPECT_EQ(source_->epoch_calls, 1);
  EXPECT_EQ(source_->epoch_ns, t0);
  EXPECT_EQ(source_->reads_before_epoch, 0);
  EXPECT_GT(source_->reads, 800);
  EXPECT_EQ(StaleEvents(), 0);
  EXPECT_EQ(loop_->operator_stats().obstacles_stale, 0U);
}

TEST_F(RtLoopObstacleStaleTest, StaleObstaclesDuringAnOperatorWalkStopItAtTheNextDoubleStance) {
  ASSERT_EQ(Run(0.6, source_.get()), 0) << core::ToString(loop_->faults().first().id);
  ASSERT_TRUE(stale_seen_);
  EXPECT_EQ(phase_before_stale_, locomotion::WalkPhase::kWalking);  // under way when the data went stale
  EXPECT_EQ(phase_at_stale_, locomotion::WalkPhase::kStopping);     // stopping from that tick: next double stance
  std::int32_t code = -1;
  EXPECT_EQ(StaleEvents(&code), 1);  // once per staleness, not once per tick
  EXPECT_EQ(code, 1);                // 1: a walk was stopped
  EXPECT_EQ(loop_->operator_stats().obstacles_stale, 1U);
  EXPECT_EQ(loop_->operator_stats().obstacle_stops, 1U);
}

TEST_F(RtLoopObstacleStaleTest, StaleWhileStandingIsReportedAndStopsNothing) {
  ASSERT_EQ(Run(0.1, source_.get()), 0);
  std::int32_t code = -1;
  EXPECT_EQ(StaleEvents(&code), 1);
  EXPECT_EQ(code, 0);
  EXPECT_EQ(loop_->operator_stats().obstacle_stops, 0U);
  EXPECT_EQ(controller_.walk_status().phase, locomotion::WalkPhase::kWalking);  // the later walk is taken
}

TEST_F(RtLoopObstacleStaleTest, ASourceWithoutABoundChangesNothing) {
  hal::NullObstacleSource none;
  ASSERT_EQ(Run(0.6, &none), 0);
  EXPECT_EQ(phase_at_stale_, locomotion::WalkPhase::kWalking);
  EXPECT_EQ(StaleEvents(), 0);
  EXPECT_EQ(loop_->operator_stats().obstacles_stale, 0U);
  EXPECT_EQ(controller_.walk_status().phase, locomotion::WalkPhase::kWalking);
}

TEST_F(RtLoopObstacleStaleTest, TheMpcIsToldWhetherTheWalkIsOnTheOpenFloor) {
  // Nothing around: every snapshot of the walk is marked open floor (the MPC's tilt_open_floor weight).
  ASSERT_EQ(Run(1e9, source_.get()), 0);
  ASSERT_GT(mpc_->submits(), 5U);
  EXPECT_EQ(mpc_->open_floor_submits(), mpc_->submits());
}

TEST_F(RtLoopObstacleStaleTest, WithAnObstacleAroundTheMpcSnapshotsAreNotOpenFloor) {
  // A sphere 3 m to the side, known from the start: no snapshot is open floor, standing (before the walk's start)
  // or walking (the footstep planner in force).
  source_->set.count = 1;
  source_->set.obstacle[0].p_WO = core::Vec3(0.5, 3.0, 0.3);
  source_->set.obstacle[0].size = core::Vec3(0.3, 0.0, 0.0);
  ASSERT_EQ(Run(1e9, source_.get()), 0) << core::ToString(loop_->faults().first().id);
  ASSERT_GT(mpc_->submits(), 5U);
  EXPECT_EQ(mpc_->open_floor_submits(), 0U);
}

}  // namespace
}  // namespace strider::firmware
