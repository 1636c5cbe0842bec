// SPDX-License-Identifier: MIT
// The comms thread: LCM receive -> verify -> mailbox; mailbox -> telemetry_t / event_t -> LCM; the LCM log.
#include "hal/lcm/lcm_comms.hpp"

#include <pthread.h>
#include <sodium.h>

#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <optional>

#include "control/core/status.hpp"
#include "strider_lcm/event_t.hpp"
#include "strider_lcm/telemetry_t.hpp"

namespace strider::hal::lcm {
namespace {

using core::RejectReason;

MessageVerifier MakeVerifier(const CommsConfig& cfg) {
  std::optional<Key> key;
  if (!cfg.key_file.empty()) key = LoadKeyFile(cfg.key_file);
  return MessageVerifier(key ? &*key : nullptr, cfg.limits, RealtimeNowUs());
}

std::uint64_t RandomId() {
  if (sodium_init() < 0) throw core::ConfigError("libsodium could not initialise (no entropy source)");
  std::uint64_t id = 0;
  while (id == 0) randombytes_buf(&id, sizeof id);
  return id;
}

std::size_t Idx(RejectReason r) { return static_cast<std::size_t>(r); }

void Copy3(const core::Vec3& v, double* out) {
  for (int k = 0; k < 3; ++k) out[k] = v(k);
}

// Sender and sequence at their fixed offsets of a command_t / obstacles_t (after the 8-byte fingerprint and the
// 8-byte utime; big-endian), for reject events; unauthenticated when the MAC did not verify.
std::int64_t GetI64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | p[i];
  return static_cast<std::int64_t>(v);
}

}  // namespace

std::uint64_t LinkStats::rejected_total() const noexcept {
  std::uint64_t n = 0;
  for (std::size_t i = 1; i < commands_rejected.size(); ++i) n += commands_rejected[i] + obstacles_rejected[i];
  return n;
}

LcmComms::LcmComms(const CommsConfig& config, LinkMailbox& link, LcmObstacleSource* obstacles, ::lcm::LCM* shared)
    : cfg_(config), link_(link), obstacles_(obstacles), verifier_(MakeVerifier(config)), boot_id_(RandomId()) {
  if (!(cfg_.spin_timeout_ms >= 0 && cfg_.spin_timeout_ms <= 100))
    throw core::ConfigError("comms spin timeout " + std::to_string(cfg_.spin_timeout_ms) + " ms is out of range [0, 100]");
  if (shared != nullptr) {
    lcm_ = shared;
  } else {
    own_ = std::make_unique<::lcm::LCM>(cfg_.url);
    if (!own_->good())
      throw core::ConfigError("--lcm-url '" + cfg_.url +
                              "': LCM cannot open it (udpm://ADDR:PORT?ttl=N, memq://; a multicast route is needed, "
                              "e.g. ip route add 239.0.0.0/8 dev lo)");
    lcm_ = own_.get();
  }
  if (!cfg_.log_file.empty()) {
    log_ = std::make_unique<::lcm::LogFile>(cfg_.log_file, "w");
    if (!log_->good()) throw core::ConfigError("--lcm-log '" + cfg_.log_file + "': cannot create it");
  }
  command_sub_ = lcm_->subscribe(kCommandChannel, &LcmComms::OnCommand, this);
  obstacle_sub_ = lcm_->subscribe(kObstacleChannel, &LcmComms::OnObstacles, this);
  start_mono_ns_ = MonotonicNowNs();
  reject_budget_ = cfg_.reject_events_per_s;
  reject_budget_ns_ = start_mono_ns_;
}

LcmComms::~LcmComms() {
  Stop();
  // A shared handle outlives this object: its handlers must not.
  lcm_->unsubscribe(command_sub_);
  lcm_->unsubscribe(obstacle_sub_);
}

void LcmComms::Start() {
  stop_.store(false);
  thread_ = std::thread([this] {
    while (!stop_.load(std::memory_order_relaxed)) SpinOnce(cfg_.spin_timeout_ms);
  });
  pthread_setname_np(thread_.native_handle(), "strider-comms");
}

void LcmComms::Stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

double LcmComms::LinkTime() const noexcept { return static_cast<double>(MonotonicNowNs() - start_mono_ns_) * 1e-9; }

void LcmComms::SpinOnce(int timeout_ms) {
  // Incoming: the first message may take up to timeout_ms; whatever else is already queued is handled at once.
  if (lcm_->handleTimeout(timeout_ms) > 0)
    for (int i = 0; i < 64 && lcm_->handleTimeout(0) > 0; ++i) {
    }
  core::StateTelemetry s;
  while (link_.PopTelemetry(&s)) PublishTelemetry(s);
  core::OperatorEvent e;
  while (link_.PopEvent(&e)) {
    // The RT loop's refusals (its mode machine, the controller's verdict) count with the link's own rejects.
    if (e.kind == core::OperatorEventKind::kCommandRejected && e.code > 0 &&
        e.code < static_cast<std::int32_t>(core::RejectReason::kCount))
      commands_rejected_[static_cast<std::size_t>(e.code)].fetch_add(1, std::memory_order_relaxed);
    PublishEvent(e);
  }
}

void LcmComms::OnCommand(const ::lcm::ReceiveBuffer* rb, const std::string& channel) {
  const auto* data = static_cast<const std::uint8_t*>(rb->data);
  const std::size_t n = rb->data_size;
  Log(channel, data, static_cast<int>(n));
  core::OperatorCommand cmd;
  const RejectReason r = verifier_.VerifyCommand(channel, data, n, RealtimeNowUs(), &cmd);
  if (r != RejectReason::kNone) return Reject(true, r, data, n);
  cmd.accepted_mono_ns = MonotonicNowNs();
  if (cmd.kind == core::OperatorCommandKind::kHeartbeat) {
    heartbeats_.fetch_add(1, std::memory_order_relaxed);
    link_.NoteHeartbeat();
    return;
  }
  if (cmd.kind == core::OperatorCommandKind::kEstop) {
    link_.PushEstop(cmd);  // past the ring: a full ring cannot hold it back
  } else if (!link_.PushCommand(cmd)) {
    commands_rejected_[Idx(RejectReason::kQueueFull)].fetch_add(1, std::memory_order_relaxed);
    core::OperatorEvent e;
    e.kind = core::OperatorEventKind::kCommandRejected;
    e.code = static_cast<std::int32_t>(RejectReason::kQueueFull);
    e.value = static_cast<double>(cmd.kind);
    e.t_s = LinkTime();
    e.command_sender = cmd.sender;
    e.command_seq = cmd.seq;
    PublishEvent(e);
    return;
  }
  link_.NoteHeartbeat();  // an accepted command proves the link as well as a heartbeat
  Accepted(cmd);
}

void LcmComms::Accepted(const core::OperatorCommand& cmd) {
  commands_accepted_.fetch_add(1, std::memory_order_relaxed);
  core::OperatorEvent e;
  e.kind = core::OperatorEventKind::kCommandAccepted;
  e.code = static_cast<std::int32_t>(cmd.kind);
  e.t_s = LinkTime();
  e.command_sender = cmd.sender;
  e.command_seq = cmd.seq;
  PublishEvent(e);
}

void LcmComms::OnObstacles(const ::lcm::ReceiveBuffer* rb, const std::string& channel) {
  const auto* data = static_cast<const std::uint8_t*>(rb->data);
  const std::size_t n = rb->data_size;
  Log(channel, data, static_cast<int>(n));
  ObstacleMessage msg;
  const std::int64_t now_us = RealtimeNowUs();
  const RejectReason r = verifier_.VerifyObstacles(channel, data, n, now_us, &msg);
  if (r != RejectReason::kNone) return Reject(false, r, data, n);
  obstacles_accepted_.fetch_add(1, std::memory_order_relaxed);
  if (obstacles_ == nullptr) return;
  ObstacleArrival a;
  a.set = msg.set;
  a.arrival_mono_ns = MonotonicNowNs();
  a.age_at_arrival_s = static_cast<double>(now_us - msg.stamp_us) * 1e-6;
  a.seq = msg.seq;
  obstacles_->Deliver(a);
}

void LcmComms::Reject(bool command, RejectReason reason, const std::uint8_t* data, std::size_t n) {
  (command ? commands_rejected_ : obstacles_rejected_)[Idx(reason)].fetch_add(1, std::memory_order_relaxed);
  // Reject events are rate-limited (a flood of garbage must not become a flood of events); the counters above
  // and in telemetry are complete.
  const std::int64_t now = MonotonicNowNs();
  reject_budget_ = std::min(cfg_.reject_events_per_s,
                            reject_budget_ + static_cast<double>(now - reject_budget_ns_) * 1e-9 * cfg_.reject_events_per_s);
  reject_budget_ns_ = now;
  if (reject_budget_ < 1.0) return;
  reject_budget_ -= 1.0;
  core::OperatorEvent e;
  e.kind = command ? core::OperatorEventKind::kCommandRejected : core::OperatorEventKind::kObstaclesRejected;
  e.code = static_cast<std::int32_t>(reason);
  e.t_s = LinkTime();
  if (n >= 32) {  // fingerprint, utime, sender_id, seq
    e.command_sender = static_cast<std::uint64_t>(GetI64(data + 16));
    e.command_seq = static_cast<std::uint64_t>(GetI64(data + 24));
  }
  PublishEvent(e);
}

void LcmComms::Publish(const char* channel, const void* data, int n) {
  lcm_->publish(channel, data, static_cast<unsigned>(n));
  Log(channel, data, n);
}

template <typename Msg>
void LcmComms::EncodeAndPublish(const char* channel, const Msg& m, std::atomic<std::uint64_t>* published) {
  std::uint8_t buf[2048];  // telemetry_t is about 1 kB, event_t 81 bytes; both fixed-size
  const int n = m.encode(buf, 0, static_cast<int>(sizeof buf));
  if (n <= 0) return;
  Publish(channel, buf, n);
  published->fetch_add(1, std::memory_order_relaxed);
}

void LcmComms::PublishTelemetry(const core::StateTelemetry& s) {
  strider_lcm::telemetry_t m{};
  m.utime = RealtimeNowUs();
  m.boot_id = static_cast<std::int64_t>(boot_id_);
  m.seq = ++telemetry_seq_;
  m.t = s.t_s;
  m.cycle = static_cast<std::int64_t>(s.cycle);
  m.mode = static_cast<std::int8_t>(s.mode);
  Copy3(s.p_WB, m.position);
  Copy3(s.rpy_WB, m.rpy);
  Copy3(s.v_WB, m.velocity);
  Copy3(s.w_B, m.angular_velocity);
  m.goal_active = s.goal_active;
  m.goal[0] = s.goal_x_m;
  m.goal[1] = s.goal_y_m;
  m.goal[2] = s.goal_yaw_rad;
  m.goal_distance = s.goal_distance_m;
  m.goal_yaw_error = s.goal_yaw_error_rad;
  m.goal_reached = s.goal_reached;
  m.cmd_velocity[0] = s.cmd_vx_mps;
  m.cmd_velocity[1] = s.cmd_vy_mps;
  m.cmd_velocity[2] = s.cmd_wz_radps;
  for (int f = 0; f < 2; ++f) m.stance[f] = s.stance[static_cast<std::size_t>(f)];
  m.plan_seq = static_cast<std::int32_t>(s.plan_seq);
  m.steps_remaining = s.steps_remaining;
  m.footsteps = static_cast<std::int8_t>(std::clamp(s.footsteps, 0, core::kTelemetryFootsteps));
  for (int i = 0; i < m.footsteps; ++i) {
    const core::TelemetryFootstep& f = s.footstep[static_cast<std::size_t>(i)];
    m.footstep[i].foot = static_cast<std::int8_t>(f.foot);
    m.footstep[i].position[0] = f.x_m;
    m.footstep[i].position[1] = f.y_m;
    m.footstep[i].yaw = f.yaw_rad;
    m.footstep[i].t_touchdown = f.t_touchdown_s;
  }
  m.mpc_seq = static_cast<std::int64_t>(s.mpc_seq);
  m.mpc_age = s.mpc_age_s;
  m.mpc_solve_ms = s.mpc_solve_ms;
  m.mpc_iterations = s.mpc_iterations;
  m.mpc_status = static_cast<std::int8_t>(s.mpc_status);
  m.mpc_failures = static_cast<std::int64_t>(s.mpc_failures);
  m.planner_ran = s.planner_ran;
  m.planner_status = static_cast<std::int8_t>(s.planner_status);
  m.planner_us = s.planner_us;
  m.planner_clearance = s.planner_clearance_m;
  m.planner_safe = s.planner_safe;
  m.tick_us = s.tick_us;
  m.wbc_us = s.wbc_us;
  m.overruns = static_cast<std::int64_t>(s.overruns);
  m.fault_mask = static_cast<std::int64_t>(s.fault_mask);
  m.first_fault = static_cast<std::int8_t>(s.first_fault);
  m.first_fault_cycle = static_cast<std::int64_t>(s.first_fault_cycle);
  m.heartbeat_age = s.heartbeat_age_s;
  m.last_command_sender = static_cast<std::int64_t>(s.last_command_sender);
  m.last_command_seq = static_cast<std::int64_t>(s.last_command_seq);
  m.last_command_kind = static_cast<std::int8_t>(s.last_command_kind);
  m.obstacles = static_cast<std::int8_t>(s.obstacles);
  m.obstacle_age = s.obstacle_age_s;
  m.obstacle_freshness = static_cast<std::int8_t>(s.obstacle_freshness);
  const LinkStats st = stats();
  m.key_loaded = verifier_.has_key();
  m.commands_accepted = static_cast<std::int64_t>(st.commands_accepted);
  m.obstacles_accepted = static_cast<std::int64_t>(st.obstacles_accepted);
  for (std::size_t i = 0; i < st.commands_rejected.size(); ++i) {
    m.commands_rejected[i] = static_cast<std::int64_t>(st.commands_rejected[i]);
    m.obstacles_rejected[i] = static_cast<std::int64_t>(st.obstacles_rejected[i]);
  }
  m.heartbeats = static_cast<std::int64_t>(st.heartbeats);
  m.telemetry_drops = static_cast<std::int64_t>(st.telemetry_drops);
  m.event_drops = static_cast<std::int64_t>(st.event_drops);
  EncodeAndPublish(kStateChannel, m, &telemetry_published_);
}

void LcmComms::PublishEvent(const core::OperatorEvent& e) {
  strider_lcm::event_t m{};
  m.utime = RealtimeNowUs();
  m.boot_id = static_cast<std::int64_t>(boot_id_);
  m.seq = ++event_seq_;
  m.kind = static_cast<std::int8_t>(e.kind);
  m.code = e.code;
  m.value = e.value;
  m.t = e.t_s;
  m.cycle = static_cast<std::int64_t>(e.cycle);
  m.command_sender = static_cast<std::int64_t>(e.command_sender);
  m.command_seq = static_cast<std::int64_t>(e.command_seq);
  EncodeAndPublish(kEventChannel, m, &events_published_);
}

void LcmComms::Log(const std::string& channel, const void* data, int n) {
  if (!log_) return;
  ::lcm::LogEvent ev{};
  ev.timestamp = RealtimeNowUs();
  ev.channel = channel;
  ev.datalen = n;
  ev.data = const_cast<void*>(data);  // LogFile::writeEvent only reads it
  if (log_->writeEvent(&ev) != 0) log_errors_.fetch_add(1, std::memory_order_relaxed);
}

LinkStats LcmComms::stats() const noexcept {
  LinkStats s;
  s.commands_accepted = commands_accepted_.load(std::memory_order_relaxed);
  s.obstacles_accepted = obstacles_accepted_.load(std::memory_order_relaxed);
  s.heartbeats = heartbeats_.load(std::memory_order_relaxed);
  for (std::size_t i = 0; i < s.commands_rejected.size(); ++i) {
    s.commands_rejected[i] = commands_rejected_[i].load(std::memory_order_relaxed);
    s.obstacles_rejected[i] = obstacles_rejected_[i].load(std::memory_order_relaxed);
  }
  s.telemetry_published = telemetry_published_.load(std::memory_order_relaxed);
  s.events_published = events_published_.load(std::memory_order_relaxed);
  s.telemetry_drops = link_.telemetry_drops();
  s.event_drops = link_.event_drops();
  s.log_errors = log_errors_.load(std::memory_order_relaxed);
  return s;
}

}  // namespace strider::hal::lcm
