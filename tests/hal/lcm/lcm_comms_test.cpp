// SPDX-License-Identifier: MIT
// The comms thread over memq:// in-process: accepted commands reach the RT side (e-stop past a full queue),
// rejected ones are counted per reason and reported and never reach it, heartbeats, the telemetry rate and the
// link statistics in telemetry, obstacles into loop time and their staleness rule, the LCM log, a bad URL.
#include "hal/lcm/lcm_comms.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <set>
#include <thread>

#include "control/core/status.hpp"
#include "tests/hal/lcm/link_test_support.hpp"

namespace strider::hal::lcm {
namespace {

using core::OperatorCommandKind;
using core::RejectReason;
using test::Recorder;
using test::SetClock;
using test::TestKey;
using test::TestOperator;

std::string WriteKey(const std::string& name, const Key& k) {
  const std::string p = ::testing::TempDir() + "/" + name + std::to_string(::getpid());
  std::remove(p.c_str());
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(k.bytes.data()), kKeyBytes);
  ::chmod(p.c_str(), 0600);
  return p;
}

struct Robot {
  explicit Robot(::lcm::LCM& lcm, const std::string& key_file, const std::string& log = "")
      : obstacles(clock, OperatorLimits{}.obstacle_max_age_s, &MonotonicNowNs), comms(Config(key_file, log), link, &obstacles, &lcm) {}
  static CommsConfig Config(const std::string& key_file, const std::string& log) {
    CommsConfig c;
    c.url = "memq://";
    c.key_file = key_file;
    c.log_file = log;
    return c;
  }
  // Handles everything queued on the shared handle (the comms thread's work, done here deterministically).
  void Spin() {
    for (int i = 0; i < 8; ++i) comms.SpinOnce(0);
  }
  SetClock clock;
  LinkMailbox link;
  LcmObstacleSource obstacles;
  LcmComms comms;
};

class LcmCommsTest : public ::testing::Test {
 protected:
  ::lcm::LCM lcm{"memq://"};
  std::string key_file = WriteKey("comms_key", TestKey());
  void TearDown() override { std::remove(key_file.c_str()); }
};

TEST_F(LcmCommsTest, AnAcceptedGoalReachesTheRtSideAndIsAcknowledged) {
  Robot robot(lcm, key_file);
  Recorder rec(lcm);
  TestOperator op(lcm, TestKey());
  core::OperatorCommand goal = op.Make(OperatorCommandKind::kWalkToGoal);
  goal.goal_x_m = 1.5;
  goal.goal_y_m = 0.3;
  goal.goal_yaw_rad = 0.5;
  op.PublishBytes(op.Encode(goal));
  robot.Spin();
  robot.link.Poll(7'000'000);
  core::OperatorCommand got;
  ASSERT_TRUE(robot.link.TakeCommand(&got));
  EXPECT_EQ(got.kind, OperatorCommandKind::kWalkToGoal);
  EXPECT_EQ(got.seq, goal.seq);
  EXPECT_EQ(got.goal_x_m, 1.5);
  EXPECT_EQ(got.goal_yaw_rad, 0.5);
  EXPECT_EQ(got.arrival_ns, 7'000'000);
  EXPECT_FALSE(robot.link.TakeCommand(&got));
  EXPECT_EQ(robot.link.last_heartbeat_ns(), 7'000'000);  // an accepted command counts as a heartbeat
  EXPECT_EQ(robot.comms.stats().commands_accepted, 1U);
  EXPECT_EQ(robot.comms.stats().rejected_total(), 0U);
  const auto ev = rec.events();
  ASSERT_EQ(ev.size(), 1U);
  EXPECT_EQ(ev[0].kind, strider_lcm::event_t::KIND_COMMAND_ACCEPTED);
  EXPECT_EQ(ev[0].code, static_cast<int>(OperatorCommandKind::kWalkToGoal));
  EXPECT_EQ(static_cast<std::uint64_t>(ev[0].command_sender), goal.sender);
  EXPECT_EQ(static_cast<std::uint64_t>(ev[0].command_seq), goal.seq);
  EXPECT_EQ(static_cast<std::uint64_t>(ev[0].boot_id), robot.comms.boot_id());
}

TEST_F(LcmCommsTest, RejectedCommandsAreCountedPerReasonReportedAndNeverReachTheRtSide) {
  Robot robot(lcm, key_file);
  Recorder rec(lcm);
  TestOperator op(lcm, TestKey());
  TestOperator forger(lcm, TestKey(0x21), 0xbad);
  forger.Send(OperatorCommandKind::kWalkToGoal);                    // bad_mac
  const auto replay = op.Encode(op.Make(OperatorCommandKind::kStand));
  op.PublishBytes(replay);                                          // accepted
  op.PublishBytes(replay);                                          // replayed
  op.PublishBytes(std::vector<std::uint8_t>{1, 2, 3});               // malformed
  op.PublishBytes(op.Encode(op.Make(OperatorCommandKind::kStop, -2'000'000)));  // stale
  op.PublishBytes(op.Encode(op.Make(OperatorCommandKind::kStop, +2'000'000)));  // future
  core::OperatorCommand fast = op.Make(OperatorCommandKind::kVelocity);
  fast.vx_mps = 3.0;
  op.PublishBytes(op.Encode(fast));                                 // out_of_range
  robot.Spin();
  const LinkStats s = robot.comms.stats();
  EXPECT_EQ(s.commands_accepted, 1U);
  for (RejectReason r : {RejectReason::kBadMac, RejectReason::kReplayed, RejectReason::kMalformed,
                         RejectReason::kStale, RejectReason::kFuture, RejectReason::kOutOfRange}) {
    EXPECT_EQ(s.commands_rejected[static_cast<std::size_t>(r)], 1U) << ToString(r);
    EXPECT_EQ(rec.Count(strider_lcm::event_t::KIND_COMMAND_REJECTED, static_cast<int>(r)), 1U) << ToString(r);
  }
  EXPECT_EQ(s.rejected_total(), 6U);
  robot.link.Poll(1);
  core::OperatorCommand got;
  ASSERT_TRUE(robot.link.TakeCommand(&got));  // only the stand
  EXPECT_EQ(got.kind, OperatorCommandKind::kStand);
  EXPECT_FALSE(robot.link.TakeCommand(&got));
}

TEST_F(LcmCommsTest, AnEstopPassesAFullCommandQueue) {
  Robot robot(lcm, key_file);
  Recorder rec(lcm);
  TestOperator op(lcm, TestKey());
  for (std::size_t i = 0; i <= LinkMailbox::kCommandSlots; ++i) op.Send(OperatorCommandKind::kStand);
  const core::OperatorCommand estop = op.Send(OperatorCommandKind::kEstop);
  robot.Spin();
  EXPECT_EQ(robot.comms.stats().commands_rejected[static_cast<std::size_t>(RejectReason::kQueueFull)], 1U);
  EXPECT_EQ(rec.Count(strider_lcm::event_t::KIND_COMMAND_REJECTED, static_cast<int>(RejectReason::kQueueFull)), 1U);
  robot.link.Poll(5);
  core::OperatorCommand got;
  ASSERT_TRUE(robot.link.TakeCommand(&got));
  EXPECT_EQ(got.kind, OperatorCommandKind::kEstop);  // first, although 16 commands were queued before it
  EXPECT_EQ(got.seq, estop.seq);
  std::size_t stands = 0;
  while (robot.link.TakeCommand(&got)) stands += got.kind == OperatorCommandKind::kStand ? 1 : 0;
  EXPECT_EQ(stands, LinkMailbox::kCommandSlots);
}

TEST_F(LcmCommsTest, HeartbeatsMoveTheLastHeartbeatTimeAndQueueNothing) {
  Robot robot(lcm, key_file);
  TestOperator op(lcm, TestKey());
  robot.link.Poll(1'000);
  EXPECT_EQ(robot.link.last_heartbeat_ns(), hal::OperatorLink::kNever);
  op.Send(OperatorCommandKind::kHeartbeat);
  robot.Spin();
  robot.link.Poll(2'000);
  robot.link.Poll(3'000);  // nothing new: the time stays at the poll that saw it
  EXPECT_EQ(robot.link.last_heartbeat_ns(), 2'000);
  core::OperatorCommand got;
  EXPECT_FALSE(robot.link.TakeCommand(&got));
  EXPECT_EQ(robot.comms.stats().heartbeats, 1U);
  // A forged heartbeat keeps nothing alive.
  TestOperator forger(lcm, TestKey(0x99), 0xbad);
  forger.Send(OperatorCommandKind::kHeartbeat);
  robot.Spin();
  robot.link.Poll(4'000);
  EXPECT_EQ(robot.link.last_heartbeat_ns(), 2'000);
}

TEST_F(LcmCommsTest, TelemetryGoesOutAtItsRateWithTheLinkStatistics) {
  Robot robot(lcm, key_file);
  Recorder rec(lcm);
  TestOperator op(lcm, TestKey());
  op.Send(OperatorCommandKind::kStand);
  TestOperator(lcm, TestKey(1), 0xbad).Send(OperatorCommandKind::kStand);  // one bad_mac
  // 1 s of a 1 kHz loop offering a sample every tick; the comms thread spins every 10 ticks.
  for (int tick = 0; tick < 1000; ++tick) {
    robot.link.Poll(static_cast<std::int64_t>(tick) * 1'000'000);
    core::StateTelemetry s;
    s.t_s = tick * 1e-3;
    s.cycle = static_cast<std::uint64_t>(tick);
    s.mode = core::OperatorMode::kStand;
    s.p_WB = core::Vec3(0.1, 0.2, 0.7);
    robot.link.PublishTelemetry(s);
    if (tick == 500) {
      core::OperatorEvent e;
      e.kind = core::OperatorEventKind::kModeChange;
      e.code = static_cast<int>(core::OperatorMode::kWalk);
      e.value = static_cast<double>(core::OperatorMode::kStand);
      robot.link.PublishEvent(e);
    }
    if (tick % 10 == 9) robot.Spin();
  }
  robot.Spin();
  const auto st = rec.states();
  ASSERT_EQ(st.size(), 200U);  // 200 Hz of loop time
  for (std::size_t i = 0; i < st.size(); ++i) {
    EXPECT_EQ(st[i].cycle, static_cast<std::int64_t>(5 * i));
    EXPECT_EQ(st[i].seq, static_cast<std::int64_t>(i + 1));
  }
  const auto& last = st.back();
  EXPECT_EQ(last.mode, strider_lcm::telemetry_t::MODE_STAND);
  EXPECT_DOUBLE_EQ(last.position[1], 0.2);
  EXPECT_TRUE(last.key_loaded);
  EXPECT_EQ(last.commands_accepted, 1);
  EXPECT_EQ(last.commands_rejected[static_cast<int>(RejectReason::kBadMac)], 1);
  EXPECT_EQ(last.telemetry_drops, 0);
  EXPECT_EQ(robot.comms.stats().telemetry_published, 200U);
  EXPECT_EQ(rec.Count(strider_lcm::event_t::KIND_MODE_CHANGE, static_cast<int>(core::OperatorMode::kWalk)), 1U);
}

TEST_F(LcmCommsTest, AFullTelemetryRingDropsAndCounts) {
  Robot robot(lcm, key_file);
  for (std::size_t i = 0; i < LinkMailbox::kTelemetrySlots + 10; ++i) {
    robot.link.Poll(static_cast<std::int64_t>(i) * 10'000'000);  // every sample on a new telemetry period
    robot.link.PublishTelemetry(core::StateTelemetry{});
  }
  EXPECT_EQ(robot.comms.stats().telemetry_drops, 10U);
}

TEST_F(LcmCommsTest, ObstaclesArriveInLoopTime) {
  Robot robot(lcm, key_file);
  TestOperator perception(lcm, TestKey());
  core::ObstacleSet set;
  set.count = 1;
  set.obstacle[0].shape = core::ShapeType::kSphere;
  set.obstacle[0].p_WO = core::Vec3(1.3, 0.5, 0.3);
  set.obstacle[0].v_WO = core::Vec3(0, -0.4, 0);
  set.obstacle[0].size = core::Vec3(0.3, 0, 0);
  robot.clock.Set(42'000'000'000);  // loop time 42 s
  perception.SendObstacles(set, 0);  // measured now (a stamp before the link started would be stale)
  robot.Spin();
  core::ObstacleSet out;
  ASSERT_EQ(robot.obstacles.Read(&out), core::Status::kOk);
  EXPECT_EQ(out.count, 1);
  EXPECT_EQ(out.obstacle[0].p_WO, set.obstacle[0].p_WO);
  EXPECT_EQ(out.obstacle[0].v_WO, set.obstacle[0].v_WO);
  // t = loop now - age: the time handling took (well under the 0.5 s bound; the exact arithmetic is
  // LcmObstacleSourceTest's).
  EXPECT_LE(out.t, 42.0);
  EXPECT_GT(out.t, 42.0 - 0.5);
  EXPECT_EQ(robot.obstacles.freshness(), core::ObstacleFreshness::kFresh);
  EXPECT_EQ(robot.obstacles.Read(&out), core::Status::kWouldBlock);  // nothing newer
  perception.SendObstacles(set, -600'000);  // older than the bound on arrival: rejected
  robot.Spin();
  EXPECT_EQ(robot.comms.stats().obstacles_rejected[static_cast<std::size_t>(RejectReason::kStale)], 1U);
  EXPECT_EQ(robot.comms.stats().obstacles_accepted, 1U);
}

// The staleness rule on its own, with a fake monotonic clock: deterministic.
std::int64_t g_mono_ns = 0;
std::int64_t FakeMono() noexcept { return g_mono_ns; }

TEST(LcmObstacleSourceTest, ASetThatAgesPastTheBoundIsFrozenOnceAndReportedStale) {
  SetClock loop;
  LcmObstacleSource src(loop, 0.5, &FakeMono);
  src.SetEpoch(1'000'000'000);  // loop time 0 at clock 1 s
  core::ObstacleSet out;
  loop.Set(2'000'000'000);
  EXPECT_EQ(src.Read(&out), core::Status::kWouldBlock);
  EXPECT_EQ(src.freshness(), core::ObstacleFreshness::kNever);
  EXPECT_EQ(src.age_s(), -1.0);
  ObstacleArrival a;
  a.set.count = 1;
  a.set.obstacle[0].p_WO = core::Vec3(2, 0, 0.3);
  a.set.obstacle[0].v_WO = core::Vec3(0, 1, 0);
  a.set.obstacle[0].size = core::Vec3(0.2, 0, 0);
  a.arrival_mono_ns = 100;
  a.age_at_arrival_s = 0.05;
  g_mono_ns = 100 + 20'000'000;  // read 20 ms after arrival
  src.Deliver(a);
  ASSERT_EQ(src.Read(&out), core::Status::kOk);
  EXPECT_NEAR(out.t, 1.0 - 0.07, 1e-12);  // loop time 1 s minus 50 + 20 ms
  EXPECT_EQ(out.obstacle[0].v_WO, core::Vec3(0, 1, 0));
  loop.Set(2'400'000'000);  // age 0.47 s: still fresh
  EXPECT_EQ(src.Read(&out), core::Status::kWouldBlock);
  EXPECT_NEAR(src.age_s(), 0.47, 1e-9);
  loop.Set(2'440'000'000);  // age 0.51 s: stale, frozen once
  ASSERT_EQ(src.Read(&out), core::Status::kOk);
  EXPECT_EQ(src.freshness(), core::ObstacleFreshness::kStale);
  EXPECT_EQ(out.obstacle[0].p_WO, core::Vec3(2, 0, 0.3));
  EXPECT_EQ(out.obstacle[0].v_WO, core::Vec3::Zero());
  EXPECT_NEAR(out.t, 1.44, 1e-12);
  EXPECT_EQ(src.Read(&out), core::Status::kWouldBlock);
  // A fresh set ends it.
  a.arrival_mono_ns = g_mono_ns;
  a.age_at_arrival_s = 0.01;
  src.Deliver(a);
  ASSERT_EQ(src.Read(&out), core::Status::kOk);
  EXPECT_EQ(src.freshness(), core::ObstacleFreshness::kFresh);
  EXPECT_EQ(out.obstacle[0].v_WO, core::Vec3(0, 1, 0));
  EXPECT_EQ(src.delivered(), 2U);
}

TEST_F(LcmCommsTest, WithoutAKeyEveryCommandIsRejectedAndTelemetrySaysSo) {
  Robot robot(lcm, "");
  Recorder rec(lcm);
  TestOperator op(lcm, TestKey());
  op.Send(OperatorCommandKind::kWalkToGoal);
  op.Send(OperatorCommandKind::kEstop);
  robot.Spin();
  robot.link.Poll(1);
  core::OperatorCommand got;
  EXPECT_FALSE(robot.link.TakeCommand(&got));
  EXPECT_EQ(robot.comms.stats().commands_rejected[static_cast<std::size_t>(RejectReason::kNoKey)], 2U);
  robot.link.PublishTelemetry(core::StateTelemetry{});
  robot.Spin();
  ASSERT_FALSE(rec.states().empty());
  EXPECT_FALSE(rec.states().back().key_loaded);
}

TEST_F(LcmCommsTest, TheLcmLogHoldsEveryMessageInAndOut) {
  const std::string log = ::testing::TempDir() + "/comms_log_" + std::to_string(::getpid()) + ".lcm";
  {
    Robot robot(lcm, key_file, log);
    TestOperator op(lcm, TestKey());
    op.Send(OperatorCommandKind::kStand);
    robot.Spin();
    robot.link.Poll(0);
    robot.link.PublishTelemetry(core::StateTelemetry{});
    robot.Spin();
    EXPECT_EQ(robot.comms.stats().log_errors, 0U);
  }
  ::lcm::LogFile in(log, "r");
  ASSERT_TRUE(in.good());
  std::multiset<std::string> channels;
  while (const ::lcm::LogEvent* e = in.readNextEvent()) channels.insert(e->channel);
  EXPECT_EQ(channels.count(kCommandChannel), 1U);
  EXPECT_EQ(channels.count(kEventChannel), 1U);  // the accept event
  EXPECT_EQ(channels.count(kStateChannel), 1U);
  std::remove(log.c_str());
}

TEST_F(LcmCommsTest, TheThreadDeliversWhileTheTestThreadPublishes) {
  Robot robot(lcm, key_file);
  TestOperator op(lcm, TestKey());
  robot.comms.Start();
  const core::OperatorCommand sent = op.Send(OperatorCommandKind::kStop);
  core::OperatorCommand got;
  bool taken = false;
  // Poll as an RT loop would, at 1 kHz, for at most 2 s.
  for (int tick = 0; tick < 2000 && !taken; ++tick) {
    robot.link.Poll(tick);
    taken = robot.link.TakeCommand(&got);
    if (!taken) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  robot.comms.Stop();
  ASSERT_TRUE(taken);
  EXPECT_EQ(got.seq, sent.seq);
}

TEST(LcmCommsConfigTest, ABadUrlOrKeyFileIsAConfigError) {
  LinkMailbox link;
  CommsConfig c;
  c.url = "bogus://nothing";
  try {
    LcmComms comms(c, link, nullptr);
    FAIL() << "no error";
  } catch (const core::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--lcm-url 'bogus://nothing'"), std::string::npos) << e.what();
  }
  c.url = "memq://";
  c.key_file = "/nonexistent/strider.key";
  EXPECT_THROW(LcmComms(c, link, nullptr), core::ConfigError);
}

}  // namespace
}  // namespace strider::hal::lcm
