// SPDX-License-Identifier: MIT
// One CAN or CAN FD frame as the backend handles it, and its 16/72-byte wire image (struct can_frame /
// struct canfd_frame of <linux/can.h>), which both transports (AF_CAN and socketpair) carry unchanged.
#pragma once

#include <linux/can.h>
#include <linux/can/error.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace strider::hal::socketcan {

inline constexpr std::size_t kClassicMtu = CAN_MTU;  ///< bytes of a struct can_frame on the wire (16)
inline constexpr std::size_t kFdMtu = CANFD_MTU;     ///< bytes of a struct canfd_frame on the wire (72)
inline constexpr std::size_t kMaxClassicLen = CAN_MAX_DLEN;  ///< 8
inline constexpr std::size_t kMaxFdLen = CANFD_MAX_DLEN;     ///< 64

/// A frame: identifier with the kernel's flag bits (CAN_EFF_FLAG, CAN_RTR_FLAG, CAN_ERR_FLAG), payload length in
/// bytes, FD flags (CANFD_BRS, CANFD_ESI) and payload. `fd` selects the 72-byte wire image.
struct CanFrame {
  std::uint32_t id = 0;
  std::uint8_t len = 0;
  std::uint8_t fd_flags = 0;
  bool fd = false;
  std::array<std::uint8_t, kMaxFdLen> data{};

  bool is_error() const noexcept { return (id & CAN_ERR_FLAG) != 0; }
  bool is_extended() const noexcept { return (id & CAN_EFF_FLAG) != 0; }
  bool is_rtr() const noexcept { return (id & CAN_RTR_FLAG) != 0; }
  /// 11-bit identifier (meaningful for standard data frames).
  std::uint32_t std_id() const noexcept { return id & CAN_SFF_MASK; }
};

/// Valid CAN FD payload lengths (0..8, 12, 16, 20, 24, 32, 48, 64).
constexpr bool IsValidFdLength(std::size_t n) noexcept {
  return n <= 8 || n == 12 || n == 16 || n == 20 || n == 24 || n == 32 || n == 48 || n == 64;
}

/// Writes the wire image of `f` into `out` (at least kFdMtu bytes) and returns its size (16 or 72), or 0 when the
/// frame cannot be represented (classic frame longer than 8 bytes, invalid FD length). @rt safe
inline std::size_t ToWire(const CanFrame& f, std::uint8_t* out) noexcept {
  if (!f.fd) {
    if (f.len > kMaxClassicLen) return 0;
    can_frame c{};
    c.can_id = f.id;
    c.len = f.len;
    std::memcpy(c.data, f.data.data(), f.len);
    std::memcpy(out, &c, sizeof c);
    return sizeof c;
  }
  if (!IsValidFdLength(f.len)) return 0;
  canfd_frame c{};
  c.can_id = f.id;
  c.len = f.len;
  c.flags = f.fd_flags;
  std::memcpy(c.data, f.data.data(), f.len);
  std::memcpy(out, &c, sizeof c);
  return sizeof c;
}

/// Parses a wire image of `n` bytes: 16 -> classic, 72 -> FD. Returns false for any other size or an impossible
/// length field. @rt safe
inline bool FromWire(const std::uint8_t* in, std::size_t n, CanFrame* f) noexcept {
  if (n == sizeof(can_frame)) {
    can_frame c;
    std::memcpy(&c, in, sizeof c);
    if (c.len > kMaxClassicLen) return false;
    f->id = c.can_id;
    f->len = c.len;
    f->fd_flags = 0;
    f->fd = false;
    std::memcpy(f->data.data(), c.data, c.len);
    return true;
  }
  if (n == sizeof(canfd_frame)) {
    canfd_frame c;
    std::memcpy(&c, in, sizeof c);
    if (c.len > kMaxFdLen) return false;
    f->id = c.can_id;
    f->len = c.len;
    f->fd_flags = c.flags;
    f->fd = true;
    std::memcpy(f->data.data(), c.data, c.len);
    return true;
  }
  return false;
}

static_assert(sizeof(can_frame) == 16 && sizeof(canfd_frame) == 72, "SocketCAN frame layout");

}  // namespace strider::hal::socketcan
