// SPDX-License-Identifier: MIT
// libFuzzer target: arbitrary bytes on STRIDER_OBSTACLES, the robot's decoder of perception messages
// (MessageVerifier::VerifyObstacles), as received and signed with the robot's key (see fuzz_command_verifier.cpp),
// then an accepted set through LcmObstacleSource into loop time. Checks: no crash, no sanitizer report, every
// accepted set inside its bounds (written out here) and the source's output finite.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "hal/lcm/lcm_obstacle_source.hpp"
#include "hal/lcm/protocol.hpp"

namespace lcmp = strider::hal::lcm;
using strider::core::RejectReason;

namespace {

void Require(bool ok) {
  if (!ok) std::abort();
}

std::int64_t BigEndian64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | p[i];
  return static_cast<std::int64_t>(v);
}

class FixedClock final : public strider::hal::Clock {
 public:
  std::int64_t now_ns() const noexcept override { return 5'000'000'000; }
  void SleepUntil(std::int64_t) noexcept override {}
};
std::int64_t Mono() noexcept { return 1'000'000'000; }

void CheckAccepted(const lcmp::ObstacleMessage& m, const strider::hal::OperatorLimits& l) {
  Require(m.set.count >= 0 && m.set.count <= strider::core::kMaxObstacles);
  for (int i = 0; i < m.set.count; ++i) {
    const auto& o = m.set.obstacle[static_cast<std::size_t>(i)];
    Require(static_cast<int>(o.shape) <= 2);
    for (int k = 0; k < 3; ++k) {
      Require(std::isfinite(o.p_WO(k)) && std::fabs(o.p_WO(k)) <= l.obstacle_range_m);
      Require(std::isfinite(o.v_WO(k)) && std::fabs(o.v_WO(k)) <= l.obstacle_max_speed_mps);
      Require(o.size(k) >= 0.0 && o.size(k) <= l.obstacle_max_size_m);
    }
    Require(o.size(0) > 0.0);
  }
}

void Feed(const lcmp::ObstacleMessage& m, std::int64_t now_us) {
  FixedClock clock;
  lcmp::LcmObstacleSource src(clock, 0.5, &Mono);
  lcmp::ObstacleArrival a;
  a.set = m.set;
  a.arrival_mono_ns = Mono();
  a.age_at_arrival_s = static_cast<double>(now_us - m.stamp_us) * 1e-6;
  src.Deliver(a);
  strider::core::ObstacleSet out;
  if (src.Read(&out) == strider::core::Status::kOk) Require(std::isfinite(out.t) && out.count == m.set.count);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  lcmp::Key key;
  for (std::size_t i = 0; i < lcmp::kKeyBytes; ++i) key.bytes[i] = static_cast<std::uint8_t>(5 * i + 2);
  const strider::hal::OperatorLimits limits;
  const std::int64_t stamp = size >= 16 ? BigEndian64(data + 8) : 0;
  const std::int64_t offset = size > 0 ? static_cast<std::int64_t>(data[size - 1] % 16) * 100'000 - 300'000 : 0;
  const std::int64_t now = stamp > INT64_MIN / 2 && stamp < INT64_MAX / 2 ? stamp + offset : 0;
  lcmp::ObstacleMessage m;
  {
    lcmp::MessageVerifier v(&key, limits, INT64_MIN / 2);
    if (v.VerifyObstacles(lcmp::kObstacleChannel, data, size, now, &m) == RejectReason::kNone) CheckAccepted(m, limits);
  }
  if (size >= lcmp::kMacBytes && size <= lcmp::kMaxSignedBytes) {
    std::vector<std::uint8_t> signed_copy(data, data + size);
    lcmp::ComputeMac(key, lcmp::kObstacleChannel, signed_copy.data(), size - lcmp::kMacBytes,
                     signed_copy.data() + size - lcmp::kMacBytes);
    lcmp::MessageVerifier v(&key, limits, INT64_MIN / 2);
    const RejectReason r = v.VerifyObstacles(lcmp::kObstacleChannel, signed_copy.data(), size, now, &m);
    Require(r != RejectReason::kBadMac && r != RejectReason::kNoKey);
    if (r == RejectReason::kNone) {
      CheckAccepted(m, limits);
      Feed(m, now);
    }
  }
  return 0;
}
