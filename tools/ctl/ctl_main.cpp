// SPDX-License-Identifier: MIT
// strider-ctl: the operator's command line over LCM. status, watch, goal, vel, stop, stand, estop, record, replay,
// keygen. Exit codes: 0 done, 1 no answer within --timeout / rejected / the robot did not do it, 2 bad arguments,
// 130 interrupted (a walk is stopped first).
#include <poll.h>
#include <signal.h>
#include <termios.h>
#include <unistd.h>

#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <functional>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "control/core/status.hpp"
#include "firmware/loaders/cli.hpp"
#include "firmware/loaders/version.hpp"
#include "hal/lcm/protocol.hpp"
#include "tools/ctl/ctl_view.hpp"
#include "tools/ctl/operator_client.hpp"

namespace strider::tools::ctl {
namespace {

using core::OperatorCommandKind;
using firmware::UsageError;
using hal::lcm::MonotonicNowNs;

volatile sig_atomic_t g_interrupted = 0;
void OnSignal(int) { g_interrupted = 1; }

constexpr int kExitFailed = 1;
constexpr int kExitInterrupted = 130;
constexpr double kHeartbeatPeriodS = 0.1;  // 5 per heartbeat timeout of the robot (0.5 s)
constexpr double kStatusListenS = 0.1;     // status: listening after the first telemetry [s]
constexpr double kSettleS = 5.0;           // stop / stand / estop: longest wait for the mode after the ack [s]

const char* const kSummary =
    "The operator's command line for a Strider robot over LCM.\n\n"
    "strider-ctl COMMAND [ARGS] [options], COMMAND one of:\n"
    "  status                one line: mode, pose, goal, faults, link\n"
    "  watch                 live view (q or Ctrl-C quits; --heartbeat keeps a walk alive)\n"
    "  goal X Y YAW          walk to (X, Y) [m], heading YAW [rad], world frame; stays in the foreground sending\n"
    "                        heartbeats until the robot stands at the goal (Ctrl-C stops the robot)\n"
    "  vel VX VY WZ          walk at VX, VY [m/s], WZ [rad/s] until --duration or Ctrl-C, then stop\n"
    "  stop                  stop at the next double stance and stand\n"
    "  stand                 stand (from damping: the stand ramp)\n"
    "  estop                 damping now, in every mode\n"
    "  record FILE           write every message on the bus to an LCM log (lcm-logplayer reads it)\n"
    "  replay FILE           publish an LCM log again with its timing (recorded commands are refused by the robot:\n"
    "                        replay protection)\n"
    "  keygen FILE           write a new random 32-byte key, mode 0600 (never overwrites)";

double Seconds(std::int64_t t0_ns) { return static_cast<double>(MonotonicNowNs() - t0_ns) * 1e-9; }

// A positional number with its name, unit and range; bad -> exit 2.
double ParseArg(const std::string& cmd, const std::string& name, const std::string& text, double lo, double hi,
                const char* unit) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v) || v < lo || v > hi) {
    char range[96];
    std::snprintf(range, sizeof range, "[%g, %g] %s", lo, hi, unit);
    throw UsageError{"strider-ctl " + cmd + ": " + name + " must be a number in " + range + " (got '" + text + "')"};
  }
  return v;
}

struct Context {
  std::string cmd;
  std::vector<std::string> args;
  firmware::Cli* cli = nullptr;
  std::string url;
  double timeout_s = 2.0;
  bool quiet = false;
};

int NoAnswer(const Context& c, const char* what) {
  std::fprintf(stderr,
               "strider-ctl %s: no %s from the robot within %g s on %s (is its link running with this --lcm-url? on "
               "one host a multicast route on lo is needed: ip link set lo multicast on; ip route add 239.0.0.0/8 "
               "dev lo)\n",
               c.cmd.c_str(), what, c.timeout_s, c.url.c_str());
  return kExitFailed;
}

bool Mine(const OperatorClient& client, const strider_lcm::telemetry_t& s, const core::OperatorCommand& sent) {
  return static_cast<std::uint64_t>(s.last_command_sender) == client.sender() &&
         static_cast<std::uint64_t>(s.last_command_seq) >= sent.seq;
}

// The RT loop refused one of this session's commands (mode machine), reported as an event.
bool RefusedByRobot(const std::vector<strider_lcm::event_t>& events, const OperatorClient& client,
                    const core::OperatorCommand& sent, std::string* why) {
  for (const auto& e : events)
    if (e.kind == strider_lcm::event_t::KIND_COMMAND_REJECTED &&
        static_cast<std::uint64_t>(e.command_sender) == client.sender() &&
        static_cast<std::uint64_t>(e.command_seq) >= sent.seq) {
      *why = hal::lcm::ToString(static_cast<core::RejectReason>(e.code));
      return true;
    }
  return false;
}

// Sends `cmd` until acknowledged; prints why not and returns false when it was not accepted.
bool SendOrExplain(const Context& c, OperatorClient& client, const core::OperatorCommand& cmd,
                   core::OperatorCommand* sent) {
  core::RejectReason reason = core::RejectReason::kNone;
  switch (client.SendAcknowledged(cmd, c.timeout_s, sent, &reason)) {
    case Ack::kAccepted: return true;
    case Ack::kNoAnswer: (void)NoAnswer(c, "acknowledgement"); return false;
    case Ack::kRejected: break;
  }
  std::string hint;
  if (reason == core::RejectReason::kBadMac) hint = " (is --key the robot's key?)";
  if (reason == core::RejectReason::kNoKey) hint = " (the robot has no key file: it accepts no command)";
  if (reason == core::RejectReason::kStale || reason == core::RejectReason::kFuture)
    hint = " (are this host's and the robot's clocks synchronised?)";
  std::fprintf(stderr, "strider-ctl %s: rejected by the robot: %s%s\n", c.cmd.c_str(), hal::lcm::ToString(reason),
               hint.c_str());
  return false;
}

// Waits until `done` holds for the newest telemetry, sending heartbeats when asked; false on timeout or damping.
bool WaitFor(const Context& c, OperatorClient& client, const core::OperatorCommand& sent, double limit_s,
             const std::function<bool(const strider_lcm::telemetry_t&)>& done, const char* what) {
  const std::int64_t t0 = MonotonicNowNs();
  while (Seconds(t0) < limit_s) {
    client.Spin(20);
    std::string why;
    if (RefusedByRobot(client.TakeEvents(), client, sent, &why)) {
      std::fprintf(stderr, "strider-ctl %s: refused by the robot: %s\n", c.cmd.c_str(), why.c_str());
      return false;
    }
    if (client.has_state() && Mine(client, client.state(), sent) && done(client.state())) return true;
  }
  std::fprintf(stderr, "strider-ctl %s: the robot did not %s within %g s (now: %s)\n", c.cmd.c_str(), what, limit_s,
               client.has_state() ? FormatStatus(client.state(), client.health()).c_str() : "no telemetry");
  return false;
}

std::optional<hal::lcm::Key> KeyFor(const Context& c, bool required) {
  if (!c.cli->given("--key")) {
    if (required)
      throw UsageError{"strider-ctl " + c.cmd + ": --key FILE is required (the robot's key; strider-ctl keygen FILE "
                                                 "makes one)"};
    return std::nullopt;
  }
  return hal::lcm::LoadKeyFile(c.cli->str("--key"));
}

bool IsMode(const strider_lcm::telemetry_t& s, std::int8_t m) { return s.mode == m; }

int Status(const Context& c) {
  const auto key = KeyFor(c, false);
  OperatorClient client(c.url, key ? &*key : nullptr);
  if (!client.WaitForState(c.timeout_s)) return NoAnswer(c, "telemetry");
  const std::int64_t t0 = MonotonicNowNs();
  while (Seconds(t0) < kStatusListenS) client.Spin(10);  // a few more samples: the link rate
  std::printf("%s\n", FormatStatus(client.state(), client.health()).c_str());
  return 0;
}

// stop, stand, estop: acknowledged, then the mode they lead to.
int Simple(const Context& c, OperatorCommandKind kind, std::int8_t target_mode, const char* what) {
  const auto key = KeyFor(c, true);
  OperatorClient client(c.url, &*key);
  if (!client.WaitForState(c.timeout_s)) return NoAnswer(c, "telemetry");
  core::OperatorCommand sent;
  if (!SendOrExplain(c, client, MakeCommand(kind), &sent)) return kExitFailed;
  if (!WaitFor(c, client, sent, c.timeout_s + kSettleS, [&](const auto& s) { return IsMode(s, target_mode); }, what))
    return kExitFailed;
  if (!c.quiet) std::printf("%s\n", FormatStatus(client.state(), client.health()).c_str());
  return 0;
}

// Stops a walk that this process started (Ctrl-C, a time limit), waiting for the acknowledgement.
void StopWalk(const Context& c, OperatorClient& client) {
  core::OperatorCommand sent;
  if (SendOrExplain(c, client, MakeCommand(OperatorCommandKind::kStop), &sent) && !c.quiet)
    std::fprintf(stderr, "strider-ctl %s: stop sent\n", c.cmd.c_str());
}

// goal and vel: the command, then heartbeats in the foreground until `finished` says so (1: failed, 0: done,
// -1: go on) or Ctrl-C.
int Walk(const Context& c, const core::OperatorCommand& cmd, double limit_s,
         const std::function<int(const strider_lcm::telemetry_t&, bool started, double elapsed)>& finished) {
  const auto key = KeyFor(c, true);
  OperatorClient client(c.url, &*key);
  if (!client.WaitForState(c.timeout_s)) return NoAnswer(c, "telemetry");
  core::OperatorCommand sent;
  if (!SendOrExplain(c, client, cmd, &sent)) return kExitFailed;
  const std::int64_t t0 = MonotonicNowNs();
  std::int64_t last_hb = t0, last_print = t0;
  bool started = false;
  while (true) {
    if (g_interrupted) {
      StopWalk(c, client);
      std::fprintf(stderr, "strider-ctl %s: interrupted\n", c.cmd.c_str());
      return kExitInterrupted;
    }
    if (Seconds(last_hb) >= kHeartbeatPeriodS) {
      client.Send(MakeCommand(OperatorCommandKind::kHeartbeat));
      last_hb = MonotonicNowNs();
    }
    client.Spin(10);
    std::string why;
    if (RefusedByRobot(client.TakeEvents(), client, sent, &why)) {
      std::fprintf(stderr, "strider-ctl %s: refused by the robot: %s\n", c.cmd.c_str(), why.c_str());
      return kExitFailed;
    }
    const LinkHealth h = client.health();
    if (h.age_s > c.timeout_s) {
      std::fprintf(stderr, "strider-ctl %s: telemetry lost for %.1f s (the robot stops on its own when the "
                   "heartbeats stop)\n", c.cmd.c_str(), h.age_s);
      return kExitFailed;
    }
    const strider_lcm::telemetry_t& s = client.state();
    started = started || Mine(client, s, sent);
    if (started && s.mode == strider_lcm::telemetry_t::MODE_DAMPING) {
      std::fprintf(stderr, "strider-ctl %s: the robot went to damping (faults: %s)\n", c.cmd.c_str(),
                   FaultNames(s.fault_mask).c_str());
      return kExitFailed;
    }
    const double elapsed = Seconds(t0);
    const int r = finished(s, started, elapsed);
    if (r >= 0) {
      if (!c.quiet) std::printf("%s\n", FormatStatus(s, h).c_str());
      return r;
    }
    if (elapsed > limit_s) {
      std::fprintf(stderr, "strider-ctl %s: not done after %g s: stopping\n", c.cmd.c_str(), limit_s);
      StopWalk(c, client);
      return kExitFailed;
    }
    if (!c.quiet && Seconds(last_print) >= 0.5) {
      std::printf("%s\n", FormatStatus(s, h).c_str());
      std::fflush(stdout);
      last_print = MonotonicNowNs();
    }
  }
}

int Goal(const Context& c) {
  if (c.args.size() != 3) throw UsageError{"strider-ctl goal: needs X Y YAW (see --help)"};
  const hal::OperatorLimits l;
  const double x = ParseArg("goal", "X", c.args[0], -l.goal_range_m, l.goal_range_m, "m");
  const double y = ParseArg("goal", "Y", c.args[1], -l.goal_range_m, l.goal_range_m, "m");
  const double yaw = ParseArg("goal", "YAW", c.args[2], -M_PI, M_PI, "rad");
  const double limit = c.cli->num("--goal-timeout");
  return Walk(c, MakeCommand(OperatorCommandKind::kWalkToGoal, x, y, yaw), limit,
              [&](const strider_lcm::telemetry_t& s, bool started, double) {
                if (!started) return -1;
                if (s.goal_reached && s.mode == strider_lcm::telemetry_t::MODE_STAND) return 0;
                if (!s.goal_active && !s.goal_reached && s.mode == strider_lcm::telemetry_t::MODE_STAND) {
                  std::fprintf(stderr, "strider-ctl goal: the robot stopped before the goal (distance %.3f m)\n",
                               s.goal_distance);
                  return kExitFailed;
                }
                return -1;
              });
}

int Vel(const Context& c) {
  if (c.args.size() != 3) throw UsageError{"strider-ctl vel: needs VX VY WZ (see --help)"};
  const hal::OperatorLimits l;
  const double vx = ParseArg("vel", "VX", c.args[0], -l.max_vx_mps, l.max_vx_mps, "m/s");
  const double vy = ParseArg("vel", "VY", c.args[1], -l.max_vy_mps, l.max_vy_mps, "m/s");
  const double wz = ParseArg("vel", "WZ", c.args[2], -l.max_wz_radps, l.max_wz_radps, "rad/s");
  const double duration = c.cli->num("--duration");
  const double limit = duration > 0 ? duration : 1e9;
  const int r = Walk(c, MakeCommand(OperatorCommandKind::kVelocity, vx, vy, wz), limit + 1.0,
                     [&](const strider_lcm::telemetry_t&, bool, double elapsed) { return elapsed >= limit ? 0 : -1; });
  if (r != 0) return r == kExitInterrupted ? 0 : r;  // Ctrl-C is how a velocity walk normally ends
  Context stop = c;
  stop.cmd = "vel";
  return Simple(stop, OperatorCommandKind::kStop, strider_lcm::telemetry_t::MODE_STAND, "stand after the stop");
}

// Terminal in non-canonical mode while watching, so 'q' arrives without Enter; restored on exit.
class RawTerminal {
 public:
  RawTerminal() {
    if (::isatty(STDIN_FILENO) == 0 || ::tcgetattr(STDIN_FILENO, &saved_) != 0) return;
    termios raw = saved_;
    raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);
    active_ = ::tcsetattr(STDIN_FILENO, TCSANOW, &raw) == 0;
  }
  ~RawTerminal() {
    if (active_) ::tcsetattr(STDIN_FILENO, TCSANOW, &saved_);
  }
  bool QuitPressed() const {
    if (!active_) return false;
    pollfd p{STDIN_FILENO, POLLIN, 0};
    char ch = 0;
    return ::poll(&p, 1, 0) > 0 && ::read(STDIN_FILENO, &ch, 1) == 1 && (ch == 'q' || ch == 'Q');
  }

 private:
  termios saved_{};
  bool active_ = false;
};

int Watch(const Context& c) {
  const bool heartbeat = c.cli->on("--heartbeat");
  const auto key = KeyFor(c, heartbeat);
  OperatorClient client(c.url, key ? &*key : nullptr);
  if (!client.WaitForState(c.timeout_s)) return NoAnswer(c, "telemetry");
  const bool tty = ::isatty(STDOUT_FILENO) != 0;
  const RawTerminal term;
  std::deque<std::string> events;
  std::int64_t last_draw = 0, last_hb = 0;
  while (!g_interrupted && !term.QuitPressed()) {
    if (heartbeat && Seconds(last_hb) >= kHeartbeatPeriodS) {
      client.Send(MakeCommand(OperatorCommandKind::kHeartbeat));
      last_hb = MonotonicNowNs();
    }
    client.Spin(20);
    for (const auto& e : client.TakeEvents()) {
      events.push_back(FormatEvent(e));
      if (!tty) std::printf("event %s\n", events.back().c_str());
      if (events.size() > 8) events.pop_front();
    }
    const double period = tty ? 0.2 : 1.0;
    if (Seconds(last_draw) < period) continue;
    last_draw = MonotonicNowNs();
    if (tty)
      std::printf("\x1b[H\x1b[2J%s", RenderWatch(&client.state(), client.health(), events, c.url).c_str());
    else
      std::printf("%s\n", FormatStatus(client.state(), client.health()).c_str());
    std::fflush(stdout);
  }
  return 0;
}

int Record(const Context& c) {
  if (c.args.size() != 1) throw UsageError{"strider-ctl record: needs FILE"};
  ::lcm::LogFile log(c.args[0], "w");
  if (!log.good()) throw UsageError{"strider-ctl record: cannot create '" + c.args[0] + "'"};
  OperatorClient client(c.url, nullptr);
  struct Writer {
    ::lcm::LogFile* log;
    std::uint64_t n = 0, errors = 0;
    void On(const ::lcm::ReceiveBuffer* rb, const std::string& channel) {
      ::lcm::LogEvent ev{};
      ev.timestamp = rb->recv_utime;
      ev.channel = channel;
      ev.datalen = static_cast<std::int32_t>(rb->data_size);
      ev.data = rb->data;
      if (log->writeEvent(&ev) == 0) ++n; else ++errors;
    }
  } writer{&log};
  client.handle().subscribe(c.cli->str("--channels"), &Writer::On, &writer);
  const double duration = c.cli->num("--duration");
  const std::int64_t t0 = MonotonicNowNs();
  while (writer.n == 0 && Seconds(t0) < c.timeout_s && !g_interrupted) client.Spin(20);
  if (writer.n == 0) return NoAnswer(c, "message");
  const std::int64_t t1 = MonotonicNowNs();
  while (!g_interrupted && (duration <= 0 || Seconds(t1) < duration)) client.Spin(20);
  std::printf("strider-ctl record: %llu messages to %s%s\n", static_cast<unsigned long long>(writer.n),
              c.args[0].c_str(), writer.errors > 0 ? " (some writes failed)" : "");
  return writer.errors > 0 ? kExitFailed : 0;
}

int Replay(const Context& c) {
  if (c.args.size() != 1) throw UsageError{"strider-ctl replay: needs FILE"};
  ::lcm::LogFile log(c.args[0], "r");
  if (!log.good()) throw UsageError{"strider-ctl replay: cannot read '" + c.args[0] + "' as an LCM log"};
  ::lcm::LCM lcm(c.url);
  if (!lcm.good()) throw core::ConfigError("--lcm-url '" + c.url + "': LCM cannot open it");
  const double speed = c.cli->num("--speed");
  const std::regex channels(c.cli->str("--channels"));
  std::int64_t first_us = -1;
  const auto start = std::chrono::steady_clock::now();
  std::uint64_t n = 0;
  while (const ::lcm::LogEvent* e = log.readNextEvent()) {
    if (g_interrupted) break;
    if (!std::regex_match(e->channel, channels)) continue;
    if (first_us < 0) first_us = e->timestamp;
    const auto due = start + std::chrono::microseconds(static_cast<std::int64_t>(
                                 static_cast<double>(e->timestamp - first_us) / speed));
    std::this_thread::sleep_until(due);
    lcm.publish(e->channel, e->data, static_cast<unsigned>(e->datalen));
    ++n;
  }
  std::printf("strider-ctl replay: %llu messages from %s\n", static_cast<unsigned long long>(n), c.args[0].c_str());
  return 0;
}

int Keygen(const Context& c) {
  if (c.args.size() != 1) throw UsageError{"strider-ctl keygen: needs FILE"};
  hal::lcm::CreateKeyFile(c.args[0]);
  std::printf("strider-ctl keygen: wrote a new %zu-byte key to %s (mode 0600); install the same file on the robot\n",
              hal::lcm::kKeyBytes, c.args[0].c_str());
  return 0;
}

int Main(int argc, char** argv) {
  firmware::Cli cli("strider-ctl", kSummary);
  cli.AddString("--lcm-url", "URL", "LCM provider (the robot's --lcm-url)", hal::lcm::kDefaultUrl);
  cli.AddString("--key", "FILE", "the robot's key file (mode 0600, 32 bytes); needed for every command");
  cli.AddDouble("--timeout", 0.1, 60.0, "wait this long for an answer (telemetry, acknowledgement) [s]", 2.0);
  cli.AddDouble("--goal-timeout", 1.0, 3600.0, "goal: stop the robot if it has not arrived after this long [s]",
                120.0);
  cli.AddDouble("--duration", 0.0, 86400.0, "vel, record: run this long [s] (0: until Ctrl-C)", 0.0);
  cli.AddDouble("--speed", 0.01, 100.0, "replay: speed factor", 1.0);
  cli.AddString("--channels", "REGEX", "record, replay: only the channels matching this regular expression", ".*");
  cli.AddSwitch("--heartbeat", "watch: send heartbeats (keeps a walk alive; needs --key)");
  cli.AddSwitch("--quiet", "print only errors and the final status line");

  // strider-ctl COMMAND [ARGS...] [--options]: positionals up to the first option.
  Context c;
  int first_flag = 1;
  if (argc >= 2 && std::string(argv[1]).rfind("--", 0) != 0) {
    c.cmd = argv[1];
    first_flag = 2;
    while (first_flag < argc && std::string(argv[first_flag]).rfind("--", 0) != 0) c.args.push_back(argv[first_flag++]);
  }
  std::vector<char*> flags{argv[0]};
  for (int i = first_flag; i < argc; ++i) flags.push_back(argv[i]);
  const std::string version = firmware::VersionText("strider-ctl");
  if (!cli.Parse(static_cast<int>(flags.size()), flags.data(), version)) return 0;
  if (c.cmd.empty()) throw UsageError{"strider-ctl: needs a COMMAND (see --help)"};
  c.cli = &cli;
  c.url = cli.str("--lcm-url");
  c.timeout_s = cli.num("--timeout");
  c.quiet = cli.on("--quiet");
  try {
    (void)std::regex(cli.str("--channels"));
  } catch (const std::regex_error& e) {
    throw UsageError{"strider-ctl: --channels '" + cli.str("--channels") + "' is not a regular expression (" +
                     e.what() + ")"};
  }
  const auto none = [&]() {
    if (!c.args.empty()) throw UsageError{"strider-ctl " + c.cmd + ": takes no arguments (got '" + c.args[0] + "')"};
  };
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
  if (c.cmd == "status") return none(), Status(c);
  if (c.cmd == "watch") return none(), Watch(c);
  if (c.cmd == "goal") return Goal(c);
  if (c.cmd == "vel") return Vel(c);
  if (c.cmd == "stop")
    return none(), Simple(c, OperatorCommandKind::kStop, strider_lcm::telemetry_t::MODE_STAND, "stand after the stop");
  if (c.cmd == "stand") return none(), Simple(c, OperatorCommandKind::kStand, strider_lcm::telemetry_t::MODE_STAND, "stand");
  if (c.cmd == "estop")
    return none(), Simple(c, OperatorCommandKind::kEstop, strider_lcm::telemetry_t::MODE_DAMPING, "go to damping");
  if (c.cmd == "record") return Record(c);
  if (c.cmd == "replay") return Replay(c);
  if (c.cmd == "keygen") return Keygen(c);
  throw UsageError{"strider-ctl: unknown command '" + c.cmd +
                   "' (status, watch, goal, vel, stop, stand, estop, record, replay, keygen; see --help)"};
}

}  // namespace
}  // namespace strider::tools::ctl

int main(int argc, char** argv) {
  return strider::firmware::RunMain("strider-ctl", &strider::tools::ctl::Main, argc, argv);
}
