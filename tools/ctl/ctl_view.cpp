// SPDX-License-Identifier: MIT
// Text formatting of telemetry and events for strider-ctl status / watch.
#include "tools/ctl/ctl_view.hpp"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <sstream>

#include "control/core/fault.hpp"
#include "control/core/messages/operator.hpp"
#include "hal/lcm/protocol.hpp"

namespace strider::tools::ctl {
namespace {

// printf into a std::string (bounded; the format is checked at every call).
__attribute__((format(printf, 1, 2))) std::string F(const char* fmt, ...) {
  char buf[256];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  return buf;
}

std::string Rejected(const std::int64_t* counts) {
  std::string out;
  for (int i = 1; i < strider_lcm::telemetry_t::NUM_REJECT_REASONS; ++i)
    if (counts[i] != 0)
      out += F(" %s=%lld", hal::lcm::ToString(static_cast<core::RejectReason>(i)), static_cast<long long>(counts[i]));
  return out.empty() ? " none" : out;
}

}  // namespace

std::string FaultNames(std::int64_t fault_mask) {
  std::string out;
  const auto mask = static_cast<std::uint64_t>(fault_mask);
  for (unsigned i = 1; i < 64; ++i) {
    if (((mask >> i) & 1U) == 0) continue;
    if (!out.empty()) out += ',';
    out += i < static_cast<unsigned>(core::FaultId::kCount) ? core::ToString(static_cast<core::FaultId>(i))
                                                             : F("fault%u", i);
  }
  return out.empty() ? "none" : out;
}

std::string ModeName(std::int8_t mode) {
  return mode >= 0 && mode <= static_cast<std::int8_t>(core::OperatorMode::kStopping)
             ? hal::lcm::ToString(static_cast<core::OperatorMode>(mode))
             : "?";
}

std::string FormatStatus(const strider_lcm::telemetry_t& s, const LinkHealth& h) {
  std::string line = F("mode=%s t=%.2fs pos=(%.3f,%.3f,%.3f) yaw=%.3f", ModeName(s.mode).c_str(), s.t, s.position[0],
                       s.position[1], s.position[2], s.rpy[2]);
  if (s.goal_active || s.goal_reached)
    line += F(" goal=(%.2f,%.2f,%.2f) dist=%.3fm%s", s.goal[0], s.goal[1], s.goal[2], s.goal_distance,
              s.goal_reached ? " reached" : "");
  else
    line += " goal=-";
  line += " faults=" + FaultNames(s.fault_mask);
  line += s.heartbeat_age < 0 ? std::string(" hb=-") : F(" hb=%.2fs", s.heartbeat_age);
  line += F(" link=%.0fHz key=%s rejected:", h.rate_hz, s.key_loaded ? "yes" : "NO") + Rejected(s.commands_rejected);
  // Obstacles last, with their own reject counts (after the commands' so that a reason names one list).
  line += F(" obstacles=%d/%s", s.obstacles,
            s.obstacle_freshness == strider_lcm::telemetry_t::OBSTACLES_STALE   ? "stale"
            : s.obstacle_freshness == strider_lcm::telemetry_t::OBSTACLES_FRESH ? "fresh"
                                                                                : "-");
  line += F(" accepted=%lld obstacles_rejected:", static_cast<long long>(s.obstacles_accepted)) +
          Rejected(s.obstacles_rejected);
  return line;
}

std::string EventText(const strider_lcm::event_t& e) {
  using E = strider_lcm::event_t;
  const auto reason = [&] {
    return e.code > 0 && e.code < static_cast<int>(core::RejectReason::kCount)
               ? hal::lcm::ToString(static_cast<core::RejectReason>(e.code))
               : "?";
  };
  const auto kind = [](std::int32_t k) {
    return k >= 0 && k < core::kNumOperatorCommandKinds ? hal::lcm::ToString(static_cast<core::OperatorCommandKind>(k))
                                                        : "?";
  };
  switch (e.kind) {
    case E::KIND_MODE_CHANGE:
      return "mode " + ModeName(static_cast<std::int8_t>(std::isfinite(e.value) && std::fabs(e.value) < 128 ? e.value : -1)) +
             " -> " + ModeName(static_cast<std::int8_t>(e.code >= -128 && e.code < 128 ? e.code : -1));
    case E::KIND_FAULT:
      return "fault " + (e.code > 0 && e.code < static_cast<int>(core::FaultId::kCount)
                             ? std::string(core::ToString(static_cast<core::FaultId>(e.code)))
                             : F("%d", e.code)) + F(" (value %g)", e.value);
    case E::KIND_COMMAND_ACCEPTED: return std::string("command accepted by the link: ") + kind(e.code);
    case E::KIND_COMMAND_APPLIED: return std::string("command applied: ") + kind(e.code);
    case E::KIND_COMMAND_REJECTED: return std::string("command rejected: ") + reason();
    case E::KIND_HEARTBEAT_LOST: return F("heartbeat lost (%.2f s): stopping", e.value);
    case E::KIND_OBSTACLES_STALE: return F("obstacle data stale (%.2f s old)", e.value);
    case E::KIND_GOAL_REACHED: return F("goal reached (%.3f m)", e.value);
    case E::KIND_OBSTACLES_REJECTED: return std::string("obstacles rejected: ") + reason();
    default: return F("event kind %d code %d", e.kind, e.code);
  }
}

std::string FormatEvent(const strider_lcm::event_t& e) {
  return F("[%9.3f] ", e.t) + EventText(e) +
         (e.command_seq != 0 ? F(" (seq %lld)", static_cast<long long>(e.command_seq)) : std::string());
}

std::string RenderWatch(const strider_lcm::telemetry_t* s, const LinkHealth& h, const std::deque<std::string>& events,
                        const std::string& url) {
  std::ostringstream o;
  o << "strider-ctl watch  " << url.substr(0, 50) << "   (q or Ctrl-C quits)\n\n";
  if (s == nullptr) {
    o << "  waiting for telemetry on " << hal::lcm::kStateChannel << " ...\n";
  } else {
    o << F("  mode     %-9s  t %10.3f s  cycle %lld\n", ModeName(s->mode).c_str(), s->t,
           static_cast<long long>(s->cycle));
    o << F("  base     x %7.3f  y %7.3f  z %6.3f m   roll %6.3f pitch %6.3f yaw %6.3f rad\n", s->position[0],
           s->position[1], s->position[2], s->rpy[0], s->rpy[1], s->rpy[2]);
    o << F("  velocity vx %6.3f vy %6.3f vz %6.3f m/s  wz %6.3f rad/s\n", s->velocity[0], s->velocity[1],
           s->velocity[2], s->angular_velocity[2]);
    if (s->goal_active || s->goal_reached)
      o << F("  goal     x %7.3f  y %7.3f  yaw %6.3f   distance %6.3f m  yaw error %6.3f rad%s\n", s->goal[0],
             s->goal[1], s->goal[2], s->goal_distance, s->goal_yaw_error, s->goal_reached ? "  REACHED" : "");
    else
      o << "  goal     -\n";
    o << F("  command  v (%5.2f, %5.2f, %5.2f)   last: %s seq %lld\n", s->cmd_velocity[0], s->cmd_velocity[1],
           s->cmd_velocity[2],
           hal::lcm::ToString(static_cast<core::OperatorCommandKind>(
               s->last_command_kind >= 0 && s->last_command_kind < core::kNumOperatorCommandKinds ? s->last_command_kind
                                                                                                  : 0)),
           static_cast<long long>(s->last_command_seq));
    o << F("  contacts stance L %d R %d   steps left %d   plan %d\n", s->stance[0] ? 1 : 0, s->stance[1] ? 1 : 0,
           s->steps_remaining, s->plan_seq);
    o << "  faults   " << FaultNames(s->fault_mask).substr(0, 68) << "\n";
    o << F("  timing   tick %7.1f us   wbc %7.1f us   overruns %lld\n", s->tick_us, s->wbc_us,
           static_cast<long long>(s->overruns));
    o << F("  mpc      seq %lld  age %6.3f s  solve %6.2f ms  iter %d  failures %lld\n",
           static_cast<long long>(s->mpc_seq), s->mpc_age, s->mpc_solve_ms, s->mpc_iterations,
           static_cast<long long>(s->mpc_failures));
    o << F("  planner  %s  %7.1f us  clearance %6.3f m  %s\n", s->planner_ran ? "ran " : "idle", s->planner_us,
           s->planner_clearance, s->planner_safe ? "safe" : "UNSAFE");
    o << F("  obstacles %d  age %6.3f s  %s\n", s->obstacles, s->obstacle_age,
           s->obstacle_freshness == strider_lcm::telemetry_t::OBSTACLES_STALE   ? "STALE"
           : s->obstacle_freshness == strider_lcm::telemetry_t::OBSTACLES_FRESH ? "fresh"
                                                                                : "none yet");
    o << F("  link     key %s  heartbeat %s  accepted %lld  heartbeats %lld\n", s->key_loaded ? "loaded" : "MISSING",
           s->heartbeat_age < 0 ? "-" : F("%.2f s ago", s->heartbeat_age).c_str(),
           static_cast<long long>(s->commands_accepted), static_cast<long long>(s->heartbeats));
    o << "           rejected commands:" << Rejected(s->commands_rejected).substr(0, 60) << "\n";
    o << "           rejected obstacles:" << Rejected(s->obstacles_rejected).substr(0, 59) << "\n";
    o << F("           drops: telemetry %lld events %lld\n", static_cast<long long>(s->telemetry_drops),
           static_cast<long long>(s->event_drops));
  }
  o << F("  here     %.0f Hz  last %.3f s ago  latency %.1f ms  lost %llu  robot restarts %llu\n", h.rate_hz,
         h.age_s, h.latency_ms, static_cast<unsigned long long>(h.lost), static_cast<unsigned long long>(h.restarts));
  if (h.age_s > 0.5) o << "  ** LINK LOST: no telemetry for " << F("%.1f", h.age_s) << " s **\n";
  o << "\n  events\n";
  for (const std::string& e : events) o << "  " << e.substr(0, 76) << "\n";
  return o.str();
}

}  // namespace strider::tools::ctl
