// SPDX-License-Identifier: MIT
// strider-view-bridge: the live viewer's end of the operator link. Subscribes to the robot's telemetry and events
// and to the signed obstacle messages, checks each with the project's own protocol code (hal/lcm/protocol: the
// generated decoders, MessageVerifier for the signed obstacles_t), bounds every field, and writes one JSON line per
// accepted message, and the link's counters every 0.25 s, to stdout (read by tools/viewer/live_sources.py).
//
// Telemetry and events are not signed by the robot (hal/lcm/README.md, "Channels"): what the bridge checks on
// them is that they decode to exactly their type, that every field is finite and inside a physical bound, and that
// their sequence numbers rise (a duplicate is "replayed", an older unseen one "out_of_order"; neither is shown).
// Obstacle messages are signed: their MAC, freshness and replay are checked with the robot's key, as the robot does.
// Nothing received is ever trusted: a message that fails a check is counted by reason and dropped.
//
// stdout lines (JSON objects, "type" first): ready, state, event, obstacles, counters. Exit 2: bad arguments or key.
#include <lcm/lcm-cpp.hpp>

#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <string>

#include "control/core/status.hpp"
#include "firmware/loaders/cli.hpp"
#include "hal/lcm/protocol.hpp"
#include "strider_lcm/event_t.hpp"
#include "strider_lcm/telemetry_t.hpp"

namespace strider::tools::viewer {
namespace {

namespace hl = hal::lcm;
using core::RejectReason;

volatile std::sig_atomic_t g_stop = 0;
void OnStop(int) { g_stop = 1; }

constexpr int kReasons = static_cast<int>(RejectReason::kCount);
constexpr double kMaxInt = 9007199254740991.0;  // 2^53 - 1: the largest integer a JSON reader keeps exactly

/// A JSON line under construction (fixed buffer: a line never allocates per message).
class Line {
 public:
  explicit Line(const char* type) { Raw("{\"type\":\""), Raw(type), Raw("\""); }
  void Raw(const char* s) {
    while (*s != '\0' && n_ + 1 < sizeof buf_) buf_[n_++] = *s++;
  }
  void Key(const char* k) { Raw(",\""), Raw(k), Raw("\":"); }
  void Num(const char* k, double v) { Key(k), Val(v); }
  void Int(const char* k, std::int64_t v) {
    Key(k);
    char s[32];
    std::snprintf(s, sizeof s, "%lld", static_cast<long long>(v));
    Raw(s);
  }
  void Bool(const char* k, bool v) { Key(k), Raw(v ? "true" : "false"); }
  void Str(const char* k, const char* v) { Key(k), Raw("\""), Raw(v), Raw("\""); }  // v: our own names only
  void Hex(const char* k, std::uint64_t v) {
    char s[24];
    std::snprintf(s, sizeof s, "0x%llx", static_cast<unsigned long long>(v));
    Str(k, s);
  }
  void Val(double v) {
    char s[32];
    std::snprintf(s, sizeof s, "%.9g", std::isfinite(v) ? v : 0.0);
    Raw(s);
  }
  void Vec(const char* k, const double* v, int n) {
    Key(k), Raw("[");
    for (int i = 0; i < n; ++i) {
      if (i > 0) Raw(",");
      Val(v[i]);
    }
    Raw("]");
  }
  /// Writes the line; false when stdout is gone (the server stopped reading).
  bool Emit() {
    Raw("}");
    buf_[n_++] = '\n';
    return std::fwrite(buf_, 1, n_, stdout) == n_ && std::fflush(stdout) == 0;
  }

 private:
  char buf_[8192];
  std::size_t n_ = 0;
};

/// Field checks of an unsigned message: the first failure's reason is kept.
struct Bounds {
  RejectReason reason = RejectReason::kNone;
  void Num(double v, double lo, double hi) {
    if (reason != RejectReason::kNone) return;
    if (!std::isfinite(v)) reason = RejectReason::kNonFinite;
    else if (v < lo || v > hi) reason = RejectReason::kOutOfRange;
  }
  void Vec(const double* v, int n, double lim) {
    for (int i = 0; i < n; ++i) Num(v[i], -lim, lim);
  }
  void Int(std::int64_t v, std::int64_t lo, std::int64_t hi) {
    if (reason == RejectReason::kNone && (v < lo || v > hi)) reason = RejectReason::kOutOfRange;
  }
  void Count(std::int64_t v) { Int(v, 0, static_cast<std::int64_t>(kMaxInt)); }
};

constexpr std::int64_t kMaxCount = static_cast<std::int64_t>(kMaxInt);

/// Checks every field of a telemetry_t against a physical bound (generous: the robot's own limits are tighter).
RejectReason CheckTelemetry(const strider_lcm::telemetry_t& m) {
  Bounds b;
  b.Int(m.seq, 1, kMaxCount);
  b.Count(m.utime);
  b.Num(m.t, 0.0, 1e9);
  b.Count(m.cycle);
  b.Int(m.mode, 0, 4);
  b.Vec(m.position, 3, 1e3);
  b.Vec(m.rpy, 3, 7.0);
  b.Vec(m.velocity, 3, 100.0);
  b.Vec(m.angular_velocity, 3, 100.0);
  b.Vec(m.goal, 3, 1e3);
  b.Num(m.goal_distance, -1.0, 1e4);
  b.Num(m.goal_yaw_error, -7.0, 7.0);
  b.Vec(m.cmd_velocity, 3, 100.0);
  b.Int(m.plan_seq, -1, 2147483647);
  b.Int(m.steps_remaining, -1, 100000);
  b.Int(m.footsteps, 0, 4);
  for (int i = 0; i < m.footsteps && i < 4; ++i) {
    const strider_lcm::footstep_t& f = m.footstep[i];
    b.Int(f.foot, 0, 1);
    b.Vec(f.position, 2, 1e3);
    b.Num(f.yaw, -7.0, 7.0);
    b.Num(f.t_touchdown, -1e9, 1e9);
  }
  b.Int(m.mpc_seq, -1, kMaxCount);
  b.Num(m.mpc_age, -1.0, 1e9);
  b.Num(m.mpc_solve_ms, 0.0, 1e6);
  b.Int(m.mpc_iterations, 0, 1000000);
  b.Count(m.mpc_failures);
  b.Num(m.planner_us, 0.0, 1e9);
  b.Num(m.planner_clearance, -1.0, 1e4);
  b.Num(m.tick_us, 0.0, 1e9);
  b.Num(m.wbc_us, 0.0, 1e9);
  b.Count(m.overruns);
  b.Int(m.first_fault, -1, 63);
  b.Int(m.first_fault_cycle, -1, kMaxCount);
  b.Num(m.heartbeat_age, -1.0, 1e9);
  b.Count(m.last_command_seq);
  b.Int(m.obstacles, 0, 8);
  b.Num(m.obstacle_age, -1.0, 1e9);
  b.Int(m.obstacle_freshness, 0, 2);
  b.Count(m.commands_accepted);
  b.Count(m.obstacles_accepted);
  b.Count(m.heartbeats);
  b.Count(m.telemetry_drops);
  b.Count(m.event_drops);
  for (int i = 0; i < kReasons; ++i) {
    b.Count(m.commands_rejected[i]);
    b.Count(m.obstacles_rejected[i]);
  }
  return b.reason;
}

/// Sequence numbers of one stream of a robot link (boot_id): rises, with a 64-wide window of those seen, so a
/// duplicate (a replay) and an older unseen one (reordered by the network) are told apart; neither is shown.
class SeqWindow {
 public:
  enum class Verdict { kNew, kRestart, kReplayed, kOutOfOrder };
  /// seq, boot_id and utime of a message that passed its field checks.
  Verdict Admit(std::int64_t boot_id, std::int64_t seq, std::int64_t utime, std::uint64_t* lost) {
    *lost = 0;
    if (!have_ || boot_id != boot_id_) {
      // A new boot_id is a restart of the robot's link only when stamped after everything seen from the previous
      // one: a recording of an earlier boot played into the link is a replay.
      if (have_ && utime <= last_utime_) return Verdict::kReplayed;
      const bool restart = have_;
      have_ = true;
      boot_id_ = boot_id;
      top_ = seq;
      seen_ = 1;
      last_utime_ = utime;
      return restart ? Verdict::kRestart : Verdict::kNew;
    }
    if (seq > top_) {
      const std::int64_t shift = seq - top_;
      if (shift > 1) *lost = static_cast<std::uint64_t>(shift - 1);
      seen_ = shift >= 64 ? 1 : (seen_ << shift) | 1;
      top_ = seq;
      if (utime > last_utime_) last_utime_ = utime;
      return Verdict::kNew;
    }
    const std::int64_t back = top_ - seq;
    if (back >= 64 || ((seen_ >> back) & 1U) != 0) return Verdict::kReplayed;
    seen_ |= std::uint64_t{1} << back;
    return Verdict::kOutOfOrder;
  }

 private:
  bool have_ = false;
  std::int64_t boot_id_ = 0;
  std::int64_t top_ = 0;
  std::uint64_t seen_ = 0;  // bit i: seq top_ - i was received
  std::int64_t last_utime_ = 0;
};

/// Counters of one channel.
struct ChannelStats {
  std::uint64_t received = 0;  // messages on the channel, whatever became of them
  std::uint64_t accepted = 0;
  std::uint64_t lost = 0;          // gaps in the sequence
  std::uint64_t out_of_order = 0;  // counted apart from the rejects: the network reorders, nobody forged them
  std::uint64_t restarts = 0;
  std::uint64_t rejected[kReasons] = {};
  std::uint64_t RejectedTotal() const {
    std::uint64_t s = 0;
    for (const std::uint64_t r : rejected) s += r;
    return s;
  }
  void Put(Line& l, const char* name) const {
    l.Key(name);
    l.Raw("{\"received\":");
    l.Val(static_cast<double>(received));
    l.Int("accepted", static_cast<std::int64_t>(accepted));
    l.Int("lost", static_cast<std::int64_t>(lost));
    l.Int("out_of_order", static_cast<std::int64_t>(out_of_order));
    l.Int("restarts", static_cast<std::int64_t>(restarts));
    l.Int("rejected_total", static_cast<std::int64_t>(RejectedTotal()));
    l.Key("rejected");
    l.Raw("{");
    bool first = true;
    for (int i = 1; i < kReasons; ++i) {
      if (rejected[i] == 0) continue;
      if (!first) l.Raw(",");
      first = false;
      l.Raw("\""), l.Raw(hl::ToString(static_cast<RejectReason>(i))), l.Raw("\":");
      l.Val(static_cast<double>(rejected[i]));
    }
    l.Raw("}}");
  }
};

class Bridge {
 public:
  Bridge(const std::string& url, const hl::Key& key)
      : key_(key), verifier_(&key_, hal::OperatorLimits{}, hl::RealtimeNowUs()), lcm_(url) {
    if (!lcm_.good())
      throw core::ConfigError("--lcm-url '" + url + "': LCM cannot open it (udpm://ADDR:PORT?ttl=N; a multicast "
                              "route is needed, e.g. ip route add 239.0.0.0/8 dev lo)");
    lcm_.subscribe(hl::kStateChannel, &Bridge::OnState, this);
    lcm_.subscribe(hl::kEventChannel, &Bridge::OnEvent, this);
    lcm_.subscribe(hl::kObstacleChannel, &Bridge::OnObstacles, this);
  }

  int Run() {
    Line ready("ready");
    ready.Str("state_channel", hl::kStateChannel);
    ready.Str("obstacle_channel", hl::kObstacleChannel);
    if (!ready.Emit()) return 1;
    std::int64_t next_counters = hl::MonotonicNowNs();
    while (g_stop == 0 && !out_closed_) {
      lcm_.handleTimeout(50);
      const std::int64_t now = hl::MonotonicNowNs();
      if (now >= next_counters) {
        next_counters = now + 250'000'000;
        EmitCounters(now);
      }
    }
    return out_closed_ ? 1 : 0;
  }

 private:
  void Reject(ChannelStats& s, RejectReason r) { ++s.rejected[static_cast<int>(r)]; }

  void OnState(const ::lcm::ReceiveBuffer* rb, const std::string&) {
    ++state_.received;
    strider_lcm::telemetry_t m{};
    const int n = static_cast<int>(rb->data_size);
    if (m.decode(rb->data, 0, n) != n) return Reject(state_, RejectReason::kMalformed);
    const RejectReason r = CheckTelemetry(m);
    if (r != RejectReason::kNone) return Reject(state_, r);
    std::uint64_t lost = 0;
    switch (state_seq_.Admit(m.boot_id, m.seq, m.utime, &lost)) {
      case SeqWindow::Verdict::kReplayed: return Reject(state_, RejectReason::kReplayed);
      case SeqWindow::Verdict::kOutOfOrder: ++state_.out_of_order; return;
      case SeqWindow::Verdict::kRestart: ++state_.restarts; break;
      case SeqWindow::Verdict::kNew: break;
    }
    state_.lost += lost;
    ++state_.accepted;
    last_state_ns_ = hl::MonotonicNowNs();
    RateTick(last_state_ns_);
    EmitState(m);
  }

  void EmitState(const strider_lcm::telemetry_t& m) {
    Line l("state");
    l.Hex("boot_id", static_cast<std::uint64_t>(m.boot_id));
    l.Int("seq", m.seq);
    l.Int("utime", m.utime);
    l.Num("latency_ms", static_cast<double>(hl::RealtimeNowUs() - m.utime) * 1e-3);
    l.Num("t", m.t);
    l.Int("cycle", m.cycle);
    l.Int("mode", m.mode);
    l.Vec("position", m.position, 3);
    l.Vec("rpy", m.rpy, 3);
    l.Vec("velocity", m.velocity, 3);
    l.Vec("angular_velocity", m.angular_velocity, 3);
    l.Bool("goal_active", m.goal_active);
    l.Vec("goal", m.goal, 3);
    l.Num("goal_distance", m.goal_distance);
    l.Num("goal_yaw_error", m.goal_yaw_error);
    l.Bool("goal_reached", m.goal_reached);
    l.Vec("cmd_velocity", m.cmd_velocity, 3);
    l.Key("stance");
    l.Raw(m.stance[0] ? "[1," : "[0,");
    l.Raw(m.stance[1] ? "1]" : "0]");
    l.Int("plan_seq", m.plan_seq);
    l.Int("steps_remaining", m.steps_remaining);
    l.Key("footsteps");
    l.Raw("[");
    for (int i = 0; i < m.footsteps; ++i) {
      const strider_lcm::footstep_t& f = m.footstep[i];
      if (i > 0) l.Raw(",");
      l.Raw("{\"foot\":");
      l.Val(f.foot);
      l.Vec("xy", f.position, 2);
      l.Num("yaw", f.yaw);
      l.Num("t_touchdown", f.t_touchdown);
      l.Raw("}");
    }
    l.Raw("]");
    l.Int("mpc_seq", m.mpc_seq);
    l.Num("mpc_age", m.mpc_age);
    l.Num("mpc_solve_ms", m.mpc_solve_ms);
    l.Int("mpc_iterations", m.mpc_iterations);
    l.Int("mpc_status", m.mpc_status);
    l.Int("mpc_failures", m.mpc_failures);
    l.Bool("planner_ran", m.planner_ran);
    l.Int("planner_status", m.planner_status);
    l.Num("planner_us", m.planner_us);
    l.Num("planner_clearance", m.planner_clearance);
    l.Bool("planner_safe", m.planner_safe);
    l.Num("tick_us", m.tick_us);
    l.Num("wbc_us", m.wbc_us);
    l.Int("overruns", m.overruns);
    l.Hex("fault_mask", static_cast<std::uint64_t>(m.fault_mask));
    l.Key("fault_bits");
    l.Raw("[");
    bool first = true;
    for (int i = 0; i < 64; ++i) {
      if (((static_cast<std::uint64_t>(m.fault_mask) >> i) & 1U) == 0) continue;
      if (!first) l.Raw(",");
      first = false;
      l.Val(i);
    }
    l.Raw("]");
    l.Int("first_fault", m.first_fault);
    l.Int("first_fault_cycle", m.first_fault_cycle);
    l.Num("heartbeat_age", m.heartbeat_age);
    l.Int("last_command_kind", m.last_command_kind);
    l.Int("obstacles", m.obstacles);
    l.Num("obstacle_age", m.obstacle_age);
    l.Int("obstacle_freshness", m.obstacle_freshness);
    l.Bool("key_loaded", m.key_loaded);
    l.Int("commands_accepted", m.commands_accepted);
    l.Int("obstacles_accepted", m.obstacles_accepted);
    std::int64_t cr = 0, orj = 0;
    for (int i = 0; i < kReasons; ++i) cr += m.commands_rejected[i], orj += m.obstacles_rejected[i];
    l.Int("commands_rejected", cr);
    l.Int("obstacles_rejected", orj);
    l.Int("heartbeats", m.heartbeats);
    l.Int("telemetry_drops", m.telemetry_drops);
    l.Int("event_drops", m.event_drops);
    if (!l.Emit()) out_closed_ = true;
  }

  void OnEvent(const ::lcm::ReceiveBuffer* rb, const std::string&) {
    ++event_.received;
    strider_lcm::event_t m{};
    const int n = static_cast<int>(rb->data_size);
    if (m.decode(rb->data, 0, n) != n) return Reject(event_, RejectReason::kMalformed);
    Bounds b;
    b.Int(m.kind, 1, 9);
    b.Int(m.seq, 1, kMaxCount);
    b.Count(m.utime);
    b.Num(m.value, -1e9, 1e9);
    b.Num(m.t, 0.0, 1e9);
    b.Count(m.command_seq);
    if (b.reason != RejectReason::kNone) return Reject(event_, b.reason);
    std::uint64_t lost = 0;
    switch (event_seq_.Admit(m.boot_id, m.seq, m.utime, &lost)) {
      case SeqWindow::Verdict::kReplayed: return Reject(event_, RejectReason::kReplayed);
      case SeqWindow::Verdict::kOutOfOrder: ++event_.out_of_order; return;
      case SeqWindow::Verdict::kRestart: ++event_.restarts; break;
      case SeqWindow::Verdict::kNew: break;
    }
    event_.lost += lost;
    ++event_.accepted;
    Line l("event");
    l.Int("seq", m.seq);
    l.Int("kind", m.kind);
    l.Int("code", m.code);
    // The reject reason's name for a rejected command or obstacle set (the text strider-ctl prints too).
    if ((m.kind == strider_lcm::event_t::KIND_COMMAND_REJECTED ||
         m.kind == strider_lcm::event_t::KIND_OBSTACLES_REJECTED) && m.code > 0 && m.code < kReasons)
      l.Str("reason", hl::ToString(static_cast<RejectReason>(m.code)));
    l.Num("value", m.value);
    l.Num("t", m.t);
    if (!l.Emit()) out_closed_ = true;
  }

  void OnObstacles(const ::lcm::ReceiveBuffer* rb, const std::string& channel) {
    ++obstacles_.received;
    hl::ObstacleMessage msg;
    const RejectReason r = verifier_.VerifyObstacles(channel, static_cast<const std::uint8_t*>(rb->data),
                                                     rb->data_size, hl::RealtimeNowUs(), &msg);
    if (r != RejectReason::kNone) return Reject(obstacles_, r);
    ++obstacles_.accepted;
    Line l("obstacles");
    l.Hex("sender", msg.sender);
    l.Int("seq", static_cast<std::int64_t>(msg.seq));
    l.Num("age_s", static_cast<double>(hl::RealtimeNowUs() - msg.stamp_us) * 1e-6);
    l.Key("list");
    l.Raw("[");
    for (int i = 0; i < msg.set.count; ++i) {
      const core::ObstacleState& o = msg.set.obstacle[static_cast<std::size_t>(i)];
      if (i > 0) l.Raw(",");
      l.Raw("{\"id\":");
      l.Val(o.id);
      l.Str("shape", o.shape == core::ShapeType::kSphere ? "sphere"
                     : o.shape == core::ShapeType::kCylinder ? "cylinder" : "box");
      l.Vec("position", o.p_WO.data(), 3);
      l.Vec("velocity", o.v_WO.data(), 3);
      l.Vec("size", o.size.data(), 3);
      l.Raw("}");
    }
    l.Raw("]");
    if (!l.Emit()) out_closed_ = true;
  }

  void RateTick(std::int64_t now) {
    rx_[rx_head_] = now;
    rx_head_ = (rx_head_ + 1) % kRxWindow;
    if (rx_n_ < kRxWindow) ++rx_n_;
  }

  void EmitCounters(std::int64_t now) {
    // Telemetry rate: arrivals within the last second (at most kRxWindow remembered).
    int recent = 0;
    for (int i = 0; i < rx_n_; ++i)
      if (now - rx_[i] <= 1'000'000'000) ++recent;
    Line l("counters");
    l.Num("rate_hz", recent);
    l.Num("age_s", last_state_ns_ == 0 ? -1.0 : static_cast<double>(now - last_state_ns_) * 1e-9);
    state_.Put(l, "state");
    event_.Put(l, "events");
    obstacles_.Put(l, "obstacles");
    if (!l.Emit()) out_closed_ = true;
  }

  static constexpr int kRxWindow = 1024;
  hl::Key key_;
  hl::MessageVerifier verifier_;
  ::lcm::LCM lcm_;
  ChannelStats state_, event_, obstacles_;
  SeqWindow state_seq_, event_seq_;
  std::int64_t last_state_ns_ = 0;
  std::int64_t rx_[kRxWindow] = {};
  int rx_head_ = 0, rx_n_ = 0;
  bool out_closed_ = false;
};

int Main(int argc, char** argv) {
  firmware::Cli cli("strider-view-bridge",
                    "The live viewer's LCM bridge: verified, bounded telemetry as JSON lines on stdout.");
  cli.AddString("--lcm-url", "URL", "LCM provider", hl::kDefaultUrl);
  cli.AddString("--key-file", "FILE", "the robot's key file (as strider-ctl --key: 32 bytes, mode 0600)");
  if (!cli.Parse(argc, argv, "strider-view-bridge\n")) return 0;
  if (!cli.given("--key-file"))
    throw firmware::UsageError{"strider-view-bridge: --key-file FILE is required (the robot's key, the file "
                               "strider-ctl --key uses)"};
  hl::Key key;
  try {
    key = hl::LoadKeyFile(cli.str("--key-file"));
  } catch (const core::ConfigError& e) {
    throw firmware::UsageError{std::string("strider-view-bridge: --key-file: ") + e.what()};
  }
  firmware::InstallStopSignals(&OnStop);
  Bridge bridge(cli.str("--lcm-url"), key);
  return bridge.Run();
}

}  // namespace
}  // namespace strider::tools::viewer

int main(int argc, char** argv) {
  return strider::firmware::RunMain("strider-view-bridge", &strider::tools::viewer::Main, argc, argv);
}
