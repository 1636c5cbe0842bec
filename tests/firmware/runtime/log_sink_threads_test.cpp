// SPDX-License-Identifier: MIT
// The RT -> log path with its real threads: the loop thread pushes records as fast as it can while the LogWorker
// thread drains them to log.csv; every record is either written, in push order, or counted as a drop. Run under
// ThreadSanitizer in build-tsan (label `threads`).
#include "firmware/runtime/log_sink.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

namespace strider::firmware {
namespace {

TEST(LogSinkThreadsTest, EveryPushedRecordIsWrittenInOrderOrCountedAsDropped) {
  constexpr std::uint64_t kRecords = 20000;
  const std::string dir = ::testing::TempDir();
  LogSink log;
  log.Open(dir);
  log.StartWorker(1);
  std::uint64_t refused = 0;
  LogRecord r;
  // Pushes paced by a ~10 us busy wait (like ticks, faster), so that the worker drains while the loop pushes; the
  // pacing only shapes the overlap, the assertions hold for any interleaving.
  for (std::uint64_t c = 0; c < kRecords; ++c) {
    r.cycle = c;
    r.t = static_cast<double>(c) * 1e-3;
    if (!log.Push(r)) ++refused;
    const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(10);
    while (std::chrono::steady_clock::now() < until) {
    }
  }
  log.Stop();  // drains the rest
  EXPECT_EQ(log.drops(), refused);
  EXPECT_EQ(log.written() + log.drops(), kRecords);

  // log.csv: a header, then one line per written record with strictly increasing cycles.
  std::ifstream in(dir + "/log.csv");
  ASSERT_TRUE(in.good());
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line.rfind("t,cycle,", 0), 0U);
  std::uint64_t lines = 0, out_of_order = 0;
  long long last = -1;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string t, cycle;
    std::getline(ls, t, ',');
    std::getline(ls, cycle, ',');
    const long long c = std::stoll(cycle);
    if (c <= last) ++out_of_order;
    last = c;
    ++lines;
  }
  EXPECT_EQ(lines, log.written());
  EXPECT_EQ(out_of_order, 0U);
  std::printf("log path: %llu records written, %llu dropped (ring of %zu)\n",
              static_cast<unsigned long long>(log.written()), static_cast<unsigned long long>(log.drops()),
              LogSink::kCapacity);
}

}  // namespace
}  // namespace strider::firmware
