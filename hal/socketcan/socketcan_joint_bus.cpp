// SPDX-License-Identifier: MIT
// SocketCAN joint bus: dispatch of replies, IMU and error frames; watchdog ages; start-up and shutdown sequences.
#include "hal/socketcan/socketcan_joint_bus.hpp"

#include <poll.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace strider::hal::socketcan {
namespace {

// Frames taken from one bus per Drain(): a full cycle's worth several times over, so a burst is absorbed but a
// flood cannot hold the RT thread.
constexpr int kMaxFramesPerDrain = 4 * (kMaxJointsPerBus + 3);

double MonotonicS() noexcept {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

const char* ToString(BusState s) noexcept {
  switch (s) {
    case BusState::kErrorActive: return "error-active";
    case BusState::kWarning: return "error-warning";
    case BusState::kErrorPassive: return "error-passive";
    case BusState::kBusOff: return "bus-off";
  }
  return "unknown";
}

std::string StartReport::Describe() const {
  std::string s;
  auto list = [&s](const char* what, const std::vector<std::string>& v) {
    if (v.empty()) return;
    s += std::string(s.empty() ? "" : "; ") + what + ": ";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  };
  list("drivers that did not answer", silent);
  list("positions outside the joint limits", out_of_limits);
  list("driver errors", driver_errors);
  list("drivers that did not enter motor mode", not_enabled);
  if (imu_silent) s += std::string(s.empty() ? "" : "; ") + "the IMU sent no sample";
  return s.empty() ? "ok" : s;
}

SocketCanJointBus::SocketCanJointBus(const Topology& t, const core::RobotDescription& desc,
                                     const BackendOptions& options)
    : opt_(options) {
  ValidateTopology(t);
  num_buses_ = static_cast<int>(t.buses.size());
  for (int b = 0; b < num_buses_; ++b) {
    const BusSpec& spec = t.buses[static_cast<std::size_t>(b)];
    Bus& bus = buses_[static_cast<std::size_t>(b)];
    interfaces_[static_cast<std::size_t>(b)] = spec.interface;
    bus.fd = spec.fd;
    bus.brs = spec.brs();
    bus.node_to_slot.fill(-1);
    for (const JointSpec& js : spec.joints) {
      Slot& s = slots_[static_cast<std::size_t>(js.actuated)];
      s.bus = b;
      s.node = static_cast<std::uint8_t>(js.node);
      s.ratio = js.ratio;
      s.ranges = js.ranges;
      names_[static_cast<std::size_t>(js.actuated)] = js.name;
      bus.node_to_slot[js.node] = static_cast<std::int8_t>(js.actuated);
      bus.joints[static_cast<std::size_t>(bus.num_joints++)] = js.actuated;
    }
  }
  for (int a = 0; a < core::kNumActuated; ++a) {
    const auto& jd = desc.joints[static_cast<std::size_t>(core::kActuatedJoint[static_cast<std::size_t>(a)])];
    q_lo_[static_cast<std::size_t>(a)] = jd.lower - opt_.position_margin_rad;
    q_hi_[static_cast<std::size_t>(a)] = jd.upper + opt_.position_margin_rad;
  }
  imu_bus_ = t.imu.bus;
  imu_base_id_ = t.imu.base_id;
  imu_asm_.Configure(t.imu.base_id, t.imu.ranges);
}

SocketCanJointBus::~SocketCanJointBus() = default;

void SocketCanJointBus::Attach(int b, std::unique_ptr<CanTransport> transport) {
  if (b < 0 || b >= num_buses_) throw core::ConfigError("SocketCanJointBus::Attach: no bus " + std::to_string(b));
  Bus& bus = buses_[static_cast<std::size_t>(b)];
  if (bus.fd && !transport->fd_frames())
    throw core::ConfigError(interfaces_[static_cast<std::size_t>(b)] +
                            ": the topology asks for CAN FD but the transport carries classic frames only");
  std::uint32_t ids[kMaxFilterIds];
  std::size_t n = 0;
  for (int k = 0; k < bus.num_joints; ++k)
    ids[n++] = ReplyId(slots_[static_cast<std::size_t>(bus.joints[static_cast<std::size_t>(k)])].node);
  if (b == imu_bus_)
    for (std::uint32_t i = 0; i < 3; ++i) ids[n++] = imu_base_id_ + i;
  transport->SetFilters(ids, n, kErrorMask);
  bus.transport = std::move(transport);
}

std::string SocketCanJointBus::DescribeJoint(int a) const {
  if (a < 0 || a >= core::kNumActuated) return "joint " + std::to_string(a);
  const Slot& s = slots_[static_cast<std::size_t>(a)];
  return names_[static_cast<std::size_t>(a)] + " (" + interfaces_[static_cast<std::size_t>(s.bus)] + " id " +
         std::to_string(s.node) + ")";
}

double SocketCanJointBus::Now() const noexcept { return MonotonicS(); }

// ---------------------------------------------------------------------------------------------------------------
// Receive path
// ---------------------------------------------------------------------------------------------------------------
void SocketCanJointBus::Drain(int b) noexcept {
  Bus& bus = buses_[static_cast<std::size_t>(b)];
  if (!bus.transport) return;
  for (int k = 0; k < kMaxFramesPerDrain; ++k) {
    CanFrame f;
    const core::Status st = bus.transport->Receive(&f);
    if (st == core::Status::kWouldBlock) return;
    if (st == core::Status::kInvalidInput) {
      ++bus.stats.rx_malformed;
      continue;
    }
    if (st != core::Status::kOk) {
      ++bus.stats.rx_errors;
      bus.stats.last_errno = bus.transport->last_errno();
      bus.transport_failed = true;
      return;
    }
    ++bus.stats.rx_frames;
    Dispatch(b, f);
  }
}

void SocketCanJointBus::Dispatch(int b, const CanFrame& f) noexcept {
  Bus& bus = buses_[static_cast<std::size_t>(b)];
  BusStats& st = bus.stats;
  if (f.is_error()) {
    ++st.error_frames;
    const ErrorFrameInfo e = DecodeErrorFrame(f);
    if (e.bus_off) {
      ++st.bus_off;
      st.state = BusState::kBusOff;
    }
    if (e.restarted) {  // the controller restarted after bus-off (restart-ms); the fault stays latched
      ++st.restarted;
      if (st.state == BusState::kBusOff) st.state = BusState::kErrorActive;
    }
    if (e.error_passive) {
      ++st.error_passive;
      if (st.state != BusState::kBusOff) st.state = BusState::kErrorPassive;
    } else if (e.warning) {
      ++st.warning;
      if (st.state == BusState::kErrorActive) st.state = BusState::kWarning;
    }
    if (e.back_to_active) {
      ++st.back_to_active;
      if (st.state != BusState::kBusOff) st.state = BusState::kErrorActive;
    }
    if (e.tx_timeout) ++st.tx_timeout;
    if (e.ack_error) ++st.ack_error;
    if (e.overflow) ++st.overflow;
    if (e.other) ++st.other_errors;
    return;
  }
  if (f.is_extended() || f.is_rtr()) {
    ++st.rx_unknown_id;
    return;
  }
  const std::uint32_t id = f.std_id();
  if (id > kReplyIdBase && id <= kReplyIdBase + kMaxNode) {
    const int a = bus.node_to_slot[id - kReplyIdBase];
    if (a < 0) {
      ++st.rx_unknown_id;
      return;
    }
    Slot& s = slots_[static_cast<std::size_t>(a)];
    DriverState ds;
    std::uint8_t rail = 0;
    if (DecodeReply(f.data.data(), f.len, s.ranges, s.node, &ds, &rail) != ReplyStatus::kOk) {
      ++st.rx_malformed;
      return;
    }
    ToJointMeasurement(ds, s.ratio, &s.meas);
    if (rail != 0) s.meas.error_flags = static_cast<std::uint8_t>(s.meas.error_flags | Bit(DriverError::kHostRangeRail));
    if (enabled_ && !ds.enabled)
      s.meas.error_flags = static_cast<std::uint8_t>(s.meas.error_flags | Bit(DriverError::kHostNotEnabled));
    s.enabled_reported = ds.enabled;
    s.since_reply = 0;
    s.answered = true;
    ++s.replies;
    ++st.rx_replies;
    return;
  }
  if (b == imu_bus_ && imu_asm_.Accepts(id)) {
    core::ImuSample sample;
    const int r = imu_asm_.Feed(f, &sample, nullptr);
    if (r < 0) {
      ++st.rx_malformed;
    } else if (r > 0) {
      sample.t = clock_ != nullptr ? static_cast<double>(clock_->now_ns()) * 1e-9 : 0.0;
      imu_ = sample;
      imu_since_ = 0;
      ++imu_samples_;
      ++st.rx_imu;
    }
    return;
  }
  ++st.rx_unknown_id;
}

core::Status SocketCanJointBus::Read(core::JointSample* out) noexcept {
  for (int b = 0; b < num_buses_; ++b) Drain(b);
  bool failed = false;
  for (int b = 0; b < num_buses_; ++b) {
    const Bus& bus = buses_[static_cast<std::size_t>(b)];
    failed = failed || bus.transport_failed || bus.stats.state == BusState::kBusOff;
  }
  out->t = clock_ != nullptr ? static_cast<double>(clock_->now_ns()) * 1e-9 : 0.0;
  for (int a = 0; a < core::kNumActuated; ++a) {
    const Slot& s = slots_[static_cast<std::size_t>(a)];
    core::JointMeasurement& m = out->joint[static_cast<std::size_t>(a)];
    m = s.meas;
    m.age_cycles = s.since_reply;
  }
  return failed ? core::Status::kIoError : core::Status::kOk;
}

core::Status SocketCanJointBus::Read(core::ImuSample* out) noexcept {
  if (imu_samples_ == 0) return core::Status::kNotInitialised;
  *out = imu_;
  return imu_since_ > opt_.max_imu_age_cycles ? core::Status::kTimeout : core::Status::kOk;
}

// ---------------------------------------------------------------------------------------------------------------
// Transmit path
// ---------------------------------------------------------------------------------------------------------------
core::Status SocketCanJointBus::Write(const core::JointCommandSet& cmd) noexcept {
  if (!enabled_) return core::Status::kNotInitialised;
  core::Status result = core::Status::kOk;
  for (int b = 0; b < num_buses_; ++b) {
    Bus& bus = buses_[static_cast<std::size_t>(b)];
    const bool off = bus.stats.state == BusState::kBusOff || !bus.transport;
    for (int k = 0; k < bus.num_joints; ++k) {
      const int a = bus.joints[static_cast<std::size_t>(k)];
      Slot& s = slots_[static_cast<std::size_t>(a)];
      if (s.since_reply > 0) ++bus.stats.missed_replies;
      s.expected = s.since_reply == 0 && !off;
      if (s.since_reply < 0xFFFFFFFFU) ++s.since_reply;
      if (off) {
        ++bus.stats.tx_skipped;
        continue;
      }
      CanFrame f;
      f.id = CommandId(s.node);
      f.len = static_cast<std::uint8_t>(kCommandBytes);
      f.fd = bus.fd;
      f.fd_flags = bus.brs ? CANFD_BRS : 0;
      const DriverCommand dc = ToActuator(cmd.joint[static_cast<std::size_t>(a)], s.ratio);
      if (EncodeCommand(dc, s.ranges, f.data.data()) != 0) ++bus.stats.tx_clipped;
      const core::Status st = bus.transport->Send(f);
      if (st == core::Status::kOk) {
        ++bus.stats.tx_frames;
      } else if (st == core::Status::kWouldBlock) {
        ++bus.stats.tx_would_block;
        if (result == core::Status::kOk) result = core::Status::kWouldBlock;
      } else {
        ++bus.stats.tx_errors;
        bus.stats.last_errno = bus.transport->last_errno();
        result = core::Status::kIoError;
      }
    }
  }
  imu_expected_ = imu_since_ == 0 && imu_samples_ > 0;
  if (imu_since_ < 0xFFFFFFFFU) ++imu_since_;
  return result;
}

core::Status SocketCanJointBus::SendSpecialToAll(Special sp) noexcept {
  core::Status result = core::Status::kOk;
  for (int a = 0; a < core::kNumActuated; ++a) {
    Slot& s = slots_[static_cast<std::size_t>(a)];
    Bus& bus = buses_[static_cast<std::size_t>(s.bus)];
    if (!bus.transport) return core::Status::kNotInitialised;
    CanFrame f;
    f.id = CommandId(s.node);
    f.len = static_cast<std::uint8_t>(kCommandBytes);
    f.fd = bus.fd;
    f.fd_flags = bus.brs ? CANFD_BRS : 0;
    EncodeSpecial(sp, f.data.data());
    const core::Status st = bus.transport->Send(f);
    if (st == core::Status::kOk) {
      ++bus.stats.tx_frames;
    } else {
      ++(st == core::Status::kWouldBlock ? bus.stats.tx_would_block : bus.stats.tx_errors);
      result = st;
    }
  }
  return result;
}

// ---------------------------------------------------------------------------------------------------------------
// Waiting (start-up, shutdown, bus pacing)
// ---------------------------------------------------------------------------------------------------------------
void SocketCanJointBus::PollAll(int timeout_ms) noexcept {
  pollfd fds[kMaxBuses];
  nfds_t n = 0;
  for (int b = 0; b < num_buses_; ++b) {
    const Bus& bus = buses_[static_cast<std::size_t>(b)];
    if (!bus.transport || bus.transport_failed) continue;
    fds[n].fd = bus.transport->fd();
    fds[n].events = POLLIN;
    fds[n].revents = 0;
    ++n;
  }
  if (n == 0) return;
  (void)::poll(fds, n, timeout_ms);
}

bool SocketCanJointBus::AllAnswered() const noexcept {
  for (const Slot& s : slots_)
    if (!s.answered) return false;
  return true;
}
bool SocketCanJointBus::AllEnabled() const noexcept {
  for (const Slot& s : slots_)
    if (!s.answered || !s.enabled_reported) return false;
  return true;
}
bool SocketCanJointBus::AllDisabled() const noexcept {
  for (const Slot& s : slots_)
    if (!s.answered || s.enabled_reported) return false;
  return true;
}

bool SocketCanJointBus::WaitUntil(double timeout_s, bool (SocketCanJointBus::*done)() const noexcept,
                                  double resend_s, Special resend) noexcept {
  const double t0 = Now();
  double last_send = t0;
  for (;;) {
    for (int b = 0; b < num_buses_; ++b) Drain(b);
    if ((this->*done)()) return true;
    const double now = Now();
    if (now - t0 >= timeout_s) return false;
    if (resend != Special::kNone && now - last_send >= resend_s) {
      // Re-send only to the drivers that have not answered yet (a disable or enable frame is idempotent).
      for (int a = 0; a < core::kNumActuated; ++a) {
        Slot& s = slots_[static_cast<std::size_t>(a)];
        if (s.answered && (resend != Special::kEnable || s.enabled_reported)) continue;
        Bus& bus = buses_[static_cast<std::size_t>(s.bus)];
        if (!bus.transport) continue;
        CanFrame f;
        f.id = CommandId(s.node);
        f.len = static_cast<std::uint8_t>(kCommandBytes);
        f.fd = bus.fd;
        f.fd_flags = bus.brs ? CANFD_BRS : 0;
        EncodeSpecial(resend, f.data.data());
        if (bus.transport->Send(f) == core::Status::kOk) ++bus.stats.tx_frames;
      }
      last_send = now;
    }
    const double remaining = std::min(timeout_s - (now - t0), resend_s);
    PollAll(static_cast<int>(std::ceil(remaining * 1e3)));
  }
}

StartReport SocketCanJointBus::Start() {
  StartReport rep;
  for (int b = 0; b < num_buses_; ++b)
    if (!buses_[static_cast<std::size_t>(b)].transport)
      throw core::ConfigError("SocketCanJointBus::Start: bus " + interfaces_[static_cast<std::size_t>(b)] +
                              " has no transport");
  // 1. Probe: a disable frame is answered with the driver's state and is safe in every driver state.
  for (Slot& s : slots_) s.answered = false;
  (void)SendSpecialToAll(Special::kDisable);
  const bool all = WaitUntil(opt_.probe_timeout_s, &SocketCanJointBus::AllAnswered, opt_.probe_retry_s,
                             Special::kDisable);
  const bool imu = WaitUntil(all ? opt_.probe_timeout_s : 0.0, &SocketCanJointBus::ImuSeen, opt_.probe_retry_s,
                             Special::kNone);
  for (int a = 0; a < core::kNumActuated; ++a) {
    const Slot& s = slots_[static_cast<std::size_t>(a)];
    if (!s.answered) {
      rep.silent.push_back(DescribeJoint(a));
      continue;
    }
    const double q = s.meas.q;
    if (!(q >= q_lo_[static_cast<std::size_t>(a)] && q <= q_hi_[static_cast<std::size_t>(a)])) {
      char b[96];
      std::snprintf(b, sizeof b, " q = %.4f rad, limits [%.4f, %.4f]", q, q_lo_[static_cast<std::size_t>(a)],
                    q_hi_[static_cast<std::size_t>(a)]);
      rep.out_of_limits.push_back(DescribeJoint(a) + b);
    }
    if (s.meas.error_flags != 0) {
      char h[24];
      std::snprintf(h, sizeof h, " flags 0x%02x", s.meas.error_flags);
      rep.driver_errors.push_back(DescribeJoint(a) + h);
    }
  }
  rep.imu_silent = !imu;
  if (!rep.silent.empty()) {
    rep.fault = core::FaultId::kReplyTimeout;
    return rep;
  }
  if (!rep.out_of_limits.empty()) {
    rep.fault = core::FaultId::kJointPositionLimit;
    return rep;
  }
  if (!rep.driver_errors.empty()) {
    rep.fault = core::FaultId::kDriverError;
    return rep;
  }
  if (rep.imu_silent) {
    rep.fault = core::FaultId::kImuError;
    return rep;
  }
  // 2. Enable.
  if (Enable() != core::Status::kOk) {
    for (int a = 0; a < core::kNumActuated; ++a) {
      const Slot& s = slots_[static_cast<std::size_t>(a)];
      if (!s.answered || !s.enabled_reported) rep.not_enabled.push_back(DescribeJoint(a));
    }
    rep.fault = core::FaultId::kDriverError;
    return rep;
  }
  rep.ok = true;
  return rep;
}

core::Status SocketCanJointBus::Enable() noexcept {
  for (Slot& s : slots_) s.answered = false;
  const core::Status st = SendSpecialToAll(Special::kEnable);
  if (st == core::Status::kNotInitialised) return st;
  const bool ok = WaitUntil(opt_.probe_timeout_s, &SocketCanJointBus::AllEnabled, opt_.probe_retry_s, Special::kEnable);
  if (!ok) return core::Status::kTimeout;
  for (Slot& s : slots_) {
    s.since_reply = 0;
    s.meas.error_flags = static_cast<std::uint8_t>(s.meas.error_flags & ~Bit(DriverError::kHostNotEnabled));
  }
  enabled_ = true;
  return core::Status::kOk;
}

core::Status SocketCanJointBus::Disable() noexcept {
  enabled_ = false;
  for (Slot& s : slots_) s.answered = false;
  const core::Status st = SendSpecialToAll(Special::kDisable);
  if (st == core::Status::kNotInitialised) return st;
  const bool ok = WaitUntil(opt_.probe_timeout_s, &SocketCanJointBus::AllDisabled, opt_.probe_retry_s, Special::kDisable);
  return ok ? core::Status::kOk : core::Status::kTimeout;
}

core::Status SocketCanJointBus::WaitForReplies(std::int64_t timeout_ns) noexcept {
  const double t0 = Now();
  const double timeout_s = static_cast<double>(timeout_ns) * 1e-9;
  for (;;) {
    for (int b = 0; b < num_buses_; ++b) Drain(b);
    bool done = !imu_expected_ || imu_since_ == 0;
    for (int a = 0; done && a < core::kNumActuated; ++a) {
      const Slot& s = slots_[static_cast<std::size_t>(a)];
      const Bus& bus = buses_[static_cast<std::size_t>(s.bus)];
      if (s.expected && s.since_reply != 0 && bus.stats.state != BusState::kBusOff && !bus.transport_failed)
        done = false;
    }
    if (done) return core::Status::kOk;
    const double left = timeout_s - (Now() - t0);
    if (left <= 0.0) {
      ++wait_timeouts_;
      // Whoever did not answer is no longer waited for until it answers again.
      for (Slot& s : slots_) s.expected = false;
      imu_expected_ = false;
      return core::Status::kTimeout;
    }
    PollAll(static_cast<int>(std::ceil(left * 1e3)));
  }
}

void SocketCanJointBus::LatchFaults(std::uint64_t cycle, core::FaultSet* faults) const noexcept {
  for (int b = 0; b < num_buses_; ++b) {
    const Bus& bus = buses_[static_cast<std::size_t>(b)];
    if (bus.stats.bus_off > 0) faults->Latch(core::FaultId::kBusOff, cycle, b, static_cast<double>(bus.stats.bus_off));
    if (bus.stats.error_passive > 0)
      faults->Latch(core::FaultId::kBusErrorPassive, cycle, b, static_cast<double>(bus.stats.error_passive));
    if (bus.transport_failed)
      faults->Latch(core::FaultId::kHalReadError, cycle, b, static_cast<double>(bus.stats.last_errno));
  }
  if (imu_samples_ > 0 && imu_since_ > opt_.max_imu_age_cycles)
    faults->Latch(core::FaultId::kImuError, cycle, -1, static_cast<double>(imu_since_));
}

core::Status SocketCanJointBus::Shutdown(hal::Clock& clock, std::int64_t period_ns, int cycles,
                                         const core::ActuatedVector& damping_kd) {
  core::JointSample sample;
  core::JointCommandSet cmd;
  // The loop's last command has not been waited for yet (bus pacing: its replies; wall clock: returns at once).
  std::int64_t deadline = clock.now_ns();
  clock.SleepUntil(deadline);
  for (int i = 0; i < cycles && enabled_; ++i) {
    (void)Read(&sample);
    for (int a = 0; a < core::kNumActuated; ++a) {
      const double q = sample.joint[static_cast<std::size_t>(a)].q;
      cmd.joint[static_cast<std::size_t>(a)] = core::JointCommand{0.0, std::isfinite(q) ? q : 0.0, 0.0, 0.0, damping_kd(a)};
    }
    cmd.cycle = static_cast<std::uint64_t>(i);
    (void)Write(cmd);
    deadline += period_ns;
    clock.SleepUntil(deadline);
  }
  return Disable();
}

void BusPacedClock::SleepUntil(std::int64_t t_ns) noexcept {
  if (bus_.WaitForReplies(wait_timeout_ns_) != core::Status::kOk) ++timeouts_;
  if (t_ns > t_ns_) t_ns_ = t_ns;
}

}  // namespace strider::hal::socketcan
