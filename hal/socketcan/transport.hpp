// SPDX-License-Identifier: MIT
// The transport seam: one bus as a non-blocking frame pipe. SocketCanTransport is a raw AF_CAN socket with kernel
// filters; SeqPacketTransport is one end of socketpair(AF_UNIX, SOCK_SEQPACKET) carrying the same 16/72-byte
// frames, with the filters emulated in user space (host tests and strider-busim without CAN in the kernel).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "control/core/status.hpp"
#include "hal/socketcan/can_frame.hpp"

namespace strider::hal::socketcan {

inline constexpr std::size_t kMaxFilterIds = 64;

/// One CAN bus as seen by the backend. Every call is non-blocking.
class CanTransport {
 public:
  virtual ~CanTransport() = default;
  /// Queues one frame. kOk; kWouldBlock when the socket (or the device queue: ENOBUFS) is full, the frame was not
  /// sent and the caller counts it; kInvalidInput for a frame that cannot be represented; kIoError otherwise
  /// (last_errno()). @rt safe
  virtual core::Status Send(const CanFrame& f) noexcept = 0;
  /// Takes one received frame that passed the filters. kOk; kWouldBlock when nothing is pending; kInvalidInput for
  /// a message of the wrong size (consumed, the caller counts it); kIoError when the transport failed or the peer
  /// closed (last_errno()). @rt safe
  virtual core::Status Receive(CanFrame* f) noexcept = 0;
  /// Receive filter: standard data frames with exactly these ids, and error frames whose class bits intersect
  /// error_mask. @throws core::ConfigError. @rt init-only
  virtual void SetFilters(const std::uint32_t* ids, std::size_t n, std::uint32_t error_mask) = 0;
  /// The descriptor to poll() for input.
  virtual int fd() const noexcept = 0;
  /// Frames dropped by a user-space filter (always 0 with kernel filters).
  virtual std::uint64_t filtered() const noexcept { return 0; }
  /// Whether this transport carries CAN FD (72-byte) frames.
  virtual bool fd_frames() const noexcept = 0;
  int last_errno() const noexcept { return last_errno_; }
  const std::string& name() const noexcept { return name_; }

 protected:
  std::string name_;
  int last_errno_ = 0;
};

/// Raw AF_CAN socket bound to one interface, O_NONBLOCK, loopback on and own messages off (the kernel defaults).
class SocketCanTransport final : public CanTransport {
 public:
  /// Opens and binds the socket. With `fd` the socket accepts CAN FD frames (CAN_RAW_FD_FRAMES) and the interface
  /// must have the FD MTU (72). @throws core::ConfigError naming the interface and the cause. @rt init-only
  SocketCanTransport(const std::string& interface, bool fd);
  ~SocketCanTransport() override;
  SocketCanTransport(const SocketCanTransport&) = delete;
  SocketCanTransport& operator=(const SocketCanTransport&) = delete;

  core::Status Send(const CanFrame& f) noexcept override;
  core::Status Receive(CanFrame* f) noexcept override;
  void SetFilters(const std::uint32_t* ids, std::size_t n, std::uint32_t error_mask) override;
  int fd() const noexcept override { return fd_; }
  bool fd_frames() const noexcept override { return fd_mode_; }

 private:
  int fd_ = -1;
  bool fd_mode_ = false;
};

/// One end of a socketpair(AF_UNIX, SOCK_SEQPACKET): each message is one 16- or 72-byte frame image.
class SeqPacketTransport final : public CanTransport {
 public:
  /// Takes ownership of `fd` and makes it non-blocking. `fd_frames`: send FD frames as 72-byte images.
  /// @throws core::ConfigError when fd is not a SOCK_SEQPACKET socket. @rt init-only
  SeqPacketTransport(int fd, std::string name, bool fd_frames);
  ~SeqPacketTransport() override;
  SeqPacketTransport(const SeqPacketTransport&) = delete;
  SeqPacketTransport& operator=(const SeqPacketTransport&) = delete;

  core::Status Send(const CanFrame& f) noexcept override;
  core::Status Receive(CanFrame* f) noexcept override;
  void SetFilters(const std::uint32_t* ids, std::size_t n, std::uint32_t error_mask) override;
  int fd() const noexcept override { return fd_; }
  bool fd_frames() const noexcept override { return fd_mode_; }
  std::uint64_t filtered() const noexcept override { return filtered_; }

 private:
  bool Passes(const CanFrame& f) const noexcept;
  int fd_ = -1;
  bool fd_mode_ = false;
  bool filters_set_ = false;  // before SetFilters everything passes
  std::array<std::uint32_t, kMaxFilterIds> ids_{};
  std::size_t num_ids_ = 0;
  std::uint32_t error_mask_ = 0;
  std::uint64_t filtered_ = 0;
};

/// Creates a connected socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC); fds[0] and fds[1] are its ends.
/// @throws core::ConfigError. @rt init-only
void MakeSeqPacketPair(int fds[2]);

}  // namespace strider::hal::socketcan
