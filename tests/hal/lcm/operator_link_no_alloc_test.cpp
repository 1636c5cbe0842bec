// SPDX-License-Identifier: MIT
// Zero heap allocations on the RT side of the operator link while the link is busy: a thread standing in for the
// RT loop calls every RT-side method (Poll, TakeCommand, last_heartbeat_ns, PublishTelemetry, PublishEvent, the
// obstacle source's Read) at 1 kHz for 1.5 s while the comms thread receives commands, heartbeats and obstacles
// from an operator thread over memq:// and publishes telemetry; the allocation counter covers the RT thread's
// calls (its sleeps excluded). And the counter's own proof: an allocation on that thread is counted.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <thread>

#include "firmware/alloc_counter/alloc_counter.hpp"
#include "hal/lcm/lcm_comms.hpp"
#include "tests/hal/lcm/link_test_support.hpp"

namespace strider::hal::lcm {
namespace {

using firmware::AllocCounter;
using firmware::ScopedAllocPause;

TEST(OperatorLinkNoAllocTest, TheRtSideAllocatesNothingWhileTheLinkIsBusy) {
  const std::string key_file = ::testing::TempDir() + "/no_alloc_key" + std::to_string(::getpid());
  std::remove(key_file.c_str());
  const Key key = test::TestKey();
  std::ofstream(key_file, std::ios::binary).write(reinterpret_cast<const char*>(key.bytes.data()), kKeyBytes);
  ::chmod(key_file.c_str(), 0600);

  ::lcm::LCM lcm("memq://");
  test::SetClock loop_clock;
  LinkMailbox link;
  LcmObstacleSource obstacles(loop_clock, OperatorLimits{}.obstacle_max_age_s, &MonotonicNowNs);
  CommsConfig cfg;
  cfg.url = "memq://";
  cfg.key_file = key_file;
  LcmComms comms(cfg, link, &obstacles, &lcm);
  comms.Start();

  std::atomic<bool> done{false};
  std::thread op_thread([&] {
    test::TestOperator op(lcm, key);
    core::ObstacleSet set;
    set.count = 1;
    set.obstacle[0].size = core::Vec3(0.3, 0, 0);
    for (int i = 0; !done.load(); ++i) {
      op.Send(i % 4 == 0 ? core::OperatorCommandKind::kStand : core::OperatorCommandKind::kHeartbeat);
      if (i % 10 == 0) op.Send(core::OperatorCommandKind::kEstop);
      if (i % 3 == 0) op.SendObstacles(set, -10'000);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });

  std::uint64_t allocations = ~0ULL, taken = 0, estops = 0, fresh_sets = 0, ticks = 0;
  std::thread rt_thread([&] {
    core::StateTelemetry state;
    core::OperatorEvent event;
    event.kind = core::OperatorEventKind::kModeChange;
    core::ObstacleSet set;
    core::OperatorCommand cmd;
    auto next = std::chrono::steady_clock::now();
    AllocCounter::Begin();
    for (int tick = 0; tick < 1500; ++tick) {
      const std::int64_t now = MonotonicNowNs();
      loop_clock.Set(now);
      link.Poll(now);
      while (link.TakeCommand(&cmd)) {
        ++taken;
        estops += cmd.kind == core::OperatorCommandKind::kEstop ? 1 : 0;
      }
      const std::int64_t hb = link.last_heartbeat_ns();
      state.heartbeat_age_s = hb == OperatorLink::kNever ? -1.0 : static_cast<double>(now - hb) * 1e-9;
      state.cycle = static_cast<std::uint64_t>(tick);
      link.PublishTelemetry(state);
      if (tick % 100 == 0) link.PublishEvent(event);
      if (obstacles.Read(&set) == core::Status::kOk) ++fresh_sets;
      ++ticks;
      next += std::chrono::milliseconds(1);
      const ScopedAllocPause pause;  // the sleep stands in for the loop's absolute-deadline wait
      std::this_thread::sleep_until(next);
    }
    allocations = AllocCounter::End();
  });
  rt_thread.join();
  done.store(true);
  op_thread.join();
  comms.Stop();
  std::remove(key_file.c_str());

  const LinkStats s = comms.stats();
  std::printf("RT ticks %llu, commands taken %llu (e-stops %llu), fresh obstacle sets %llu, link accepted %llu, "
              "heartbeats %llu, telemetry published %llu, RT allocations %llu\n",
              static_cast<unsigned long long>(ticks), static_cast<unsigned long long>(taken),
              static_cast<unsigned long long>(estops), static_cast<unsigned long long>(fresh_sets),
              static_cast<unsigned long long>(s.commands_accepted), static_cast<unsigned long long>(s.heartbeats),
              static_cast<unsigned long long>(s.telemetry_published), static_cast<unsigned long long>(allocations));
  EXPECT_EQ(allocations, 0U);
  // The RT side was exercised: every path ran.
  EXPECT_GT(taken, 10U);
  EXPECT_GT(estops, 0U);
  EXPECT_GT(fresh_sets, 10U);
  EXPECT_GT(s.heartbeats, 10U);
  EXPECT_GT(s.telemetry_published, 10U);
}

TEST(OperatorLinkNoAllocTest, TheCounterSeesAnAllocationOnThisThread) {
  if (!AllocCounter::MallocInterposed()) GTEST_SKIP() << "malloc is not interposed in this build";
  // Through a volatile pointer: GCC otherwise elides an allocation whose result is unused.
  void* (*volatile do_malloc)(std::size_t) = std::malloc;
  AllocCounter::Begin();
  void* p = do_malloc(64);
  const std::uint64_t n = AllocCounter::End();
  std::free(p);
  EXPECT_EQ(n, 1U);
}

}  // namespace
}  // namespace strider::hal::lcm
