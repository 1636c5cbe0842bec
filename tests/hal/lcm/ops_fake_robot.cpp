// SPDX-License-Identifier: MIT
// ops_fake_robot: the robot side of the operator link for strider-ctl's end-to-end test, without a controller.
// The real LinkMailbox + LcmComms, driven by a toy 1 kHz loop: a kinematic base that walks straight to a goal or at
// a commanded velocity, "stops at the next double stance" after a fixed 0.3 s, goes to damping on an e-stop in the
// tick that takes it, and stops when heartbeats are missing for more than 0.5 s while walking (the rules phase 2
// gives the RT loop). Records every command it takes (JSON lines) and prints a JSON summary on SIGTERM/SIGINT.
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>

#include "control/core/fault.hpp"
#include "firmware/loaders/cli.hpp"
#include "hal/lcm/lcm_comms.hpp"
#include "hal/lcm/link_mailbox.hpp"
#include "hal/lcm/protocol.hpp"

namespace strider::hal::lcm {
namespace {

using core::OperatorCommandKind;
using core::OperatorMode;

volatile sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

constexpr double kSpeed = 0.5;        // [m/s]
constexpr double kYawRate = 0.8;      // [rad/s]
constexpr double kStopTime = 0.3;     // "the next double stance" [s]
constexpr double kHeartbeatTimeoutS = 0.5;

double Wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

struct Toy {
  OperatorMode mode = OperatorMode::kInit;
  double x = 0, y = 0, yaw = 0, t_stop = 0;
  bool goal = false, reached = false, estopped = false;
  core::OperatorCommand cmd;  // goal or velocity in force
  core::OperatorCommand last;
};

int Main(int argc, char** argv) {
  firmware::Cli cli("ops_fake_robot", "The robot side of the operator link with a toy base (strider-ctl tests).");
  cli.AddString("--lcm-url", "URL", "LCM provider", kDefaultUrl);
  cli.AddString("--key", "FILE", "the robot's key file (none: every command is rejected)");
  cli.AddString("--record", "FILE", "commands taken, one JSON line each");
  cli.AddDouble("--duration", 0.1, 600.0, "run at most this long [s]", 60.0);
  if (!cli.Parse(argc, argv, "ops_fake_robot\n")) return 0;
  signal(SIGTERM, OnSignal);
  signal(SIGINT, OnSignal);

  CommsConfig cfg;
  cfg.url = cli.str("--lcm-url");
  if (cli.given("--key")) cfg.key_file = cli.str("--key");
  LinkMailbox link;
  LcmComms comms(cfg, link, nullptr);
  comms.Start();
  FILE* rec = cli.given("--record") ? std::fopen(cli.str("--record").c_str(), "w") : nullptr;

  Toy r;
  std::uint64_t heartbeat_losses = 0, estops = 0, estop_latency_us_max = 0, taken = 0, mode_refusals = 0;
  const auto period = std::chrono::microseconds(1000);
  const auto t0 = std::chrono::steady_clock::now();
  auto next = t0;
  const double dt = 1e-3;
  for (std::uint64_t cycle = 0; !g_stop; ++cycle) {
    next += period;
    std::this_thread::sleep_until(next);
    const std::int64_t now_ns = MonotonicNowNs();
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (t > cli.num("--duration")) break;
    link.Poll(now_ns);
    const auto event = [&](core::OperatorEventKind kind, int code, double value, const core::OperatorCommand* c) {
      core::OperatorEvent e;
      e.kind = kind;
      e.code = code;
      e.value = value;
      e.t_s = t;
      e.cycle = cycle;
      if (c != nullptr) {
        e.command_sender = c->sender;
        e.command_seq = c->seq;
      }
      link.PublishEvent(e);
    };
    const auto set_mode = [&](OperatorMode m) {
      if (m == r.mode) return;
      event(core::OperatorEventKind::kModeChange, static_cast<int>(m), static_cast<double>(r.mode), nullptr);
      r.mode = m;
    };
    if (r.mode == OperatorMode::kInit && t > 0.1) set_mode(OperatorMode::kStand);

    core::OperatorCommand c;
    while (link.TakeCommand(&c)) {
      ++taken;
      if (rec != nullptr)
        std::fprintf(rec,
                     "{\"kind\": \"%s\", \"sender\": %llu, \"seq\": %llu, \"cycle\": %llu, \"a\": %.6g, "
                     "\"b\": %.6g, \"c\": %.6g}\n",
                     ToString(c.kind), static_cast<unsigned long long>(c.sender), static_cast<unsigned long long>(c.seq),
                     static_cast<unsigned long long>(cycle),
                     c.kind == OperatorCommandKind::kVelocity ? c.vx_mps : c.goal_x_m,
                     c.kind == OperatorCommandKind::kVelocity ? c.vy_mps : c.goal_y_m,
                     c.kind == OperatorCommandKind::kVelocity ? c.wz_radps : c.goal_yaw_rad);
      if (rec != nullptr) std::fflush(rec);
      const bool walkable = r.mode == OperatorMode::kStand || r.mode == OperatorMode::kWalk;
      switch (c.kind) {
        case OperatorCommandKind::kEstop:
          ++estops;
          r.estopped = true;
          r.goal = false;
          set_mode(OperatorMode::kDamping);  // this tick: the one whose Poll() saw it
          // From the link's acceptance to this tick (wall clock; a figure, not a check).
          estop_latency_us_max = std::max<std::uint64_t>(
              estop_latency_us_max, static_cast<std::uint64_t>((now_ns - c.accepted_mono_ns) / 1000));
          break;
        case OperatorCommandKind::kStand:
          if (r.mode == OperatorMode::kDamping) r.estopped = false;
          if (r.mode != OperatorMode::kWalk) set_mode(OperatorMode::kStand);
          break;
        case OperatorCommandKind::kStop:
          if (r.mode == OperatorMode::kWalk) {
            set_mode(OperatorMode::kStopping);
            r.t_stop = t;
          }
          break;
        case OperatorCommandKind::kWalkToGoal:
        case OperatorCommandKind::kVelocity:
          if (!walkable) {
            ++mode_refusals;
            event(core::OperatorEventKind::kCommandRejected, static_cast<int>(core::RejectReason::kRejectedByMode),
                  static_cast<double>(c.kind), &c);
            continue;
          }
          r.cmd = c;
          r.goal = c.kind == OperatorCommandKind::kWalkToGoal;
          r.reached = false;
          set_mode(OperatorMode::kWalk);
          break;
        case OperatorCommandKind::kHeartbeat:
        case OperatorCommandKind::kNone:
          break;
      }
      r.last = c;
      event(core::OperatorEventKind::kCommandApplied, static_cast<int>(c.kind), 0.0, &c);
    }

    const std::int64_t hb = link.last_heartbeat_ns();
    const double hb_age = hb == OperatorLink::kNever ? -1.0 : static_cast<double>(now_ns - hb) * 1e-9;
    if (r.mode == OperatorMode::kWalk && (hb_age < 0 || hb_age > kHeartbeatTimeoutS)) {
      ++heartbeat_losses;
      event(core::OperatorEventKind::kHeartbeatLost, 0, hb_age, nullptr);
      set_mode(OperatorMode::kStopping);
      r.t_stop = t;
    }
    double dist = 0.0, yaw_err = 0.0;
    if (r.goal) {
      dist = std::hypot(r.cmd.goal_x_m - r.x, r.cmd.goal_y_m - r.y);
      yaw_err = Wrap(r.cmd.goal_yaw_rad - r.yaw);
    }
    if (r.mode == OperatorMode::kWalk) {
      if (r.goal) {
        const double step = std::min(dist, kSpeed * dt);
        if (dist > 1e-9) {
          r.x += step * (r.cmd.goal_x_m - r.x) / dist;
          r.y += step * (r.cmd.goal_y_m - r.y) / dist;
        }
        r.yaw += std::clamp(yaw_err, -kYawRate * dt, kYawRate * dt);
        if (dist < 0.05 && std::fabs(yaw_err) < 0.1) {
          r.reached = true;
          set_mode(OperatorMode::kStopping);
          r.t_stop = t;
        }
      } else {
        r.x += (std::cos(r.yaw) * r.cmd.vx_mps - std::sin(r.yaw) * r.cmd.vy_mps) * dt;
        r.y += (std::sin(r.yaw) * r.cmd.vx_mps + std::cos(r.yaw) * r.cmd.vy_mps) * dt;
        r.yaw = Wrap(r.yaw + r.cmd.wz_radps * dt);
      }
    }
    if (r.mode == OperatorMode::kStopping && t - r.t_stop >= kStopTime) {
      if (r.reached) event(core::OperatorEventKind::kGoalReached, 0, dist, nullptr);
      r.goal = false;
      set_mode(OperatorMode::kStand);
    }

    core::StateTelemetry s;
    s.t_s = t;
    s.cycle = cycle;
    s.mode = r.mode;
    s.p_WB = core::Vec3(r.x, r.y, 0.71);
    s.rpy_WB = core::Vec3(0, 0, r.yaw);
    s.goal_active = r.goal;
    s.goal_reached = r.reached;
    s.goal_x_m = r.cmd.goal_x_m;
    s.goal_y_m = r.cmd.goal_y_m;
    s.goal_yaw_rad = r.cmd.goal_yaw_rad;
    s.goal_distance_m = dist;
    s.goal_yaw_error_rad = yaw_err;
    s.heartbeat_age_s = hb_age;
    s.last_command_sender = r.last.sender;
    s.last_command_seq = r.last.seq;
    s.last_command_kind = r.last.kind;
    if (r.estopped) s.fault_mask = std::uint64_t{1} << static_cast<unsigned>(core::FaultId::kEstop);
    link.PublishTelemetry(s);
  }
  comms.Stop();
  if (rec != nullptr) std::fclose(rec);
  const LinkStats st = comms.stats();
  std::printf("{\"taken\": %llu, \"estops\": %llu, \"estop_latency_us_max\": %llu, \"heartbeat_losses\": %llu, "
              "\"mode_refusals\": %llu, \"accepted\": %llu, \"heartbeats\": %llu, \"telemetry_published\": %llu, "
              "\"telemetry_drops\": %llu, \"rejected\": {",
              static_cast<unsigned long long>(taken), static_cast<unsigned long long>(estops),
              static_cast<unsigned long long>(estop_latency_us_max),
              static_cast<unsigned long long>(heartbeat_losses), static_cast<unsigned long long>(mode_refusals),
              static_cast<unsigned long long>(st.commands_accepted), static_cast<unsigned long long>(st.heartbeats),
              static_cast<unsigned long long>(st.telemetry_published),
              static_cast<unsigned long long>(st.telemetry_drops));
  for (std::size_t i = 1; i < st.commands_rejected.size(); ++i)
    std::printf("%s\"%s\": %llu", i > 1 ? ", " : "", ToString(static_cast<core::RejectReason>(i)),
                static_cast<unsigned long long>(st.commands_rejected[i]));
  std::printf("}}\n");
  return 0;
}

}  // namespace
}  // namespace strider::hal::lcm

int main(int argc, char** argv) {
  return strider::firmware::RunMain("ops_fake_robot", &strider::hal::lcm::Main, argc, argv);
}
