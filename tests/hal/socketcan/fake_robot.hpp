// SPDX-License-Identifier: MIT
// Test support: the driver side of the CAN buses without physics. Emulated drivers (tools/busim's DriverEmulator)
// on the far ends of socketpairs answer every frame at once, MIT style, with joint states the test sets.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "hal/socketcan/codec.hpp"
#include "hal/socketcan/socketcan_joint_bus.hpp"
#include "hal/socketcan/topology.hpp"
#include "hal/socketcan/transport.hpp"
#include "tools/busim/driver_emulator.hpp"

namespace strider::test {

namespace sc = hal::socketcan;

class FakeRobot {
 public:
  /// Creates one socketpair per bus; attaches the host ends to `host` and keeps the driver ends.
  FakeRobot(const sc::Topology& t, sc::SocketCanJointBus* host) : topo_(t) {
    for (std::size_t b = 0; b < t.buses.size(); ++b) {
      int fds[2];
      sc::MakeSeqPacketPair(fds);
      host->Attach(static_cast<int>(b), std::make_unique<sc::SeqPacketTransport>(fds[0], t.buses[b].interface,
                                                                                 t.buses[b].fd));
      ends_.push_back(std::make_unique<sc::SeqPacketTransport>(fds[1], "driver-" + t.buses[b].interface,
                                                               t.buses[b].fd));
      for (const auto& j : t.buses[b].joints) {
        drivers_[static_cast<std::size_t>(j.actuated)].Configure(j, t.command_timeout_ms * 1e-3);
        bus_of_[static_cast<std::size_t>(j.actuated)] = static_cast<int>(b);
      }
    }
    for (auto& m : state_) m = core::JointMeasurement{};
  }

  /// Answers every pending frame (bounded). Returns the number of impedance commands seen. Allocation-free.
  int Serve() {
    int commands = 0;
    for (std::size_t b = 0; b < ends_.size(); ++b) {
      for (int k = 0; k < 256; ++k) {
        sc::CanFrame f;
        if (ends_[b]->Receive(&f) != core::Status::kOk) break;
        ++frames_seen_;
        int a = -1;
        for (const auto& j : topo_.buses[b].joints)
          if (sc::CommandId(j.node) == f.std_id()) a = j.actuated;
        if (a < 0) continue;
        const auto ai = static_cast<std::size_t>(a);
        const auto rx = drivers_[ai].OnFrame(f, state_[ai]);
        if (rx == busim::DriverEmulator::Rx::kMalformed) continue;
        if (rx == busim::DriverEmulator::Rx::kImpedance) {
          ++commands;
          last_[ai] = f;
        }
        if (silent_[ai]) continue;
        Reply(a);
      }
    }
    return commands;
  }

  /// Sends the reply of joint a now.
  void Reply(int a) {
    const auto ai = static_cast<std::size_t>(a);
    const auto b = static_cast<std::size_t>(bus_of_[ai]);
    (void)ends_[b]->Send(drivers_[ai].MakeReply(state_[ai], topo_.buses[b].fd, topo_.buses[b].brs(), flags_[ai]));
  }
  /// Sends one IMU sample on the IMU bus.
  void SendImu(const core::ImuSample& s) {
    sc::CanFrame f[3];
    const auto b = static_cast<std::size_t>(topo_.imu.bus);
    const int n = sc::EncodeImu(s, imu_seq_++, topo_.imu.ranges, topo_.imu.base_id, topo_.buses[b].fd,
                                topo_.buses[b].brs(), f);
    for (int i = 0; i < n; ++i) (void)ends_[b]->Send(f[i]);
  }
  /// Sends an arbitrary frame on bus b (error frames, junk).
  void SendRaw(int b, const sc::CanFrame& f) { (void)ends_[static_cast<std::size_t>(b)]->Send(f); }
  sc::CanTransport& end(int b) { return *ends_[static_cast<std::size_t>(b)]; }

  core::JointMeasurement& state(int a) { return state_[static_cast<std::size_t>(a)]; }
  void set_silent(int a, bool s) { silent_[static_cast<std::size_t>(a)] = s; }
  void set_flags(int a, std::uint8_t f) { flags_[static_cast<std::size_t>(a)] = f; }
  const busim::DriverEmulator& driver(int a) const { return drivers_[static_cast<std::size_t>(a)]; }
  const sc::CanFrame& last_command(int a) const { return last_[static_cast<std::size_t>(a)]; }
  int bus_of(int a) const { return bus_of_[static_cast<std::size_t>(a)]; }
  std::uint64_t frames_seen() const { return frames_seen_; }

 private:
  const sc::Topology& topo_;
  std::vector<std::unique_ptr<sc::SeqPacketTransport>> ends_;
  std::array<busim::DriverEmulator, core::kNumActuated> drivers_;
  std::array<core::JointMeasurement, core::kNumActuated> state_;
  std::array<sc::CanFrame, core::kNumActuated> last_{};
  std::array<bool, core::kNumActuated> silent_{};
  std::array<std::uint8_t, core::kNumActuated> flags_{};
  std::array<int, core::kNumActuated> bus_of_{};
  std::uint8_t imu_seq_ = 0;
  std::uint64_t frames_seen_ = 0;
};

}  // namespace strider::test
