// SPDX-License-Identifier: MIT
// Obstacle datagram codec and the UDP receiver/sender on the loopback interface.
#include "hal/udp_obstacles/udp_obstacle_source.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <string>

#include "control/core/status.hpp"

namespace strider::hal::udp {
namespace {

// Little-endian field access independent of the host's byte order.
void PutU32(std::uint32_t v, std::uint8_t* p) noexcept {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint32_t GetU32(const std::uint8_t* p) noexcept {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= std::uint32_t{p[i]} << (8 * i);
  return v;
}
void PutF32(double x, std::uint8_t* p) noexcept {
  const float f = static_cast<float>(x);
  std::uint32_t u = 0;
  std::memcpy(&u, &f, sizeof u);
  PutU32(u, p);
}
double GetF32(const std::uint8_t* p) noexcept {
  const std::uint32_t u = GetU32(p);
  float f = 0.0f;
  std::memcpy(&f, &u, sizeof f);
  return static_cast<double>(f);
}
void PutF64(double x, std::uint8_t* p) noexcept {
  std::uint64_t u = 0;
  std::memcpy(&u, &x, sizeof u);
  PutU32(static_cast<std::uint32_t>(u), p);
  PutU32(static_cast<std::uint32_t>(u >> 32), p + 4);
}
double GetF64(const std::uint8_t* p) noexcept {
  const std::uint64_t u = std::uint64_t{GetU32(p)} | (std::uint64_t{GetU32(p + 4)} << 32);
  double x = 0.0;
  std::memcpy(&x, &u, sizeof x);
  return x;
}

sockaddr_in Loopback(int port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return a;
}

}  // namespace

std::size_t EncodeObstacles(const core::ObstacleSet& set, std::uint32_t seq, std::uint8_t* out) noexcept {
  const int count = set.count < 0 ? 0 : (set.count > core::kMaxObstacles ? core::kMaxObstacles : set.count);
  std::memset(out, 0, kObstacleHeaderBytes + kObstacleEntryBytes * static_cast<std::size_t>(count));
  std::memcpy(out, "STOB", 4);
  out[4] = kObstacleVersion;
  out[5] = static_cast<std::uint8_t>(count);
  PutU32(seq, out + 8);
  PutF64(set.t, out + 16);
  for (int i = 0; i < count; ++i) {
    const core::ObstacleState& o = set.obstacle[static_cast<std::size_t>(i)];
    std::uint8_t* e = out + kObstacleHeaderBytes + kObstacleEntryBytes * static_cast<std::size_t>(i);
    e[0] = o.id;
    e[1] = static_cast<std::uint8_t>(o.shape);
    for (int k = 0; k < 3; ++k) {
      PutF32(o.p_WO(k), e + 8 + 4 * k);
      PutF32(o.v_WO(k), e + 20 + 4 * k);
      PutF32(o.size(k), e + 32 + 4 * k);
    }
  }
  return kObstacleHeaderBytes + kObstacleEntryBytes * static_cast<std::size_t>(count);
}

bool DecodeObstacles(const std::uint8_t* in, std::size_t n, core::ObstacleSet* set, std::uint32_t* seq) noexcept {
  if (n < kObstacleHeaderBytes || std::memcmp(in, "STOB", 4) != 0 || in[4] != kObstacleVersion) return false;
  const int count = in[5];
  if (count > core::kMaxObstacles || n != kObstacleHeaderBytes + kObstacleEntryBytes * static_cast<std::size_t>(count))
    return false;
  core::ObstacleSet s;
  s.t = GetF64(in + 16);
  if (!std::isfinite(s.t)) return false;
  s.count = count;
  for (int i = 0; i < count; ++i) {
    const std::uint8_t* e = in + kObstacleHeaderBytes + kObstacleEntryBytes * static_cast<std::size_t>(i);
    core::ObstacleState& o = s.obstacle[static_cast<std::size_t>(i)];
    if (e[1] > static_cast<std::uint8_t>(core::ShapeType::kBox)) return false;
    o.id = e[0];
    o.shape = static_cast<core::ShapeType>(e[1]);
    for (int k = 0; k < 3; ++k) {
      o.p_WO(k) = GetF32(e + 8 + 4 * k);
      o.v_WO(k) = GetF32(e + 20 + 4 * k);
      o.size(k) = GetF32(e + 32 + 4 * k);
    }
    if (!o.p_WO.allFinite() || !o.v_WO.allFinite() || !o.size.allFinite()) return false;
  }
  *set = s;
  if (seq != nullptr) *seq = GetU32(in + 8);
  return true;
}

UdpObstacleSource::UdpObstacleSource(int port) : port_(port) {
  if (port < 1 || port > 65535) throw core::ConfigError("--obstacle-port " + std::to_string(port) + " is out of range [1, 65535]");
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw core::ConfigError(std::string("obstacle input: socket(AF_INET, SOCK_DGRAM) failed: ") + std::strerror(errno));
  const sockaddr_in a = Loopback(port);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) < 0) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    throw core::ConfigError("obstacle input: cannot bind 127.0.0.1:" + std::to_string(port) + ": " + std::strerror(e));
  }
}

UdpObstacleSource::~UdpObstacleSource() {
  if (fd_ >= 0) ::close(fd_);
}

core::Status UdpObstacleSource::Read(core::ObstacleSet* out) noexcept {
  bool fresh = false;
  for (int k = 0; k < 64; ++k) {
    std::uint8_t buf[kObstacleDatagramMax + 1];
    const ssize_t r = ::recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
    if (r < 0) break;
    core::ObstacleSet s;
    std::uint32_t seq = 0;
    if (!DecodeObstacles(buf, static_cast<std::size_t>(r), &s, &seq)) {
      ++rejected_;
      continue;
    }
    // Sequence numbers increase; an older datagram (reordered) is dropped. Wrap-around is handled by the
    // signed difference.
    if (have_seq_ && static_cast<std::int32_t>(seq - last_seq_) <= 0) {
      ++rejected_;
      continue;
    }
    have_seq_ = true;
    last_seq_ = seq;
    *out = s;
    ++received_;
    fresh = true;
  }
  return fresh ? core::Status::kOk : core::Status::kWouldBlock;
}

UdpObstacleSender::UdpObstacleSender(int port) {
  if (port < 1 || port > 65535) throw core::ConfigError("--obstacle-port " + std::to_string(port) + " is out of range [1, 65535]");
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw core::ConfigError(std::string("obstacle output: socket failed: ") + std::strerror(errno));
  const sockaddr_in a = Loopback(port);
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) < 0) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    throw core::ConfigError("obstacle output: cannot address 127.0.0.1:" + std::to_string(port) + ": " + std::strerror(e));
  }
}

UdpObstacleSender::~UdpObstacleSender() {
  if (fd_ >= 0) ::close(fd_);
}

bool UdpObstacleSender::Send(const core::ObstacleSet& set) noexcept {
  std::uint8_t buf[kObstacleDatagramMax];
  const std::size_t n = EncodeObstacles(set, ++seq_, buf);
  // ECONNREFUSED (nobody listening yet) and EAGAIN are not errors for a best-effort publisher.
  return ::send(fd_, buf, n, MSG_DONTWAIT | MSG_NOSIGNAL) == static_cast<ssize_t>(n);
}

}  // namespace strider::hal::udp
