// SPDX-License-Identifier: MIT
// The RT -> log path with its real threads: the loop thread pushes records as fast as it can while the LogWorker
// thread hands them to the flight recorder; every record is either in the log, in push order, or counted as a
// drop. Run under ThreadSanitizer in build-tsan (label `threads`).
#include "firmware/runtime/log_sink.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <string>

#include "firmware/loaders/flight_log.hpp"

namespace strider::firmware {
namespace {

TEST(LogSinkThreadsTest, EveryPushedRecordIsWrittenInOrderOrCountedAsDropped) {
  constexpr std::uint64_t kRecords = 20000;
  LogOptions lo;
  lo.run_dir = ::testing::TempDir() + "/log_sink_threads";
  lo.rate_hz = 1000.0;
  lo.log_rate_hz = 0.0;  // every tick
  lo.lockstep = false;
  lo.fsync_s = 0.0;
  LogSink log;
  log.Open(lo);
  log.StartWorker(1);
  std::uint64_t refused = 0;
  LogRecord r;
  // Pushes paced by a ~10 us busy wait (like ticks, faster), so that the worker drains while the loop pushes; the
  // pacing only shapes the overlap, the assertions hold for any interleaving.
  for (std::uint64_t c = 0; c < kRecords; ++c) {
    r.state.cycle = r.joints.cycle = r.timing.cycle = r.obstacles.cycle = c;
    r.state.t = static_cast<double>(c) * 1e-3;
    if (!log.Push(r)) ++refused;
    const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(10);
    while (std::chrono::steady_clock::now() < until) {
    }
  }
  log.Stop();  // drains the rest
  EXPECT_EQ(log.drops(), refused);
  EXPECT_EQ(log.written() + log.drops(), kRecords);
  EXPECT_EQ(log.counters().records_lost, 0U);

  // The state stream: one record per written tick with strictly increasing cycles.
  flog::RunFiles files;
  std::string err;
  ASSERT_TRUE(flog::RunFiles::Find(lo.run_dir, &files, &err)) << err;
  flog::StreamCursor c(files, "state");
  const std::uint8_t* rec = nullptr;
  std::uint64_t cycle = 0, n = 0, out_of_order = 0;
  long long last = -1;
  while (c.Next(&rec, &cycle)) {
    if (static_cast<long long>(cycle) <= last) ++out_of_order;
    last = static_cast<long long>(cycle);
    ++n;
  }
  EXPECT_EQ(n, log.written());
  EXPECT_EQ(out_of_order, 0U);
  std::printf("log path: %llu records written, %llu dropped (ring of %zu)\n",
              static_cast<unsigned long long>(log.written()), static_cast<unsigned long long>(log.drops()),
              LogSink::kCapacity);
}

}  // namespace
}  // namespace strider::firmware
