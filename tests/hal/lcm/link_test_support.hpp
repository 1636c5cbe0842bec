// SPDX-License-Identifier: MIT
// Test helpers for the LCM operator link: a settable loop clock, an operator that signs and publishes on a shared
// memq:// handle, and a recorder of what the robot publishes (telemetry_t, event_t).
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <mutex>
#include <vector>

#include "hal/joint_bus.hpp"
#include "hal/lcm/protocol.hpp"
#include "strider_lcm/event_t.hpp"
#include "strider_lcm/telemetry_t.hpp"

namespace strider::hal::lcm::test {

/// A loop clock that only moves when told. @rt safe
class SetClock final : public hal::Clock {
 public:
  std::int64_t now_ns() const noexcept override { return now_ns_; }
  void SleepUntil(std::int64_t t_ns) noexcept override { now_ns_ = t_ns; }
  void Set(std::int64_t t_ns) noexcept { now_ns_ = t_ns; }

 private:
  std::int64_t now_ns_ = 0;
};

inline Key TestKey(std::uint8_t fill = 0x5a) {
  Key k;
  for (std::size_t i = 0; i < kKeyBytes; ++i) k.bytes[i] = static_cast<std::uint8_t>(fill + i);
  return k;
}

/// Signs commands with its key, stamps them with the real clock, numbers them, publishes them.
class TestOperator {
 public:
  TestOperator(::lcm::LCM& lcm, const Key& key, std::uint64_t sender = 0xfeed) : lcm_(lcm), key_(key), sender_(sender) {}
  core::OperatorCommand Make(core::OperatorCommandKind kind, std::int64_t stamp_offset_us = 0) {
    core::OperatorCommand c;
    c.kind = kind;
    c.sender = sender_;
    c.seq = ++seq_;
    c.stamp_us = RealtimeNowUs() + stamp_offset_us;
    return c;
  }
  std::vector<std::uint8_t> Encode(const core::OperatorCommand& c) const {
    std::vector<std::uint8_t> b(kMaxSignedBytes);
    b.resize(EncodeCommand(c, key_, b.data(), b.size()));
    return b;
  }
  void PublishBytes(const std::vector<std::uint8_t>& b, const char* channel = kCommandChannel) {
    lcm_.publish(channel, b.data(), static_cast<unsigned>(b.size()));
  }
  core::OperatorCommand Send(core::OperatorCommandKind kind) {
    const core::OperatorCommand c = Make(kind);
    PublishBytes(Encode(c));
    return c;
  }
  void SendObstacles(const core::ObstacleSet& set, std::int64_t stamp_offset_us) {
    ObstacleMessage m;
    m.set = set;
    m.sender = sender_ + 1;
    m.seq = ++obstacle_seq_;
    m.stamp_us = RealtimeNowUs() + stamp_offset_us;
    std::vector<std::uint8_t> b(kMaxSignedBytes);
    b.resize(EncodeObstacles(m, key_, b.data(), b.size()));
    PublishBytes(b, kObstacleChannel);
  }

 private:
  ::lcm::LCM& lcm_;
  Key key_;
  std::uint64_t sender_;
  std::uint64_t seq_ = 0, obstacle_seq_ = 0;
};

/// Records every telemetry_t and event_t published on the handle (handlers run on whichever thread handles it).
class Recorder {
 public:
  explicit Recorder(::lcm::LCM& lcm) {
    lcm.subscribe(kStateChannel, &Recorder::OnState, this);
    lcm.subscribe(kEventChannel, &Recorder::OnEvent, this);
  }
  std::vector<strider_lcm::telemetry_t> states() const {
    std::lock_guard<std::mutex> l(m_);
    return states_;
  }
  std::vector<strider_lcm::event_t> events() const {
    std::lock_guard<std::mutex> l(m_);
    return events_;
  }
  /// Events of `kind` with `code`.
  std::size_t Count(std::int8_t kind, std::int32_t code) const {
    std::lock_guard<std::mutex> l(m_);
    std::size_t n = 0;
    for (const auto& e : events_) n += e.kind == kind && e.code == code ? 1 : 0;
    return n;
  }

 private:
  void OnState(const ::lcm::ReceiveBuffer*, const std::string&, const strider_lcm::telemetry_t* m) {
    std::lock_guard<std::mutex> l(m_);
    states_.push_back(*m);
  }
  void OnEvent(const ::lcm::ReceiveBuffer*, const std::string&, const strider_lcm::event_t* m) {
    std::lock_guard<std::mutex> l(m_);
    events_.push_back(*m);
  }
  mutable std::mutex m_;
  std::vector<strider_lcm::telemetry_t> states_;
  std::vector<strider_lcm::event_t> events_;
};

}  // namespace strider::hal::lcm::test
