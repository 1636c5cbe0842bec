// SPDX-License-Identifier: MIT
// AF_CAN raw sockets and socketpair frame pipes (kernel ABI details: Documentation/networking/can.rst).
#include "hal/socketcan/transport.hpp"

#include <fcntl.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <vector>

namespace strider::hal::socketcan {
namespace {

std::string Errno(int e) { return std::string(std::strerror(e)); }

bool IsWouldBlock(int e) noexcept { return e == EAGAIN || e == EWOULDBLOCK || e == ENOBUFS; }

}  // namespace

// ---------------------------------------------------------------------------------------------------------------
// AF_CAN
// ---------------------------------------------------------------------------------------------------------------
SocketCanTransport::SocketCanTransport(const std::string& interface, bool fd) : fd_mode_(fd) {
  name_ = interface;
  if (interface.empty() || interface.size() >= IFNAMSIZ)
    throw core::ConfigError("CAN interface '" + interface + "': invalid name");
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0)
    throw core::ConfigError("CAN interface " + interface + ": socket(PF_CAN, SOCK_RAW, CAN_RAW) failed: " +
                            Errno(errno) + (errno == EAFNOSUPPORT ? " (this kernel has no CAN support: load can.ko and can-raw.ko)" : ""));
  const unsigned index = ::if_nametoindex(interface.c_str());
  if (index == 0) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    throw core::ConfigError("CAN interface " + interface + ": no such interface (" + Errno(e) + ")");
  }
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, interface.c_str(), IFNAMSIZ - 1);
  if (::ioctl(fd_, SIOCGIFMTU, &ifr) < 0) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    throw core::ConfigError("CAN interface " + interface + ": SIOCGIFMTU failed: " + Errno(e));
  }
  if (fd && ifr.ifr_mtu != static_cast<int>(CANFD_MTU)) {
    ::close(fd_);
    fd_ = -1;
    throw core::ConfigError("CAN interface " + interface + " has MTU " + std::to_string(ifr.ifr_mtu) +
                            ": the topology asks for CAN FD, which needs MTU 72 (ip link set " + interface +
                            " mtu 72, or 'fd on' for a real controller)");
  }
  if (fd) {
    const int on = 1;
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) < 0) {
      const int e = errno;
      ::close(fd_);
      fd_ = -1;
      throw core::ConfigError("CAN interface " + interface + ": CAN_RAW_FD_FRAMES refused: " + Errno(e));
    }
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    throw core::ConfigError("CAN interface " + interface + ": bind failed: " + Errno(e));
  }
}

SocketCanTransport::~SocketCanTransport() {
  if (fd_ >= 0) ::close(fd_);
}

core::Status SocketCanTransport::Send(const CanFrame& f) noexcept {
  std::uint8_t buf[kFdMtu];
  if (f.fd && !fd_mode_) return core::Status::kInvalidInput;
  const std::size_t n = ToWire(f, buf);
  if (n == 0) return core::Status::kInvalidInput;
  const ssize_t w = ::send(fd_, buf, n, MSG_DONTWAIT);
  if (w == static_cast<ssize_t>(n)) return core::Status::kOk;
  last_errno_ = w < 0 ? errno : EMSGSIZE;
  return IsWouldBlock(last_errno_) ? core::Status::kWouldBlock : core::Status::kIoError;
}

core::Status SocketCanTransport::Receive(CanFrame* f) noexcept {
  std::uint8_t buf[kFdMtu];
  const ssize_t r = ::recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
  if (r < 0) {
    last_errno_ = errno;
    if (last_errno_ == EAGAIN || last_errno_ == EWOULDBLOCK) return core::Status::kWouldBlock;
    return core::Status::kIoError;
  }
  return FromWire(buf, static_cast<std::size_t>(r), f) ? core::Status::kOk : core::Status::kInvalidInput;
}

void SocketCanTransport::SetFilters(const std::uint32_t* ids, std::size_t n, std::uint32_t error_mask) {
  // Exact single-id filters: the mask includes the EFF and RTR flags, which also puts them on the kernel's fast path.
  std::vector<can_filter> filters(n);
  for (std::size_t i = 0; i < n; ++i) {
    filters[i].can_id = ids[i] & CAN_SFF_MASK;
    filters[i].can_mask = CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_SFF_MASK;
  }
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, n ? filters.data() : nullptr,
                   static_cast<socklen_t>(n * sizeof(can_filter))) < 0)
    throw core::ConfigError("CAN interface " + name_ + ": CAN_RAW_FILTER refused: " + Errno(errno));
  const can_err_mask_t mask = error_mask;
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask) < 0)
    throw core::ConfigError("CAN interface " + name_ + ": CAN_RAW_ERR_FILTER refused: " + Errno(errno));
}

// ---------------------------------------------------------------------------------------------------------------
// socketpair(AF_UNIX, SOCK_SEQPACKET)
// ---------------------------------------------------------------------------------------------------------------
SeqPacketTransport::SeqPacketTransport(int fd, std::string name, bool fd_frames) : fd_(fd), fd_mode_(fd_frames) {
  name_ = std::move(name);
  int type = 0;
  socklen_t len = sizeof type;
  if (fd < 0 || ::getsockopt(fd, SOL_SOCKET, SO_TYPE, &type, &len) < 0 || type != SOCK_SEQPACKET)
    throw core::ConfigError(name_ + ": file descriptor " + std::to_string(fd) +
                            " is not a SOCK_SEQPACKET socket (expected one end of socketpair(AF_UNIX, SOCK_SEQPACKET))");
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) < 0)
    throw core::ConfigError(name_ + ": cannot make descriptor " + std::to_string(fd) + " non-blocking: " +
                            Errno(errno));
}

SeqPacketTransport::~SeqPacketTransport() {
  if (fd_ >= 0) ::close(fd_);
}

core::Status SeqPacketTransport::Send(const CanFrame& f) noexcept {
  std::uint8_t buf[kFdMtu];
  if (f.fd && !fd_mode_) return core::Status::kInvalidInput;
  const std::size_t n = ToWire(f, buf);
  if (n == 0) return core::Status::kInvalidInput;
  const ssize_t w = ::send(fd_, buf, n, MSG_DONTWAIT | MSG_NOSIGNAL);
  if (w == static_cast<ssize_t>(n)) return core::Status::kOk;
  last_errno_ = w < 0 ? errno : EMSGSIZE;
  return IsWouldBlock(last_errno_) ? core::Status::kWouldBlock : core::Status::kIoError;
}

bool SeqPacketTransport::Passes(const CanFrame& f) const noexcept {
  if (!filters_set_) return true;
  if (f.is_error()) return (f.id & CAN_ERR_MASK & error_mask_) != 0;
  if (f.is_extended() || f.is_rtr()) return false;
  for (std::size_t i = 0; i < num_ids_; ++i)
    if (ids_[i] == f.std_id()) return true;
  return false;
}

core::Status SeqPacketTransport::Receive(CanFrame* f) noexcept {
  // Bounded: at most kMaxFilterIds filtered messages are skipped per call.
  for (std::size_t k = 0; k < kMaxFilterIds; ++k) {
    std::uint8_t buf[kFdMtu];
    const ssize_t r = ::recv(fd_, buf, sizeof buf, MSG_DONTWAIT | MSG_TRUNC);
    if (r < 0) {
      last_errno_ = errno;
      if (last_errno_ == EAGAIN || last_errno_ == EWOULDBLOCK) return core::Status::kWouldBlock;
      return core::Status::kIoError;
    }
    if (r == 0) {  // peer closed its end
      last_errno_ = EPIPE;
      return core::Status::kIoError;
    }
    if (static_cast<std::size_t>(r) > sizeof buf || !FromWire(buf, static_cast<std::size_t>(r), f))
      return core::Status::kInvalidInput;
    if (Passes(*f)) return core::Status::kOk;
    ++filtered_;
  }
  return core::Status::kWouldBlock;
}

void SeqPacketTransport::SetFilters(const std::uint32_t* ids, std::size_t n, std::uint32_t error_mask) {
  if (n > kMaxFilterIds)
    throw core::ConfigError(name_ + ": at most " + std::to_string(kMaxFilterIds) + " filter ids");
  num_ids_ = n;
  for (std::size_t i = 0; i < n; ++i) ids_[i] = ids[i] & CAN_SFF_MASK;
  error_mask_ = error_mask;
  filters_set_ = true;
}

void MakeSeqPacketPair(int fds[2]) {
  if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, fds) < 0)
    throw core::ConfigError("socketpair(AF_UNIX, SOCK_SEQPACKET) failed: " + Errno(errno));
}

}  // namespace strider::hal::socketcan
