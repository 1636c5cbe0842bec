// SPDX-License-Identifier: MIT
// libFuzzer target: arbitrary bytes on STRIDER_COMMAND, the robot's decoder of operator commands
// (MessageVerifier::VerifyCommand), as received (almost always stopped at the length or the MAC) and re-signed with
// the robot's key, which reaches the decoder, the time window, the replay table and the bounds
// (fuzz_link_support.hpp). Checks: no crash, no sanitizer report, every accepted command inside its bounds (written
// out here, independently of CheckCommandFields), and the same bytes again a replay.
#include <cmath>
#include <cstdint>

#include "tests/fuzz/fuzz_link_support.hpp"

namespace lcmp = strider::hal::lcm;
using strider::core::OperatorCommandKind;
using strider::core::RejectReason;
using strider::fuzz::Require;

namespace {

void CheckAccepted(const strider::core::OperatorCommand& c) {
  const strider::hal::OperatorLimits l;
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
  static const lcmp::Key key = strider::fuzz::CommandKey();
  strider::core::OperatorCommand c;
  const auto decode = [&](lcmp::MessageVerifier& v, const std::uint8_t* d, std::size_t n, std::int64_t now) {
    return v.VerifyCommand(lcmp::kCommandChannel, d, n, now, &c);
  };
  strider::fuzz::FuzzSignedDecoder(data, size, lcmp::kCommandChannel, key, decode,
                                   [&](lcmp::MessageVerifier& v, const std::uint8_t* d, std::size_t n,
                                       std::int64_t now) {
                                     CheckAccepted(c);
                                     Require(decode(v, d, n, now) == RejectReason::kReplayed);
                                   });
  return 0;
}
