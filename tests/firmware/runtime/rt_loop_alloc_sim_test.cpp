// SPDX-License-Identifier: MIT
// Zero heap allocations in the RT loop, tick by tick: RtLoop with the ODE HAL, the real controller and the lockstep
// MPC through a 10 s walk (the MPC solve and the physics stand in for other threads and are paused, as in
// strider-sim), counting allocations per tick; and the counter's own proof: an allocation injected into one tick is
// counted, on that tick.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>
#include <cstdio>
#include <vector>

#include "firmware/alloc_counter/alloc_counter.hpp"
#include "control/locomotion/controller.hpp"
#include "control/locomotion/standing_configuration.hpp"
#include "firmware/runtime/log_sink.hpp"
#include "firmware/runtime/startup.hpp"
#include "firmware/runtime/rt_loop.hpp"
#include "firmware/loaders/scenario.hpp"
#include "sim_hal/sim_hal.hpp"
#include "sim_hal/world/world.hpp"
#include "tests/firmware/runtime/rt_test_support.hpp"

namespace strider::firmware {
namespace {

/// Attributes the loop thread's allocation count to ticks: the count grown between two OnHalRead() calls belongs
/// to the tick that starts at the first (everything from its HAL read to the next tick's HAL read: estimator,
/// planner, MPC hand-off, WBC, safety, HAL write, log push). Allocation-free itself (fixed arrays).
class AllocPerTick final : public TickObserver {
 public:
  static constexpr std::size_t kMaxRecords = 64;
  struct Record {
    std::uint64_t cycle;
    std::uint64_t count;
  };

  void OnHalRead(std::uint64_t cycle, core::FaultSet*) noexcept override {
    if (++calls_ == 1) return;  // INIT's read: before the loop's AllocCounter::Begin()
    const std::uint64_t now = AllocCounter::Count();
    // The first tick's interval starts at Begin() (count 0), so its HAL reads are its own.
    if (calls_ > 2) Account(now);
    last_ = calls_ > 2 ? now : 0;
    cycle_ = cycle;
    if (cycle == inject_at) injected_.push_back(static_cast<int>(cycle));  // capacity 0: this allocates
    ++ticks_;
  }
  void OnTick(std::uint64_t cycle, double t, Mode mode, LogRecord*) noexcept override {
    (void)cycle;
    (void)t;
    if (mode == Mode::kWalk) ++walk_ticks_;
  }
  /// Closes the last tick with the loop's final count (rt_heap_allocations).
  void Finish(std::uint64_t final_count) noexcept { Account(final_count); }

  std::uint64_t inject_at = ~std::uint64_t{0};
  std::uint64_t total() const noexcept { return total_; }
  std::uint64_t ticks() const noexcept { return ticks_; }
  std::uint64_t walk_ticks() const noexcept { return walk_ticks_; }
  std::size_t records() const noexcept { return n_; }
  const Record& record(std::size_t i) const noexcept { return rec_[i]; }
  std::uint64_t allocating_ticks() const noexcept { return allocating_ticks_; }

 private:
  void Account(std::uint64_t now) noexcept {
    const std::uint64_t d = now - last_;
    if (d == 0) return;
    total_ += d;
    ++allocating_ticks_;
    if (n_ < kMaxRecords) rec_[n_++] = Record{cycle_, d};
  }
  std::uint64_t calls_ = 0;
  std::uint64_t last_ = 0, cycle_ = 0, ticks_ = 0, walk_ticks_ = 0, total_ = 0, allocating_ticks_ = 0;
  std::array<Record, kMaxRecords> rec_{};
  std::size_t n_ = 0;
  std::vector<int> injected_;
};

struct WalkRun {
  int rc = -1;
  LoopStats stats;
  core::FaultSet faults;
  std::uint64_t mpc_solves = 0;
  double base_x = 0.0;
};

// strider-sim's set-up of the walk scenario, for `duration_s`, with `observer` counting per tick.
WalkRun RunWalk(double duration_s, AllocPerTick* observer) {
  const Scenario scenario = LoadScenario("walk");
  const RobotSetup setup = LoadRobotSetup(strider::test::ModelPath(), "");
  const core::RobotDescription& desc = setup.desc;
  const ControllerParams& params = setup.params;
  StackOptions so;  // lockstep: the MPC solved in the loop's thread, bounded by iterations only (deterministic)
  so.threaded_mpc = false;
  so.lockstep = true;
  so.duration_s = duration_s;
  so.initial_damping_s = 0.002;
  so.walk_after_stand = true;
  // On the heap: the stack (controller, planner, MPC workspaces) is ~1 MB, too much for a frame under ASan.
  const auto stack_owner = std::make_unique<ControllerStack>(setup, &scenario, so);
  ControllerStack& stack = *stack_owner;
  sim::WorldConfig wc;
  wc.step_s = 1.0 / params.rate_hz;
  sim::World world(desc, wc);
  EXPECT_EQ(world.SetState(locomotion::NominalStandingConfiguration(stack.controller().model(), params.posture), core::VelocityVector::Zero()),
            core::Status::kOk);
  sim::SimHal sim_hal(world);
  (void)sim_hal.joints().Enable();
  LogSink log;
  LogOptions lo;
  lo.run_dir = ::testing::TempDir() + "/rt_loop_alloc_sim_log";
  lo.rate_hz = params.rate_hz;
  log.Open(lo);
  RtLoop loop(sim_hal.hal(), stack.controller(), desc, stack.loop_config(), &log, observer);
  WalkRun r;
  r.rc = loop.Run();
  observer->Finish(loop.stats().rt_heap_allocations);
  log.Stop();
  r.stats = loop.stats();
  r.faults = loop.faults();
  r.mpc_solves = stack.mpc_client().solves();
  r.base_x = world.ground_truth().q(0);
  return r;
}

void Print(const char* what, const WalkRun& r, const AllocPerTick& obs) {
  std::printf("%s: %llu ticks (%llu in WALK), rt_heap_allocations %llu, per-tick sum %llu over %llu tick(s), "
              "mpc solves %llu, base x %.2f m, malloc interposed: %s\n",
              what, static_cast<unsigned long long>(obs.ticks()), static_cast<unsigned long long>(obs.walk_ticks()),
              static_cast<unsigned long long>(r.stats.rt_heap_allocations),
              static_cast<unsigned long long>(obs.total()), static_cast<unsigned long long>(obs.allocating_ticks()),
              static_cast<unsigned long long>(r.mpc_solves), r.base_x, AllocCounter::MallocInterposed() ? "yes" : "no");
  for (std::size_t i = 0; i < obs.records(); ++i)
    std::printf("  tick %llu: %llu allocation(s)\n", static_cast<unsigned long long>(obs.record(i).cycle),
                static_cast<unsigned long long>(obs.record(i).count));
}

TEST(RtLoopAllocSimTest, TenSecondWalkAllocatesNothingOnAnyTick) {
  AllocPerTick obs;
  const WalkRun r = RunWalk(10.0, &obs);
  Print("10 s walk", r, obs);
  ASSERT_EQ(r.rc, 0) << core::ToString(r.faults.first().id) << " at cycle " << r.faults.first().cycle;
  EXPECT_GE(obs.ticks(), 10000U);
  EXPECT_GT(obs.walk_ticks(), 8000U);  // walking from 1 s on
  EXPECT_GT(r.mpc_solves, 100U);
  EXPECT_GT(r.base_x, 0.5) << "the robot did not walk";
  EXPECT_EQ(r.stats.rt_heap_allocations, 0U);
  EXPECT_EQ(obs.total(), r.stats.rt_heap_allocations);
  EXPECT_EQ(obs.allocating_ticks(), 0U);
}

TEST(RtLoopAllocSimTest, AnAllocationInjectedIntoOneTickIsCountedOnThatTick) {
  AllocPerTick obs;
  obs.inject_at = 1500;  // in WALK (walking starts at 1 s)
  const WalkRun r = RunWalk(2.0, &obs);
  Print("2 s walk with one injected allocation", r, obs);
  ASSERT_EQ(r.rc, 0);
  EXPECT_GE(r.stats.rt_heap_allocations, 1U);
  EXPECT_EQ(obs.total(), r.stats.rt_heap_allocations);
  ASSERT_EQ(obs.allocating_ticks(), 1U);
  EXPECT_EQ(obs.record(0).cycle, 1500U);
}

}  // namespace
}  // namespace strider::firmware
