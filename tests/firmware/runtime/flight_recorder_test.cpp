// SPDX-License-Identifier: MIT
// The flight recorder (firmware/runtime/flight_recorder.*) and its format (firmware/loaders/flight_log.*): what is
// written reads back; a torn tail or a corrupt block loses only that block; decimation and the full-rate windows
// around faults; the disk budget over a modelled 24 h; the free-space guard; write errors degrade, never throw;
// run directories never overwrite.
#include "firmware/runtime/flight_recorder.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "firmware/loaders/flight_log.hpp"
#include "firmware/runtime/log_sink.hpp"

namespace strider::firmware {
namespace {

namespace fs = std::filesystem;

std::string Fresh(const std::string& name) {
  const std::string d = ::testing::TempDir() + "/flight_recorder_test/" + name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// A standing robot's tick: slowly varying, deterministic.
LogRecord Tick(std::uint64_t cycle, double rate_hz) {
  LogRecord r;
  const double t = static_cast<double>(cycle) / rate_hz;
  r.state.cycle = r.joints.cycle = r.timing.cycle = r.truth.cycle = r.obstacles.cycle = cycle;
  r.state.t = t;
  r.state.mode = 2;
  r.state.est[0] = static_cast<float>(0.01 * std::sin(0.5 * t));
  r.state.est[2] = 0.93F;
  r.state.com[2] = static_cast<float>(0.9 + 0.001 * std::sin(t));
  for (int i = 0; i < kLogJoints; ++i) {
    const auto k = static_cast<std::size_t>(i);
    r.joints.q[k] = LogFixed(0.5 * std::sin(0.1 * t + i), kLogQScale);
    r.joints.qd[k] = LogFixed(0.05 * std::cos(0.1 * t + i), kLogQdScale);
    r.joints.tau[k] = LogFixed(10.0 + i, kLogTauScale);
    r.joints.kp[k] = 100.0F;
  }
  r.timing.mono_ns = cycle * 1000000ULL;
  r.timing.tick_us = 50.0F;
  return r;
}

std::uint64_t SflBytes(const std::string& root) {
  std::uint64_t n = 0;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(root, ec))
    if (e.is_regular_file(ec) && e.path().extension() == ".sfl") n += e.file_size(ec);
  return n;
}

std::vector<std::uint64_t> Cycles(const std::string& dir, const char* stream) {
  flog::RunFiles files;
  std::string err;
  std::vector<std::uint64_t> out;
  if (!flog::RunFiles::Find(dir, &files, &err)) return out;
  flog::StreamCursor c(files, stream);
  const std::uint8_t* rec = nullptr;
  std::uint64_t cycle = 0;
  while (c.Next(&rec, &cycle)) out.push_back(cycle);
  return out;
}

EventRecord Fault(std::uint64_t cycle) {
  EventRecord e;
  e.cycle = cycle;
  e.kind = static_cast<std::uint16_t>(EventKind::kFault);
  e.code = 14;  // fall
  e.value = 0.4;
  return e;
}

TEST(FlightRecorderTest, WhatIsWrittenReadsBack) {
  LogOptions o;
  o.run_dir = Fresh("roundtrip");
  o.log_rate_hz = 0.0;
  o.truth = true;
  LogSink log;
  log.Open(o);
  for (std::uint64_t c = 0; c < 5000; ++c) {
    LogRecord r = Tick(c, 1000.0);
    r.has_truth = true;
    r.truth.base[0] = static_cast<float>(c) * 1e-4F;
    if (c >= 2000 && c < 3000) {  // obstacles for one second
      r.obstacles.count = 3;
      r.obstacles.p[0][2] = 1.5F;
    }
    ASSERT_TRUE(log.Push(r));
    if (c == 1234) {
      EventRecord e = Fault(c);
      ASSERT_TRUE(log.PushEvent(e));
      PlanRecord p;
      p.cycle = c;
      p.count = 2;
      p.x[1] = 0.25F;
      ASSERT_TRUE(log.PushPlan(p));
      OperatorRecord op;
      op.cycle = c;
      op.seq = 7;
      op.verdict = 1;
      ASSERT_TRUE(log.PushOperator(op));
    }
    if (c % 256 == 0) log.Drain();
  }
  log.Stop();
  EXPECT_EQ(log.counters().records_lost, 0U);
  EXPECT_FALSE(log.counters().degraded);

  flog::RunFiles files;
  std::string err;
  ASSERT_TRUE(flog::RunFiles::Find(o.run_dir, &files, &err)) << err;
  ASSERT_EQ(files.log.size(), 1U);
  flog::LogFile lf;
  ASSERT_TRUE(lf.Open(files.log[0], &err)) << err;
  EXPECT_TRUE(lf.report().clean_end);
  EXPECT_EQ(lf.report().bad_blocks, 0U);
  EXPECT_EQ(lf.schema().Info("rate_hz"), "1000");
  // Every stream, every record, bit for bit.
  flog::StreamCursor state(files, "state"), joints(files, "joints"), truth(files, "truth");
  const std::uint8_t* rec = nullptr;
  std::uint64_t cycle = 0, n = 0;
  while (state.Next(&rec, &cycle)) {
    const LogRecord want = Tick(n, 1000.0);
    ASSERT_EQ(cycle, n);
    ASSERT_EQ(std::memcmp(rec, &want.state, sizeof want.state), 0) << "state record " << n;
    ++n;
  }
  EXPECT_EQ(n, 5000U);
  n = 0;
  while (joints.Next(&rec, &cycle)) {
    const LogRecord want = Tick(n, 1000.0);
    ASSERT_EQ(std::memcmp(rec, &want.joints, sizeof want.joints), 0) << "joints record " << n;
    // Fields through the schema: fixed point scaled back.
    const flog::Field* q = joints.schema()->Find("q");
    ASSERT_NE(q, nullptr);
    EXPECT_NEAR(flog::Value(*q, rec, 3), 0.5 * std::sin(0.1 * static_cast<double>(n) * 1e-3 + 3), 1e-5);
    ++n;
  }
  EXPECT_EQ(n, 5000U);
  const std::uint8_t* trec = nullptr;
  ASSERT_TRUE(truth.Next(&trec, &cycle));
  EXPECT_EQ(Cycles(o.run_dir, "obstacles").size(), 1001U);  // 1000 ticks with obstacles and the one that empties
  EXPECT_EQ(Cycles(o.run_dir, "plan").size(), 1U);
  EXPECT_EQ(Cycles(o.run_dir, "operator").size(), 1U);

  // Events: run start, the fault, run end.
  std::FILE* ev = std::tmpfile();
  EXPECT_EQ(flog::WriteEvents(files, ev, &err), 3);
  std::rewind(ev);
  char buf[4096] = {};
  const std::size_t got = std::fread(buf, 1, sizeof buf - 1, ev);
  std::fclose(ev);
  const std::string text(buf, got);
  EXPECT_NE(text.find("fault"), std::string::npos) << text;
  EXPECT_NE(text.find("fall"), std::string::npos) << text;
  EXPECT_NE(text.find("run_end"), std::string::npos) << text;

  // log.csv: the old columns, one row per tick; obstacles from the truth stream when it has them.
  std::FILE* csv = std::tmpfile();
  flog::CsvOptions co;
  EXPECT_EQ(flog::WriteCsv(files, co, csv, &err), 5000);
  std::fclose(csv);
  // cut: [1.0, 2.0] s -> 1001 ticks of every per-tick stream.
  const std::string cut = o.run_dir + "/cut.sfl.out";
  EXPECT_GT(flog::Cut(files, 1.0, 2.0, cut, &err), 3000);
  flog::RunFiles cf;
  ASSERT_TRUE(flog::RunFiles::Find(cut, &cf, &err));
  flog::StreamCursor cs(cf, "state");
  std::uint64_t first = 0, k = 0;
  while (cs.Next(&rec, &cycle)) {
    if (k++ == 0) first = cycle;
  }
  EXPECT_EQ(k, 1001U);
  EXPECT_EQ(first, 1000U);
}

TEST(FlightRecorderTest, ATornTailOrACorruptBlockLosesOnlyThatBlock) {
  LogOptions o;
  o.run_dir = Fresh("torn");
  o.log_rate_hz = 0.0;
  o.flush_s = 0.05;  // many small blocks
  LogSink log;
  log.Open(o);
  for (std::uint64_t c = 0; c < 3000; ++c) {
    log.Push(Tick(c, 1000.0));
    if (c % 256 == 0) log.Drain();
  }
  log.Stop();
  const std::string path = o.run_dir + "/log-000000.sfl";
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string bytes = ss.str();
  flog::LogFile whole;
  std::string err;
  ASSERT_TRUE(whole.OpenBytes(bytes, &err)) << err;
  const auto& blocks = whole.blocks();
  ASSERT_GT(blocks.size(), 100U);

  // Cut anywhere (a kill -9 or power loss while a block was written): every block before the cut reads back.
  int cuts = 0;
  for (std::size_t cut = blocks[0].offset; cut < bytes.size(); cut += 997) {
    flog::LogFile lf;
    ASSERT_TRUE(lf.OpenBytes(bytes.substr(0, cut), &err)) << "cut at " << cut << ": " << err;
    std::size_t complete = 0;
    for (const auto& b : blocks)
      if (b.offset + flog::kBlockHeaderSize + b.h.payload_size <= cut) ++complete;
    EXPECT_EQ(lf.blocks().size(), complete) << "cut at " << cut;
    EXPECT_EQ(lf.report().bad_blocks, 0U);
    std::vector<std::uint8_t> out;
    for (const auto& b : lf.blocks()) ASSERT_TRUE(lf.Decode(b, &out, &err)) << err;
    ++cuts;
  }
  EXPECT_GT(cuts, 10);

  // One flipped byte in the payload of block 40: that block is skipped, all others decode.
  std::string bad = bytes;
  bad[blocks[40].offset + flog::kBlockHeaderSize + 3] ^= 0x5A;
  flog::LogFile lf;
  ASSERT_TRUE(lf.OpenBytes(bad, &err));
  EXPECT_EQ(lf.report().bad_blocks, 1U);
  EXPECT_EQ(lf.blocks().size(), blocks.size() - 1);
  // A flipped byte in a block header, and garbage between two blocks: the reader resynchronises on the magic.
  std::string hdr = bytes;
  hdr[blocks[50].offset + 13] ^= 0x01;
  hdr.insert(blocks[60].offset, "garbage that is not a block");
  ASSERT_TRUE(lf.OpenBytes(hdr, &err));
  EXPECT_EQ(lf.blocks().size(), blocks.size() - 1);
  EXPECT_GE(lf.report().resyncs, 2U);
  // The header block damaged: no schema, the file is refused (not misread).
  std::string head = bytes;
  head[flog::kBlockHeaderSize + 2] ^= 0x20;
  EXPECT_FALSE(lf.OpenBytes(head, &err));
}

TEST(FlightRecorderTest, DecimatedRunWithFullRateAroundAFault) {
  LogOptions o;
  o.run_dir = Fresh("window");
  o.rate_hz = 1000.0;
  o.log_rate_hz = 100.0;
  o.fault_pre_s = 2.0;
  o.fault_post_s = 1.0;
  o.full_segment_s = 0.5;
  LogSink log;
  log.Open(o);
  for (std::uint64_t c = 0; c <= 20000; ++c) {
    log.Push(Tick(c, 1000.0));
    if (c == 10000) log.PushEvent(Fault(c));
    if (c % 256 == 0) log.Drain();
  }
  log.Stop();
  const LogCounters& k = log.counters();
  EXPECT_TRUE(k.full_tier);
  EXPECT_EQ(k.fault_windows, 1U);
  EXPECT_GT(k.full_recycled, 20U);  // the ring of full-rate segments turned
  // The fault window [8, 11] s is at full rate, the rest at 100 Hz.
  const std::vector<std::uint64_t> cycles = Cycles(o.run_dir, "state");
  std::uint64_t in_window = 0, outside = 0;
  for (std::uint64_t c : cycles) (c >= 8000 && c <= 11000 ? in_window : outside)++;
  EXPECT_GE(in_window, 3001U);
  EXPECT_LE(outside, 1800U + 3000U);  // 100 Hz, plus the full-rate ring's last 2-2.5 s at the end of the run
  EXPECT_GE(outside, 1700U);
  // Pinned segments are named fault-*, the ring's others full-*; nothing of the ring before the window is left.
  int pinned = 0;
  for (const auto& e : fs::directory_iterator(o.run_dir)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("fault-", 0) == 0) ++pinned;
  }
  EXPECT_GE(pinned, 6);  // 3 s of 0.5 s segments
  for (std::uint64_t c = 0; c < 20000; c += 10)
    ASSERT_TRUE(std::binary_search(cycles.begin(), cycles.end(), c)) << "the 100 Hz log misses cycle " << c;
}

// A 24 h stand, modelled: the writer runs 24 h of loop time at a 10 Hz tick rate (a 1 Hz log, the full-rate tier,
// faults every 4 h) with the budget scaled to the data rate, so that it is exceeded ~5x and eviction runs all day;
// every simulated hour the log root stays within the budget. (A real 24 h at 1 kHz writes the same blocks 100x
// more often; the budget logic counts bytes and does not depend on the rate.)
TEST(FlightRecorderTest, TwentyFourHoursStayWithinTheBudget) {
  const std::string root = Fresh("budget24h");
  // A previous run (it must be evicted first, oldest data first).
  {
    LogOptions o;
    o.root = root;
    o.rate_hz = 10.0;
    o.log_rate_hz = 1.0;
    LogSink old;
    old.Open(o);
    for (std::uint64_t c = 0; c < 36000; ++c) {
      old.Push(Tick(c, 10.0));
      if (c % 256 == 0) old.Drain();
    }
    old.Stop();
  }
  const std::uint64_t old_bytes = SflBytes(root);
  ASSERT_GT(old_bytes, 0U);
  LogOptions o;
  o.root = root;
  o.rate_hz = 10.0;
  o.log_rate_hz = 1.0;
  o.fault_pre_s = 120.0;
  o.fault_post_s = 60.0;
  o.full_segment_s = 30.0;
  o.budget_bytes = 3u << 20;
  o.segment_bytes = 256u << 10;
  const auto t0 = std::chrono::steady_clock::now();
  LogSink log;
  log.Open(o);
  const std::uint64_t day = 24 * 3600 * 10;
  std::uint64_t max_bytes = 0;
  for (std::uint64_t c = 0; c <= day; ++c) {
    log.Push(Tick(c, 10.0));
    if (c > 0 && c % (4 * 3600 * 10) == 0) log.PushEvent(Fault(c));
    if (c % 256 == 0) log.Drain();
    if (c % 36000 == 0) max_bytes = std::max(max_bytes, SflBytes(root));
  }
  log.Stop();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  max_bytes = std::max(max_bytes, SflBytes(root));
  const LogCounters& k = log.counters();
  std::printf("24 h model: %.1f s wall, %llu B written, max %llu B on disk (budget %llu), %llu files evicted, "
              "%llu runs evicted, %llu budget drops\n",
              wall, static_cast<unsigned long long>(k.bytes_written), static_cast<unsigned long long>(max_bytes),
              static_cast<unsigned long long>(o.budget_bytes), static_cast<unsigned long long>(k.files_evicted),
              static_cast<unsigned long long>(k.runs_evicted), static_cast<unsigned long long>(k.budget_drops));
  EXPECT_LE(max_bytes, o.budget_bytes);
  EXPECT_GT(k.bytes_written, 4 * o.budget_bytes);  // the budget was really exceeded many times over
  EXPECT_EQ(k.budget_drops, 0U);                   // eviction always made room
  EXPECT_EQ(k.records_lost, 0U);
  EXPECT_EQ(k.runs_evicted, 1U);                   // the previous run went first, whole
  EXPECT_EQ(k.fault_windows, 6U);
  // The newest hours are there at 1 Hz, and the last fault's full-rate window.
  const std::vector<std::uint64_t> cycles = Cycles(fs::path(root) / "latest", "state");
  ASSERT_FALSE(cycles.empty());
  EXPECT_EQ(cycles.back(), day);
  EXPECT_LE(cycles.front(), day - 3600 * 10);
  std::uint64_t window = 0;
  for (std::uint64_t c : cycles)
    if (c + 1200 >= 20 * 3600 * 10 && c <= 20 * 3600 * 10 + 600) ++window;
  EXPECT_GE(window, 1801U) << "the 20 h fault's full-rate window";
}

TEST(FlightRecorderTest, FreeSpaceGuardEvictsThenDropsAndCounts) {
  const std::string root = Fresh("freespace");
  // A disk of 600 kB that holds only the log: free = 600 kB - the log's bytes.
  const std::uint64_t disk = 600u << 10;
  LogOptions o;
  o.root = root;
  o.rate_hz = 1000.0;
  o.log_rate_hz = 0.0;
  o.budget_bytes = 100u << 20;  // the budget is not what stops it
  o.min_free_bytes = 200u << 10;
  o.segment_bytes = 64u << 10;
  o.free_bytes = [&](const std::string&) {
    const std::uint64_t used = SflBytes(root);
    return used >= disk ? 0 : disk - used;
  };
  LogSink log;
  log.Open(o);
  for (std::uint64_t c = 0; c < 60000; ++c) {
    log.Push(Tick(c, 1000.0));
    if (c % 256 == 0) log.Drain();
  }
  log.Stop();
  const LogCounters& k = log.counters();
  std::printf("free-space guard: %llu B written, %llu B left, %llu files evicted\n",
              static_cast<unsigned long long>(k.bytes_written), static_cast<unsigned long long>(SflBytes(root)),
              static_cast<unsigned long long>(k.files_evicted));
  EXPECT_LE(SflBytes(root), disk - o.min_free_bytes + (64u << 10));
  EXPECT_GT(k.files_evicted, 0U);  // old segments of this run went first
  EXPECT_FALSE(k.degraded);        // evicting was enough: nothing lost
  // Now a disk the log cannot make room on (another program fills it): blocks are dropped and counted.
  const std::string root2 = Fresh("freespace_full");
  o.root = root2;
  o.free_bytes = [](const std::string&) { return std::uint64_t{100u << 10}; };
  LogSink full;
  full.Open(o);
  for (std::uint64_t c = 0; c < 5000; ++c) {
    full.Push(Tick(c, 1000.0));
    if (c % 256 == 0) full.Drain();
  }
  full.Stop();
  EXPECT_TRUE(full.counters().degraded);
  EXPECT_GT(full.counters().disk_low_drops, 0U);
  EXPECT_GT(full.counters().records_lost, 0U);
}

TEST(FlightRecorderTest, WriteErrorsDegradeAndAreCounted) {
  // RLIMIT_FSIZE: a write past the limit fails with EFBIG (SIGXFSZ is ignored by Open) -- as a full disk would.
  LogOptions o;
  o.run_dir = Fresh("fsize");
  o.log_rate_hz = 100.0;
  o.fault_pre_s = 1.0;
  o.fault_post_s = 1.0;
  o.full_segment_s = 100.0;
  struct rlimit saved {};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &saved), 0);
  LogSink log;
  log.Open(o);
  struct rlimit lim = saved;
  lim.rlim_cur = 200u << 10;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &lim), 0);
  for (std::uint64_t c = 0; c < 20000; ++c) {
    log.Push(Tick(c, 1000.0));
    if (c % 256 == 0) log.Drain();
  }
  log.Stop();
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &saved), 0);
  const LogCounters& k = log.counters();
  EXPECT_GT(k.write_errors, 0U);
  EXPECT_TRUE(k.degraded);
  EXPECT_TRUE(k.full_tier_off);
  EXPECT_GT(k.records_lost, 0U);
  EXPECT_GE(k.first_loss_t, 0.0);
  // What was written before the limit is intact.
  flog::RunFiles files;
  std::string err;
  ASSERT_TRUE(flog::RunFiles::Find(o.run_dir, &files, &err));
  for (const auto& p : files.log) {
    flog::LogFile lf;
    ASSERT_TRUE(lf.Open(p, &err)) << err;
    EXPECT_EQ(lf.report().bad_blocks, 0U);
  }
  EXPECT_GT(Cycles(o.run_dir, "state").size(), 100U);
}

TEST(FlightRecorderTest, EveryRunGetsItsOwnDirectoryAndLatestPointsAtTheNewest) {
  const std::string root = Fresh("runs");
  std::set<std::string> dirs;
  std::map<std::string, std::uint64_t> sizes;
  for (int run = 0; run < 3; ++run) {
    LogOptions o;
    o.root = root;
    LogSink log;
    log.Open(o);
    for (std::uint64_t c = 0; c < 500; ++c) log.Push(Tick(c, 1000.0));
    log.Drain();
    log.Stop();
    EXPECT_TRUE(dirs.insert(log.run_dir()).second) << "run directory reused: " << log.run_dir();
    EXPECT_EQ(fs::canonical(fs::path(root) / "latest"), fs::canonical(log.run_dir()));
    for (const auto& d : dirs) {  // the earlier runs' logs are untouched
      const std::uint64_t b = SflBytes(d);
      if (sizes.count(d)) {
        EXPECT_EQ(sizes[d], b) << d;
      }
      sizes[d] = b;
    }
  }
  EXPECT_EQ(dirs.size(), 3U);
  // The run number keeps growing even when every run directory is gone.
  for (const auto& d : dirs) fs::remove_all(d);
  const std::string next = CreateRunDirectory(root);
  EXPECT_NE(fs::path(next).filename().string().find("run-000004-"), std::string::npos) << next;
}

TEST(FlightRecorderTest, SchemaRoundTripsAndRejectsMalformedHeaders) {
  const flog::Schema s = MakeLogSchema(true);
  flog::Schema back;
  std::string err;
  ASSERT_TRUE(flog::Schema::Decode(s.Encode(), &back, &err)) << err;
  EXPECT_EQ(back.Encode(), s.Encode());
  ASSERT_NE(back.Stream("joints"), nullptr);
  EXPECT_EQ(back.Stream("joints")->record_size, sizeof(JointsRecord));
  EXPECT_EQ(back.labels["joint"].size(), static_cast<std::size_t>(kLogJoints));
  for (const char* bad : {"", "SFL 2\n", "SFL 1\nstream 1 a 8 tick\nfield 1 4 u64 1 cycle - 1\n",
                          "SFL 1\nfield 1 0 u8 1 x - 1\n", "SFL 1\nstream 1 a 8 tick\nstream 1 b 8 tick\n",
                          "SFL 1\nbogus\n", "SFL 1\nstream 1 a 0 tick\n"})
    EXPECT_FALSE(flog::Schema::Decode(bad, &back, &err)) << bad;
  // An offset near 2^64 must not wrap the outside-its-record check (offset + size would be 0 here).
  err.clear();
  EXPECT_FALSE(flog::Schema::Decode("SFL 1\nstream 1 a 16 tick\nfield 1 18446744073709551615 u8 1 x - 1\n", &back,
                                    &err));
  EXPECT_NE(err.find("field x lies outside its record"), std::string::npos) << err;
}

}  // namespace
}  // namespace strider::firmware
