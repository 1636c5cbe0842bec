// SPDX-License-Identifier: MIT
// The obstacle datagram (PROTOCOL.md §5): one UDP datagram per obstacle update from the perception side (or
// strider-busim) to the firmware on 127.0.0.1. Little-endian, fixed layout, at most core::kMaxObstacles entries.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "control/core/messages/obstacle.hpp"

namespace strider::hal::udp {

// Layout (byte offset: field):
//   0: magic "STOB" | 4: version u8 (1) | 5: count u8 | 6: reserved u16 (0) | 8: sequence u32 | 12: reserved u32
//   16: t f64 [s]   | 24: count x 48-byte entries:
//        +0 id u8 | +1 shape u8 (0 sphere, 1 cylinder, 2 box) | +2 reserved u16 | +4 reserved u32
//        +8 p_WO f32[3] [m] | +20 v_WO f32[3] [m/s] | +32 size f32[3] [m] | +44 reserved u32
inline constexpr std::size_t kObstacleHeaderBytes = 24;
inline constexpr std::size_t kObstacleEntryBytes = 48;
inline constexpr std::size_t kObstacleDatagramMax = kObstacleHeaderBytes + kObstacleEntryBytes * core::kMaxObstacles;
inline constexpr std::uint8_t kObstacleVersion = 1;

/// Encodes a set; returns the datagram size. @rt safe
std::size_t EncodeObstacles(const core::ObstacleSet& set, std::uint32_t seq, std::uint8_t* out) noexcept;
/// Decodes a datagram; false for a wrong magic, version, size, count or shape. @rt safe
bool DecodeObstacles(const std::uint8_t* in, std::size_t n, core::ObstacleSet* set, std::uint32_t* seq) noexcept;

}  // namespace strider::hal::udp
