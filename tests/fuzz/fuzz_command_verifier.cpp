// SPDX-License-Identifier: MIT
// libFuzzer target: arbitrary bytes on STRIDER_COMMAND, the robot's decoder of operator commands
// (MessageVerifier::VerifyCommand). Twice per input: as received (almost always stopped at the length or the MAC),
// and signed with the robot's key, as a key holder could send it, which reaches the decoder, the time window, the
// replay table and the bounds. The clock is taken from the input's own stamp plus an offset from its last byte, so
// fresh, edge and stale stamps all occur. Checks: no crash, no sanitizer report, and every accepted command inside
// its bounds (written out here, independently of CheckCommandFields).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "hal/lcm/protocol.hpp"

namespace lcmp = strider::hal::lcm;
using strider::core::OperatorCommandKind;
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

void CheckAccepted(const strider::core::OperatorCommand& c, const strider::hal::OperatorLimits& l) {
  Require(c.kind >= OperatorCommandKind::kWalkToGoal && c.kind <= OperatorCommandKind::kHeartbeat);
  Require(c.sender != 0 && c.seq != 0);
  const double f[6] = {c.goal_x_m, c.goal_y_m, c.goal_yaw_rad, c.vx_mps, c.vy_mps, c.wz_radps};
  for (double v : f) Require(std::isfinite(v));
  Require(std::fabs(c.goal_x_m) <= l.goal_range_m && std::fabs(c.goal_y_m) <= l.goal_range_m);
  Require(std::fabs(c.goal_yaw_rad) <= 3.1415926535897932);
  Require(std::fabs(c.vx_mps) <= l.max_vx_mps && std::fabs(c.vy_mps) <= l.max_vy_mps &&
          std::fabs(c.wz_radps) <= l.max_wz_radps);
  if (c.kind != OperatorCommandKind::kWalkToGoal) Require(c.goal_x_m == 0 && c.goal_y_m == 0 && c.goal_yaw_rad == 0);
  if (c.kind != OperatorCommandKind::kVelocity) Require(c.vx_mps == 0 && c.vy_mps == 0 && c.wz_radps == 0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  lcmp::Key key;
  for (std::size_t i = 0; i < lcmp::kKeyBytes; ++i) key.bytes[i] = static_cast<std::uint8_t>(3 * i + 1);
  const strider::hal::OperatorLimits limits;
  const std::int64_t stamp = size >= 16 ? BigEndian64(data + 8) : 0;
  const std::int64_t offset = size > 0 ? static_cast<std::int64_t>(data[size - 1] % 16) * 100'000 - 300'000 : 0;
  const std::int64_t now = stamp > INT64_MIN / 2 && stamp < INT64_MAX / 2 ? stamp + offset : 0;
  strider::core::OperatorCommand c;
  {
    lcmp::MessageVerifier v(&key, limits, INT64_MIN / 2);
    if (v.VerifyCommand(lcmp::kCommandChannel, data, size, now, &c) == RejectReason::kNone) CheckAccepted(c, limits);
  }
  if (size >= lcmp::kMacBytes && size <= lcmp::kMaxSignedBytes) {
    std::vector<std::uint8_t> signed_copy(data, data + size);
    lcmp::ComputeMac(key, lcmp::kCommandChannel, signed_copy.data(), size - lcmp::kMacBytes,
                     signed_copy.data() + size - lcmp::kMacBytes);
    lcmp::MessageVerifier v(&key, limits, INT64_MIN / 2);
    const RejectReason r = v.VerifyCommand(lcmp::kCommandChannel, signed_copy.data(), size, now, &c);
    Require(r != RejectReason::kBadMac && r != RejectReason::kNoKey);
    if (r == RejectReason::kNone) {
      CheckAccepted(c, limits);
      // The same bytes again are a replay.
      Require(v.VerifyCommand(lcmp::kCommandChannel, signed_copy.data(), size, now, &c) == RejectReason::kReplayed);
    }
  }
  return 0;
}
