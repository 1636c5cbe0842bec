// SPDX-License-Identifier: MIT
// The CAN bus topology of the robot (interfaces, bitrates, FD, the drivers on each bus with their ids, register
// ranges and transmissions, the IMU node), its validation and the worst-case bus-load check of PROTOCOL.md §6.
// The YAML reader lives in firmware/loaders/can_topology_file.hpp (file parsing belongs to the composition root).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "control/core/robot_description.hpp"
#include "hal/socketcan/codec.hpp"

namespace strider::hal::socketcan {

inline constexpr int kMaxBuses = 8;
inline constexpr int kMaxJointsPerBus = 16;
inline constexpr double kMaxBusLoad = 0.70;  ///< topologies above this worst-case load are refused

/// One joint driver on a bus.
struct JointSpec {
  std::string name;         ///< URDF name of the actuated joint (knee: *_knee_fe_jd)
  int actuated = -1;        ///< index in core::kActuatedJoint order
  std::uint32_t node = 0;   ///< driver node id 1..0x7F: command id = node, reply id = 0x100 + node
  double ratio = 1.0;       ///< actuator angle / joint angle (DRACO3's knee: 2)
  DriverRanges ranges;      ///< register ranges, actuator units
  double damping_kd = 1.0;  ///< kd of the driver's own timeout damping [N m s/rad], actuator units
};

struct BusSpec {
  std::string interface;            ///< can0 .. (vcan0 .. under test)
  double bitrate = 1e6;             ///< nominal (arbitration) bit rate [bit/s]
  double data_bitrate = 5e6;        ///< CAN FD data-phase bit rate [bit/s] (BRS when above bitrate)
  bool fd = true;                   ///< CAN FD frames (the 8-byte payloads ride in FD frames)
  std::vector<JointSpec> joints;
  bool brs() const noexcept { return fd && data_bitrate > bitrate; }
};

struct ImuSpec {
  int bus = -1;                     ///< index into Topology::buses
  std::uint32_t base_id = kDefaultImuBaseId;
  ImuRanges ranges;
};

struct Topology {
  std::string origin;                ///< file it came from (messages)
  std::vector<BusSpec> buses;
  ImuSpec imu;
  double command_timeout_ms = 20.0;  ///< driver-side command watchdog: no command for this long -> damping
};

/// Worst-case duration of one frame with an n-byte payload on the wire [us] (PROTOCOL.md §6): classic
/// 55 + 10 n bits at the bitrate; CAN FD (the worst case of can-utils' canbusload) 1.25 (29 + crc + 8 n) bits, of
/// which 1.25 (6 + crc + 8 n) run at the data bitrate when BRS is on (crc = 17 bits up to 16 bytes, 21 above).
double FrameTimeUs(const BusSpec& bus, int payload_bytes) noexcept;

struct BusLoad {
  std::string interface;
  int joints = 0;
  int frames_per_cycle = 0;
  double busy_us_per_cycle = 0.0;  ///< worst-case wire time of one control cycle [us]
  double load = 0.0;               ///< busy time / period (1.0 = 100 %)
};

/// Per-bus worst-case load at the loop rate: per joint one 8-byte command and one 8-byte reply, plus the IMU frames.
std::vector<BusLoad> ComputeBusLoads(const Topology& t, double rate_hz);

/// One line per bus: "can0: 6 joints, 12 frames, 606 us per 1000 us cycle = 60.6 %".
std::string DescribeLoads(const std::vector<BusLoad>& loads, double rate_hz);

/// Refuses a topology whose worst-case load exceeds `limit` on any bus.
/// @throws core::ConfigError naming the bus and giving the figure. @rt init-only
void CheckBusLoad(const Topology& t, double rate_hz, double limit = kMaxBusLoad);

/// Structural checks: 1..kMaxBuses buses with unique interface names, every actuated joint exactly once, node ids
/// unique per bus and in 1..0x7F, at most kMaxJointsPerBus per bus, ranges with min < max, kp/kd ranges starting at
/// 0 or above, positive ratio and damping, IMU on a bus with ids free of the reply ids, positive bitrates.
/// @throws core::ConfigError naming the field. @rt init-only
void ValidateTopology(const Topology& t);

/// Checks the ranges against the robot: the position range must cover the joint limits +-0.1 rad (so a driver past
/// its limit is seen), the velocity range 1.1 x the velocity limit, the torque range the effort limit (all mapped
/// through the ratio). @throws core::ConfigError naming joint, field and the required interval. @rt init-only
void ValidateAgainstRobot(const Topology& t, const core::RobotDescription& desc);

/// Checks that impedance gains (joint side) fit the drivers' kp/kd ranges. `what` names the gain set in messages.
/// @throws core::ConfigError naming joint and gain. @rt init-only
void ValidateGains(const Topology& t, const core::ActuatedVector& kp, const core::ActuatedVector& kd,
                   const std::string& what);

/// Index of the bus with this interface name, or -1.
int FindBus(const Topology& t, const std::string& interface);

}  // namespace strider::hal::socketcan
