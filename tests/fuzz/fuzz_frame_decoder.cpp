// SPDX-License-Identifier: MIT
// libFuzzer target: arbitrary bytes as received messages. Each input is cut into messages (a length byte, then that
// many bytes) and fed through a socketpair into SocketCanJointBus::Read(), the path every received frame takes
// (wire image parser, dispatch, reply/IMU/error-frame decoders); the pure decoders are also called directly. Checks:
// no crash, no sanitizer report, decoded values finite and inside their ranges.
#include <sys/socket.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <memory>

#include "firmware/loaders/can_topology_file.hpp"
#include "firmware/loaders/urdf_loader.hpp"
#include "hal/socketcan/codec.hpp"
#include "hal/udp_obstacles/obstacle_datagram.hpp"
#include "hal/socketcan/socketcan_joint_bus.hpp"

namespace sc = strider::hal::socketcan;

namespace {

void Require(bool ok) {
  if (!ok) std::abort();
}

struct Harness {
  sc::Topology topo;
  strider::core::RobotDescription desc;
  std::unique_ptr<sc::SocketCanJointBus> bus;
  std::array<int, 5> peer{};
  Harness() {
    topo = strider::firmware::LoadTopologyFile(STRIDER_SOURCE_DIR "/firmware/params/can_topology.yaml");
    desc = strider::config::LoadUrdf(STRIDER_SOURCE_DIR "/firmware/robot/draco3.urdf");
    bus = std::make_unique<sc::SocketCanJointBus>(topo, desc);
    for (std::size_t b = 0; b < topo.buses.size(); ++b) {
      int fds[2];
      sc::MakeSeqPacketPair(fds);
      bus->Attach(static_cast<int>(b), std::make_unique<sc::SeqPacketTransport>(fds[0], "fuzz", true));
      peer[b] = fds[1];
    }
  }
};

void CheckRange(double v, const sc::Range& r) { Require(std::isfinite(v) && v >= r.min - 1e-9 && v <= r.max + 1e-9); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Harness h;
  // 1. Pure decoders on the raw bytes.
  sc::CanFrame f;
  (void)sc::FromWire(data, size, &f);
  const sc::DriverRanges& r = h.topo.buses[0].joints[2].ranges;
  sc::DriverState s;
  if (sc::DecodeReply(data, size, r, data != nullptr && size > 0 ? static_cast<std::uint8_t>(data[0] & 0x7F) : 0, &s) ==
      sc::ReplyStatus::kOk) {
    CheckRange(s.q, r.q);
    CheckRange(s.qd, r.qd);
    CheckRange(s.tau, r.tau);
  }
  sc::DriverCommand c;
  if (sc::DecodeCommand(data, size, r, &c, nullptr) == sc::CommandKind::kImpedance) {
    CheckRange(c.q_des, r.q);
    CheckRange(c.kp, r.kp);
    CheckRange(c.kd, r.kd);
    CheckRange(c.tau_ff, r.tau);
    std::uint8_t again[8];
    (void)sc::EncodeCommand(c, r, again);  // decode -> encode is the identity on the wire
    for (int i = 0; i < 8; ++i) Require(again[i] == data[i]);
  }
  strider::core::ObstacleSet obs;
  if (strider::hal::udp::DecodeObstacles(data, size, &obs, nullptr)) Require(obs.count >= 0 && obs.count <= strider::core::kMaxObstacles);
  // 2. The backend's receive path: messages of arbitrary length on arbitrary buses.
  std::size_t i = 0;
  int sent = 0;
  while (i + 2 <= size && sent < 64) {
    const std::size_t bus = data[i] % h.topo.buses.size();
    const std::size_t len = data[i + 1];
    i += 2;
    const std::size_t n = len < size - i ? len : size - i;
    (void)::send(h.peer[bus], data + i, n, MSG_DONTWAIT);
    i += n;
    ++sent;
  }
  strider::core::JointSample js;
  (void)h.bus->Read(&js);
  for (const auto& b : h.topo.buses)
    for (const auto& j : b.joints) {
      const auto& m = js.joint[static_cast<std::size_t>(j.actuated)];
      Require(std::isfinite(m.q) && std::isfinite(m.qd) && std::isfinite(m.tau));
    }
  strider::core::ImuSample imu;
  if (h.bus->Read(&imu) != strider::core::Status::kNotInitialised)
    Require(imu.quat_WI.allFinite() && imu.w_I.allFinite() && imu.a_I.allFinite());
  strider::core::FaultSet faults;
  h.bus->LatchFaults(0, &faults);
  return 0;
}
