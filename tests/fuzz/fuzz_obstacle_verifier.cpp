// SPDX-License-Identifier: MIT
// libFuzzer target: arbitrary bytes on STRIDER_OBSTACLES, the robot's decoder of perception messages
// (MessageVerifier::VerifyObstacles), as received and re-signed with the robot's key (fuzz_link_support.hpp), then
// an accepted set through LcmObstacleSource into loop time. Checks: no crash, no sanitizer report, every
// accepted set inside its bounds (written out here) and the source's output finite.
#include <cmath>
#include <cstdint>

#include "hal/lcm/lcm_obstacle_source.hpp"
#include "tests/fuzz/fuzz_link_support.hpp"

namespace lcmp = strider::hal::lcm;
using strider::fuzz::Require;

namespace {

class FixedClock final : public strider::hal::Clock {
 public:
  std::int64_t now_ns() const noexcept override { return 5'000'000'000; }
  void SleepUntil(std::int64_t) noexcept override {}
};
std::int64_t Mono() noexcept { return 1'000'000'000; }

void CheckAccepted(const lcmp::ObstacleMessage& m) {
  const strider::hal::OperatorLimits l;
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
  static const lcmp::Key key = strider::fuzz::ObstacleKey();
  lcmp::ObstacleMessage m;
  strider::fuzz::FuzzSignedDecoder(
      data, size, lcmp::kObstacleChannel, key,
      [&](lcmp::MessageVerifier& v, const std::uint8_t* d, std::size_t n, std::int64_t now) {
        return v.VerifyObstacles(lcmp::kObstacleChannel, d, n, now, &m);
      },
      [&](lcmp::MessageVerifier&, const std::uint8_t*, std::size_t, std::int64_t now) {
        CheckAccepted(m);
        Feed(m, now);
      });
  return 0;
}
