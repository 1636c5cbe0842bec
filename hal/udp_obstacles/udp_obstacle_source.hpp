// SPDX-License-Identifier: MIT
// hal::ObstacleSource over UDP on 127.0.0.1 (obstacle datagrams of hal/socketcan/PROTOCOL.md §5), and the matching sender used by
// strider-busim. Part of the robot image's backend: perception publishes obstacles the same way on the robot PC.
#pragma once

#include <cstdint>

#include "hal/joint_bus.hpp"
#include "hal/udp_obstacles/obstacle_datagram.hpp"

namespace strider::hal::udp {

/// Non-blocking receiver bound to 127.0.0.1:port. Keeps the newest valid datagram; older sequence numbers and
/// malformed datagrams are counted and dropped.
class UdpObstacleSource final : public hal::ObstacleSource {
 public:
  /// @throws core::ConfigError when the port cannot be bound. @rt init-only
  explicit UdpObstacleSource(int port);
  ~UdpObstacleSource() override;
  UdpObstacleSource(const UdpObstacleSource&) = delete;
  UdpObstacleSource& operator=(const UdpObstacleSource&) = delete;
  /// Drains the socket (bounded); kOk when a newer set arrived, else kWouldBlock (*out untouched). @rt safe
  core::Status Read(core::ObstacleSet* out) noexcept override;
  std::uint64_t received() const noexcept { return received_; }
  std::uint64_t rejected() const noexcept { return rejected_; }
  int port() const noexcept { return port_; }

 private:
  int fd_ = -1;
  int port_ = 0;
  bool have_seq_ = false;
  std::uint32_t last_seq_ = 0;
  std::uint64_t received_ = 0, rejected_ = 0;
};

/// No obstacle input: Read() always returns kWouldBlock (the previous, empty, set stays valid).

/// Sends obstacle datagrams to 127.0.0.1:port (non-blocking; a full socket drops the datagram).
class UdpObstacleSender {
 public:
  /// @throws core::ConfigError. @rt init-only
  explicit UdpObstacleSender(int port);
  ~UdpObstacleSender();
  UdpObstacleSender(const UdpObstacleSender&) = delete;
  UdpObstacleSender& operator=(const UdpObstacleSender&) = delete;
  /// @rt safe
  bool Send(const core::ObstacleSet& set) noexcept;
  std::uint64_t sent() const noexcept { return seq_; }

 private:
  int fd_ = -1;
  std::uint32_t seq_ = 0;
};

}  // namespace strider::hal::udp
