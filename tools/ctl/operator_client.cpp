// SPDX-License-Identifier: MIT
// strider-ctl's LCM client: signed commands with resend-until-acknowledged, telemetry and events, link health.
#include "tools/ctl/operator_client.hpp"

#include <sodium.h>

#include <lcm/lcm-cpp.hpp>

#include "control/core/status.hpp"

namespace strider::tools::ctl {
namespace {

using hal::lcm::MonotonicNowNs;

double SecondsSince(std::int64_t t0_ns) { return static_cast<double>(MonotonicNowNs() - t0_ns) * 1e-9; }

}  // namespace

core::OperatorCommand MakeCommand(core::OperatorCommandKind kind, double a, double b, double c) {
  core::OperatorCommand cmd;
  cmd.kind = kind;
  if (kind == core::OperatorCommandKind::kWalkToGoal) {
    cmd.goal_x_m = a;
    cmd.goal_y_m = b;
    cmd.goal_yaw_rad = c;
  } else if (kind == core::OperatorCommandKind::kVelocity) {
    cmd.vx_mps = a;
    cmd.vy_mps = b;
    cmd.wz_radps = c;
  }
  return cmd;
}

OperatorClient::OperatorClient(const std::string& url, const hal::lcm::Key* key) {
  if (key != nullptr) key_ = *key;
  if (sodium_init() < 0) throw core::ConfigError("libsodium could not initialise (no entropy source)");
  // A random sender id per session: the robot's replay table starts afresh for it, and seq can start at 1.
  while (sender_ == 0) randombytes_buf(&sender_, sizeof sender_);
  lcm_ = std::make_unique<::lcm::LCM>(url);
  if (!lcm_->good())
    throw core::ConfigError("--lcm-url '" + url + "': LCM cannot open it (udpm://ADDR:PORT?ttl=N; a multicast route "
                            "is needed, e.g. ip route add 239.0.0.0/8 dev lo)");
  lcm_->subscribe(hal::lcm::kStateChannel, &OperatorClient::OnState, this);
  lcm_->subscribe(hal::lcm::kEventChannel, &OperatorClient::OnEvent, this);
}

OperatorClient::~OperatorClient() = default;

core::OperatorCommand OperatorClient::Send(core::OperatorCommand cmd) {
  cmd.sender = sender_;
  cmd.seq = ++seq_;
  cmd.stamp_us = hal::lcm::RealtimeNowUs();
  std::uint8_t buf[hal::lcm::kMaxSignedBytes];
  const std::size_t n = hal::lcm::EncodeCommand(cmd, *key_, buf, sizeof buf);
  lcm_->publish(hal::lcm::kCommandChannel, buf, static_cast<unsigned>(n));
  return cmd;
}

Ack OperatorClient::SendAcknowledged(const core::OperatorCommand& cmd, double timeout_s, core::OperatorCommand* sent,
                                     core::RejectReason* reason, double resend_s) {
  const std::int64_t t0 = MonotonicNowNs();
  std::vector<core::OperatorCommand> tries;
  while (SecondsSince(t0) < timeout_s) {
    tries.push_back(Send(cmd));
    const std::int64_t t_try = MonotonicNowNs();
    while (SecondsSince(t_try) < resend_s && SecondsSince(t0) < timeout_s) {
      Spin(10);
      for (const strider_lcm::event_t& e : events_) {
        if (static_cast<std::uint64_t>(e.command_sender) != sender_) continue;
        for (const core::OperatorCommand& c : tries) {
          if (static_cast<std::uint64_t>(e.command_seq) != c.seq) continue;
          if (e.kind == strider_lcm::event_t::KIND_COMMAND_ACCEPTED) {
            *sent = c;
            return Ack::kAccepted;
          }
          if (e.kind == strider_lcm::event_t::KIND_COMMAND_REJECTED) {
            *sent = c;
            *reason = static_cast<core::RejectReason>(e.code);
            return Ack::kRejected;
          }
        }
      }
    }
  }
  return Ack::kNoAnswer;
}

void OperatorClient::Spin(int timeout_ms) {
  if (lcm_->handleTimeout(timeout_ms) > 0)
    for (int i = 0; i < 256 && lcm_->handleTimeout(0) > 0; ++i) {
    }
}

bool OperatorClient::WaitForState(double timeout_s) {
  const std::int64_t t0 = MonotonicNowNs();
  while (!have_state_ && SecondsSince(t0) < timeout_s) Spin(20);
  return have_state_;
}

void OperatorClient::OnState(const ::lcm::ReceiveBuffer* rb, const std::string&) {
  strider_lcm::telemetry_t m;
  if (m.decode(rb->data, 0, static_cast<int>(rb->data_size)) < 0) {
    ++health_.undecodable;
    return;
  }
  const std::int64_t now = MonotonicNowNs();
  if (have_state_ && m.boot_id != state_.boot_id) {
    ++health_.restarts;
  } else if (have_state_ && m.seq > state_.seq + 1) {
    health_.lost += static_cast<std::uint64_t>(m.seq - state_.seq - 1);
  }
  health_.latency_ms = static_cast<double>(hal::lcm::RealtimeNowUs() - m.utime) * 1e-3;
  ++health_.received;
  state_ = m;
  have_state_ = true;
  state_rx_ns_ = now;
  rx_times_ns_.push_back(now);
  while (!rx_times_ns_.empty() && now - rx_times_ns_.front() > 1'000'000'000) rx_times_ns_.pop_front();
}

void OperatorClient::OnEvent(const ::lcm::ReceiveBuffer* rb, const std::string&) {
  strider_lcm::event_t m;
  if (m.decode(rb->data, 0, static_cast<int>(rb->data_size)) < 0) {
    ++health_.undecodable;
    return;
  }
  events_.push_back(m);
}

LinkHealth OperatorClient::health() const {
  LinkHealth h = health_;
  const std::int64_t now = MonotonicNowNs();
  // Intervals between the arrivals of the last second, over their span.
  std::int64_t first = 0;
  std::size_t n = 0;
  for (const std::int64_t t : rx_times_ns_) {
    if (now - t > 1'000'000'000) continue;
    if (n++ == 0) first = t;
  }
  h.rate_hz = n >= 2 && state_rx_ns_ > first ? static_cast<double>(n - 1) * 1e9 / static_cast<double>(state_rx_ns_ - first)
                                             : 0.0;
  h.age_s = have_state_ ? static_cast<double>(now - state_rx_ns_) * 1e-9 : -1.0;
  return h;
}

std::vector<strider_lcm::event_t> OperatorClient::TakeEvents() {
  std::vector<strider_lcm::event_t> out;
  out.swap(events_);
  return out;
}

}  // namespace strider::tools::ctl
