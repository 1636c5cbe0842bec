// SPDX-License-Identifier: MIT
// Shared by the operator-link fuzz targets and their seed writer: the targets' keys, the clock taken from an input,
// and the two passes of a signed decoder (as received; re-signed with the key, to get past the MAC).
#pragma once

#include <climits>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "hal/lcm/protocol.hpp"

namespace strider::fuzz {

inline void Require(bool ok) {
  if (!ok) std::abort();
}

/// The key of a target: byte i = a * i + b.
inline hal::lcm::Key FuzzKey(int a, int b) {
  hal::lcm::Key k;
  for (std::size_t i = 0; i < hal::lcm::kKeyBytes; ++i) k.bytes[i] = static_cast<std::uint8_t>(a * static_cast<int>(i) + b);
  return k;
}
inline hal::lcm::Key CommandKey() { return FuzzKey(3, 1); }
inline hal::lcm::Key ObstacleKey() { return FuzzKey(5, 2); }

/// The robot's clock for an input: the input's own stamp (bytes 8..15, after the type fingerprint) plus
/// -0.3 .. +1.2 s chosen by its last byte, so that fresh, edge and stale stamps all occur.
inline std::int64_t FuzzNowUs(const std::uint8_t* data, std::size_t size) {
  if (size < 16) return 0;
  std::uint64_t v = 0;
  for (int i = 8; i < 16; ++i) v = (v << 8) | data[i];
  const auto stamp = static_cast<std::int64_t>(v);
  const std::int64_t offset = static_cast<std::int64_t>(data[size - 1] % 16) * 100'000 - 300'000;
  return stamp > INT64_MIN / 2 && stamp < INT64_MAX / 2 ? stamp + offset : 0;
}

/// Runs `decode(verifier, bytes, n, now)` on the input as received, then on a copy whose MAC is made with `key`
/// (what a key holder could send; it must not fail as bad_mac); `accepted(verifier, bytes, n, now)` after each
/// kNone, with the verifier that accepted it. A fresh verifier (empty replay table) per pass: inputs are independent.
template <typename Decode, typename Accepted>
void FuzzSignedDecoder(const std::uint8_t* data, std::size_t size, const char* channel, const hal::lcm::Key& key,
                       Decode decode, Accepted accepted) {
  const std::int64_t now = FuzzNowUs(data, size);
  {
    hal::lcm::MessageVerifier v(&key, hal::OperatorLimits{}, INT64_MIN / 2);
    if (decode(v, data, size, now) == core::RejectReason::kNone) accepted(v, data, size, now);
  }
  if (size < hal::lcm::kMacBytes || size > hal::lcm::kMaxSignedBytes) return;
  std::vector<std::uint8_t> copy(data, data + size);
  hal::lcm::ComputeMac(key, channel, copy.data(), size - hal::lcm::kMacBytes, copy.data() + size - hal::lcm::kMacBytes);
  hal::lcm::MessageVerifier v(&key, hal::OperatorLimits{}, INT64_MIN / 2);
  const core::RejectReason r = decode(v, copy.data(), size, now);
  Require(r != core::RejectReason::kBadMac && r != core::RejectReason::kNoKey);
  if (r == core::RejectReason::kNone) accepted(v, copy.data(), size, now);
}

}  // namespace strider::fuzz
