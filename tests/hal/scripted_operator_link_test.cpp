// SPDX-License-Identifier: MIT
// The scripted operator link of lockstep runs: commands released at their loop times, an e-stop before whatever
// else is due, heartbeats every 0.1 s except while the link is scripted lost, the script's validation, and the
// telemetry decimation it shares with the LCM link.
#include "hal/scripted_operator_link.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace strider::hal {
namespace {

using core::OperatorCommandKind;
using core::RejectReason;
using Action = ScriptStep::Action;

ScriptStep Cmd(double at, OperatorCommandKind kind, double a = 0, double b = 0, double c = 0) {
  ScriptStep s;
  s.at_s = at;
  s.command.kind = kind;
  if (kind == OperatorCommandKind::kWalkToGoal) {
    s.command.goal_x_m = a;
    s.command.goal_y_m = b;
    s.command.goal_yaw_rad = c;
  }
  if (kind == OperatorCommandKind::kVelocity) s.command.vx_mps = a;
  return s;
}
ScriptStep Link(double at, Action a) {
  ScriptStep s;
  s.at_s = at;
  s.action = a;
  return s;
}

constexpr std::int64_t kMs = 1'000'000;

TEST(ScriptedOperatorLinkTest, ReleasesCommandsAtTheirTimesEstopFirst) {
  const std::vector<ScriptStep> script = {Cmd(1.0, OperatorCommandKind::kWalkToGoal, 1.5, 0.3, 0.5),
                                          Cmd(2.0, OperatorCommandKind::kStand), Cmd(2.0, OperatorCommandKind::kEstop),
                                          Cmd(2.5, OperatorCommandKind::kStop)};
  ScriptedOperatorLink link;
  RejectReason why = RejectReason::kNone;
  ASSERT_EQ(link.Load(script.data(), static_cast<int>(script.size()), OperatorLimits{}, &why), -1);
  std::vector<std::pair<std::int64_t, core::OperatorCommand>> taken;
  for (std::int64_t tick = 0; tick <= 3000; ++tick) {
    link.Poll(tick * kMs);
    core::OperatorCommand c;
    while (link.TakeCommand(&c)) taken.emplace_back(tick, c);
  }
  ASSERT_EQ(taken.size(), 4U);
  EXPECT_EQ(taken[0].first, 1000);
  EXPECT_EQ(taken[0].second.kind, OperatorCommandKind::kWalkToGoal);
  EXPECT_EQ(taken[0].second.goal_y_m, 0.3);
  EXPECT_EQ(taken[0].second.arrival_ns, 1000 * kMs);
  EXPECT_EQ(taken[1].first, 2000);
  EXPECT_EQ(taken[1].second.kind, OperatorCommandKind::kEstop);  // scripted after the stand, taken before it
  EXPECT_EQ(taken[2].second.kind, OperatorCommandKind::kStand);
  EXPECT_EQ(taken[3].first, 2500);
  for (std::size_t i = 0; i < taken.size(); ++i) EXPECT_EQ(taken[i].second.sender, ScriptedOperatorLink::kSender);
  EXPECT_EQ(taken[3].second.seq, 4U);
}

TEST(ScriptedOperatorLinkTest, HeartbeatsStopWhileTheLinkIsLost) {
  const std::vector<ScriptStep> script = {Link(3.0, Action::kLinkLost), Link(4.0, Action::kLinkRestored)};
  ScriptedOperatorLink link;
  RejectReason why;
  ASSERT_EQ(link.Load(script.data(), 2, OperatorLimits{}, &why), -1);
  std::int64_t max_gap = 0, prev = 0, gap_end = 0;
  for (std::int64_t tick = 0; tick <= 5000; ++tick) {
    link.Poll(tick * kMs);
    const std::int64_t hb = link.last_heartbeat_ns();
    if (hb != prev && tick > 0) {
      if (hb - prev > max_gap) {
        max_gap = hb - prev;
        gap_end = hb;
      }
      prev = hb;
    }
    if (tick == 0) {
      EXPECT_EQ(hb, 0);
    }
  }
  EXPECT_EQ(max_gap, 1100 * kMs);  // the last one at 2.9 s, the next at 4.0 s
  EXPECT_EQ(gap_end, 4000 * kMs);
}

TEST(ScriptedOperatorLinkTest, ABadScriptNamesItsFirstBadStep) {
  ScriptedOperatorLink link;
  RejectReason why = RejectReason::kNone;
  const std::vector<ScriptStep> far = {Cmd(1, OperatorCommandKind::kStop), Cmd(2, OperatorCommandKind::kWalkToGoal, 25)};
  EXPECT_EQ(link.Load(far.data(), 2, OperatorLimits{}, &why), 1);
  EXPECT_EQ(why, RejectReason::kOutOfRange);
  const std::vector<ScriptStep> fast = {Cmd(1, OperatorCommandKind::kVelocity, 0.5)};
  EXPECT_EQ(link.Load(fast.data(), 1, OperatorLimits{}, &why), 0);
  EXPECT_EQ(why, RejectReason::kOutOfRange);
  const std::vector<ScriptStep> unsorted = {Cmd(2, OperatorCommandKind::kStop), Cmd(1, OperatorCommandKind::kStop)};
  EXPECT_EQ(link.Load(unsorted.data(), 2, OperatorLimits{}, &why), 1);
  const std::vector<ScriptStep> nan = {Cmd(std::nan(""), OperatorCommandKind::kStop)};
  EXPECT_EQ(link.Load(nan.data(), 1, OperatorLimits{}, &why), 0);
  EXPECT_EQ(why, RejectReason::kNonFinite);
  const std::vector<ScriptStep> hb = {Cmd(1, OperatorCommandKind::kHeartbeat)};
  EXPECT_EQ(link.Load(hb.data(), 1, OperatorLimits{}, &why), 0);
  EXPECT_EQ(why, RejectReason::kBadKind);
  // Nothing was loaded by the failed attempts.
  link.Poll(5'000 * kMs);
  core::OperatorCommand c;
  EXPECT_FALSE(link.TakeCommand(&c));
}

TEST(TelemetryRateTest, KeepsOneSamplePerPeriodOnAFixedGrid) {
  TelemetryRate rate(200.0);
  int kept = 0;
  for (std::int64_t t = 0; t < 1000; ++t) kept += rate.Keep(t * kMs) ? 1 : 0;  // 1 kHz for 1 s
  EXPECT_EQ(kept, 200);
  TelemetryRate odd(200.0);
  kept = 0;
  for (std::int64_t t = 0; t < 800; ++t) kept += odd.Keep(t * 1'250'000) ? 1 : 0;  // 800 Hz for 1 s
  EXPECT_EQ(kept, 200);
  TelemetryRate gap(200.0);
  EXPECT_TRUE(gap.Keep(0));
  EXPECT_TRUE(gap.Keep(50 * kMs));   // after a gap: kept, and the grid restarts there
  EXPECT_FALSE(gap.Keep(54 * kMs));
  EXPECT_TRUE(gap.Keep(55 * kMs));
}

}  // namespace
}  // namespace strider::hal
