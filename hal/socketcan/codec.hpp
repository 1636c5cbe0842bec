// SPDX-License-Identifier: MIT
// The joint-driver protocol of hal/socketcan/PROTOCOL.md as pure functions: quantisation, the MIT-style impedance
// command, the state reply, the special frames, the knee transmission, the IMU frames and error-frame decoding.
// Shared by the firmware backend and by strider-busim's emulated drivers, so both sides quantise identically.
#pragma once

#include <cstddef>
#include <cstdint>

#include "control/core/messages/joint_io.hpp"
#include "hal/socketcan/can_frame.hpp"

namespace strider::hal::socketcan {

// ---------------------------------------------------------------------------------------------------------------
// Identifiers (11-bit standard frames). Per bus:
//   what                 | CAN id                  | sender -> receiver | payload
//   impedance / special  | node (0x001..0x07F)     | host -> driver     | 8 bytes
//   state reply          | 0x100 + node            | driver -> host     | 8 bytes
//   IMU quaternion / all | imu_base + 0            | IMU -> host        | 8 bytes (classic) / 24 bytes (FD)
//   IMU rate             | imu_base + 1            | IMU -> host        | 8 bytes (classic only)
//   IMU acceleration     | imu_base + 2            | IMU -> host        | 8 bytes (classic only)
// ---------------------------------------------------------------------------------------------------------------
inline constexpr std::uint32_t kMaxNode = 0x7F;
inline constexpr std::uint32_t kReplyIdBase = 0x100;
inline constexpr std::uint32_t kDefaultImuBaseId = 0x180;
constexpr std::uint32_t CommandId(std::uint32_t node) noexcept { return node; }
constexpr std::uint32_t ReplyId(std::uint32_t node) noexcept { return kReplyIdBase + node; }

inline constexpr std::size_t kCommandBytes = 8;
inline constexpr std::size_t kReplyBytes = 8;
inline constexpr int kPositionBits = 16;
inline constexpr int kFieldBits = 12;  ///< velocity, kp, kd, torque

/// A linear range [min, max] of one field, in actuator units.
struct Range {
  double min = 0.0;
  double max = 0.0;
  double span() const noexcept { return max - min; }
};

/// The register set of one driver: the ranges its frames are scaled to (actuator side: the knee actuator measures
/// the total knee angle). Units: q [rad], qd [rad/s], kp [N m/rad], kd [N m s/rad], tau [N m].
struct DriverRanges {
  Range q;
  Range qd;
  Range kp;
  Range kd;
  Range tau;
};

/// Impedance command in actuator units: tau = tau_ff + kp (q_des - q) + kd (qd_des - qd) at the actuator.
struct DriverCommand {
  double q_des = 0.0;
  double qd_des = 0.0;
  double kp = 0.0;
  double kd = 0.0;
  double tau_ff = 0.0;
};

/// Driver state in actuator units, as carried by the reply.
struct DriverState {
  double q = 0.0;    ///< [rad]
  double qd = 0.0;   ///< [rad/s]
  double tau = 0.0;  ///< [N m]
  double temperature_c = 0.0;  ///< [deg C], -40..215 in 1 deg C steps
  std::uint8_t error_flags = 0;  ///< DriverError bits
  bool enabled = false;          ///< motor (impedance) mode
};

/// Error byte of the reply (byte 7). Bits 0-4 come from the driver; bits 5-6 are never sent by a driver and are set
/// by the host backend in JointMeasurement::error_flags (PROTOCOL.md §3).
enum class DriverError : std::uint8_t {
  kOverTemperature = 0x01,
  kOverCurrent = 0x02,
  kEncoder = 0x04,
  kSupply = 0x08,           ///< under/over-voltage
  kCommandTimeout = 0x10,   ///< the driver's command watchdog dropped it to damping (latched until enable)
  kHostRangeRail = 0x20,    ///< host: a reply field sat at its range rail (the value was clipped)
  kHostNotEnabled = 0x40,   ///< host: the driver reports it left motor mode while the host commands it
};
constexpr std::uint8_t Bit(DriverError e) noexcept { return static_cast<std::uint8_t>(e); }

/// Bits of EncodeCommand's return value: which fields were clipped to their range (or were not finite).
enum class ClampBit : std::uint8_t { kQ = 0x01, kQd = 0x02, kKp = 0x04, kKd = 0x08, kTau = 0x10 };

/// Special commands (MIT convention: 0xFF x 7 followed by this byte, on the command id).
enum class Special : std::uint8_t { kNone = 0, kEnable = 0xFC, kDisable = 0xFD, kSetZero = 0xFE };

// ---------------------------------------------------------------------------------------------------------------
// Quantisation (PROTOCOL.md §2), identical on both sides:
//   raw = floor((x - min) * (2^bits - 1) / (max - min) + 0.5), clipped to [0, 2^bits - 1]
//   x   = min + raw * (max - min) / (2^bits - 1)
// so min and max are exact and the round-trip error inside the range is at most half a step.
// ---------------------------------------------------------------------------------------------------------------

/// @param clipped set when x was outside [min, max] or not finite (non-finite x encodes 0 clipped to the range).
/// @rt safe
std::uint32_t Quantise(double x, Range r, int bits, bool* clipped) noexcept;
/// @rt safe
double Dequantise(std::uint32_t raw, Range r, int bits) noexcept;
/// Half a quantisation step of a field [its unit].
double HalfStep(Range r, int bits) noexcept;

/// Encodes an impedance command into 8 bytes. Returns the ClampBit mask of clipped fields. If the first seven bytes
/// would all be 0xFF (a special frame), kd is lowered by one step. @rt safe
std::uint8_t EncodeCommand(const DriverCommand& c, const DriverRanges& r, std::uint8_t out[kCommandBytes]) noexcept;

/// What a driver received on its command id.
enum class CommandKind : std::uint8_t { kImpedance, kSpecial, kMalformed };
/// Decodes a frame payload received on a command id (driver side). kMalformed: length != 8 or 0xFF x 7 followed by an
/// unknown byte. @rt safe
CommandKind DecodeCommand(const std::uint8_t* data, std::size_t len, const DriverRanges& r, DriverCommand* cmd,
                          Special* special) noexcept;

/// Writes a special frame's 8 bytes. @rt safe
void EncodeSpecial(Special s, std::uint8_t out[kCommandBytes]) noexcept;

/// Encodes the reply of driver `node`. Returns the ClampBit mask (kQ, kQd, kTau) of clipped fields. @rt safe
std::uint8_t EncodeReply(const DriverState& s, const DriverRanges& r, std::uint8_t node,
                         std::uint8_t out[kReplyBytes]) noexcept;

enum class ReplyStatus : std::uint8_t { kOk, kWrongLength, kWrongNode };
/// Decodes a reply payload; `rail` (optional) gets the ClampBit mask of fields at a range rail (raw 0 or full
/// scale). @rt safe
ReplyStatus DecodeReply(const std::uint8_t* data, std::size_t len, const DriverRanges& r, std::uint8_t expected_node,
                        DriverState* s, std::uint8_t* rail = nullptr) noexcept;

// ---------------------------------------------------------------------------------------------------------------
// Transmission: the actuator angle is `ratio` times the joint angle (DRACO3's rolling knee: the actuator measures
// the total angle 2 q_jd, so ratio = 2). Power conservation fixes the rest:
//   q_a = r q, qd_a = r qd, tau_a = tau / r, kp_a = kp / r^2, kd_a = kd / r^2 (the same impedance seen at the joint).
// ---------------------------------------------------------------------------------------------------------------

/// Joint-side command (controller units) -> actuator command. @rt safe
DriverCommand ToActuator(const core::JointCommand& joint, double ratio) noexcept;
/// Actuator command -> joint-side command (the emulated driver hands it to the simulated joint). @rt safe
core::JointCommand ToJoint(const DriverCommand& act, double ratio) noexcept;
/// Actuator state -> joint measurement (q, qd, tau, temperature, error flags; age untouched). @rt safe
void ToJointMeasurement(const DriverState& act, double ratio, core::JointMeasurement* m) noexcept;
/// Joint measurement -> actuator state (the emulated driver's encoder view). @rt safe
DriverState ToActuatorState(const core::JointMeasurement& m, double ratio) noexcept;

// ---------------------------------------------------------------------------------------------------------------
// IMU node (PROTOCOL.md §4): int16 big-endian fields, value = raw * scale / 32767.
// ---------------------------------------------------------------------------------------------------------------
struct ImuRanges {
  double rate_rad_s = 34.9;     ///< full scale of each angular-rate axis [rad/s] (2000 deg/s)
  double accel_m_s2 = 156.9;    ///< full scale of each accelerometer axis [m/s^2] (16 g)
};
inline constexpr std::size_t kImuFdBytes = 24;

/// Encodes one IMU sample: FD -> one 24-byte frame (id base); classic -> three 8-byte frames (base, base+1,
/// base+2). Returns the number of frames written to out[0..2]. @rt safe
int EncodeImu(const core::ImuSample& s, std::uint8_t seq, const ImuRanges& r, std::uint32_t base_id, bool fd,
              bool brs, CanFrame out[3]) noexcept;

/// Reassembles IMU samples from frames (classic: parts A, B, C with equal sequence numbers in B and C; FD: one
/// frame). @rt safe
class ImuAssembler {
 public:
  void Configure(std::uint32_t base_id, const ImuRanges& r) noexcept {
    base_ = base_id;
    ranges_ = r;
    have_ = 0;
  }
  bool Accepts(std::uint32_t std_id) const noexcept { return std_id >= base_ && std_id <= base_ + 2; }
  /// Feeds a frame on an IMU id. Returns 1 when a sample completed (written to *out), 0 when more parts are
  /// needed, -1 for a malformed frame (wrong length for its id).
  int Feed(const CanFrame& f, core::ImuSample* out, std::uint8_t* seq) noexcept;

 private:
  std::uint32_t base_ = kDefaultImuBaseId;
  ImuRanges ranges_;
  std::uint8_t have_ = 0;  // bit 0: A, bit 1: B
  std::uint8_t seq_b_ = 0;
  core::ImuSample partial_;
};

// ---------------------------------------------------------------------------------------------------------------
// Error frames (can_id has CAN_ERR_FLAG; classes in the id, controller details in data[1]; <linux/can/error.h>).
// ---------------------------------------------------------------------------------------------------------------
struct ErrorFrameInfo {
  bool bus_off = false;
  bool error_passive = false;  ///< RX or TX error counter above 127
  bool warning = false;        ///< RX or TX error counter above 96
  bool back_to_active = false;
  bool restarted = false;
  bool tx_timeout = false;
  bool ack_error = false;
  bool overflow = false;  ///< controller RX/TX buffer overflow
  bool other = false;     ///< lost arbitration, protocol, transceiver, bus error
};
/// Error classes the backend subscribes to (CAN_RAW_ERR_FILTER): bus-off, controller state, TX timeout, ACK and
/// restart (not CAN_ERR_BUSERROR, which may flood).
inline constexpr std::uint32_t kErrorMask = CAN_ERR_BUSOFF | CAN_ERR_CRTL | CAN_ERR_TX_TIMEOUT | CAN_ERR_ACK |
                                            CAN_ERR_RESTARTED;
/// @rt safe
ErrorFrameInfo DecodeErrorFrame(const CanFrame& f) noexcept;
/// Builds an error frame of the given classes (can_id bits) and controller byte (data[1]), 8 bytes, classic.
CanFrame MakeErrorFrame(std::uint32_t classes, std::uint8_t controller) noexcept;

}  // namespace strider::hal::socketcan
