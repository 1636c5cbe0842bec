// SPDX-License-Identifier: MIT
// SocketCanJointBus: the 25 DRACO3 joint drivers and the torso IMU behind one non-blocking transport per bus
// (hal::JointBus and hal::Imu). Start-up probe and enable, per-joint reply-age watchdog, bus error states,
// shutdown through damping; fixed tables, no allocation in Read/Write.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "control/core/fault.hpp"
#include "control/core/robot_description.hpp"
#include "hal/joint_bus.hpp"
#include "hal/socketcan/codec.hpp"
#include "hal/socketcan/topology.hpp"
#include "hal/socketcan/transport.hpp"

namespace strider::hal::socketcan {

/// Controller state of one bus, from its error frames (Documentation/networking/can.rst).
enum class BusState : std::uint8_t { kErrorActive = 0, kWarning = 1, kErrorPassive = 2, kBusOff = 3 };
const char* ToString(BusState s) noexcept;

/// Counters of one bus. Environment events are counted here; faults are latched by LatchFaults().
struct BusStats {
  std::uint64_t tx_frames = 0;       ///< frames queued to the transport
  std::uint64_t tx_would_block = 0;  ///< EAGAIN / ENOBUFS: frame dropped, never waited for
  std::uint64_t tx_errors = 0;       ///< other send failures
  std::uint64_t tx_skipped = 0;      ///< not sent because the bus is off
  std::uint64_t tx_clipped = 0;      ///< commands with a field clipped to its driver's range
  std::uint64_t rx_frames = 0;       ///< frames received (after filtering)
  std::uint64_t rx_replies = 0;      ///< valid state replies
  std::uint64_t rx_imu = 0;          ///< complete IMU samples
  std::uint64_t rx_malformed = 0;    ///< wrong wire size, wrong length for its id, wrong node byte
  std::uint64_t rx_unknown_id = 0;   ///< a data frame no driver or IMU of this bus owns
  std::uint64_t rx_errors = 0;       ///< transport read failures
  std::uint64_t missed_replies = 0;  ///< commands sent before the previous one was answered
  std::uint64_t error_frames = 0;
  std::uint64_t bus_off = 0, error_passive = 0, warning = 0, back_to_active = 0, restarted = 0;
  std::uint64_t tx_timeout = 0, ack_error = 0, overflow = 0, other_errors = 0;
  BusState state = BusState::kErrorActive;
  int last_errno = 0;  ///< errno of the last transport failure
};

struct BackendOptions {
  double probe_timeout_s = 2.0;       ///< start-up: how long to wait for every driver (and the IMU) to answer
  double probe_retry_s = 0.1;         ///< resend the probe / enable frames this often while waiting
  double position_margin_rad = 0.05;  ///< start-up: measured q may exceed the URDF limits by this much
  std::uint32_t max_imu_age_cycles = 3;  ///< IMU samples older than this: Read(ImuSample*) -> kTimeout, kImuError
};

/// What Start() found.
struct StartReport {
  bool ok = false;
  std::vector<std::string> silent;        ///< drivers (name, interface, node) that never answered
  std::vector<std::string> out_of_limits; ///< drivers whose first position is outside the joint limits
  std::vector<std::string> not_enabled;   ///< drivers that did not confirm motor mode
  std::vector<std::string> driver_errors; ///< drivers reporting error flags at start-up
  bool imu_silent = false;
  core::FaultId fault = core::FaultId::kNone;  ///< the fault to report (kReplyTimeout, kJointPositionLimit, ...)
  std::string Describe() const;
};

class SocketCanJointBus final : public hal::JointBus, public hal::Imu {
 public:
  /// Builds the tables from a validated topology. @rt init-only
  SocketCanJointBus(const Topology& topology, const core::RobotDescription& desc, const BackendOptions& options = {});
  ~SocketCanJointBus() override;
  SocketCanJointBus(const SocketCanJointBus&) = delete;
  SocketCanJointBus& operator=(const SocketCanJointBus&) = delete;

  /// Hands over the transport of bus `bus` and installs its filters (exactly the reply ids of its drivers, the IMU
  /// ids on the IMU bus, error classes kErrorMask). @throws core::ConfigError. @rt init-only
  void Attach(int bus, std::unique_ptr<CanTransport> transport);
  /// Optional: stamps JointSample::t and ImuSample::t with this clock [s].
  void SetClock(const hal::Clock* clock) noexcept { clock_ = clock; }

  /// Start-up: probe every driver (a disable frame, which every driver answers with its state), wait for all of them
  /// and for one IMU sample, check the positions against the joint limits, then Enable(). Blocks up to
  /// probe_timeout_s per phase. @rt init-only
  StartReport Start();

  /// Drains every bus (non-blocking, bounded), then reports the newest measurement of each joint with
  /// age_cycles = commands sent since its last reply (0: it answered the last command). kIoError while a bus is off
  /// or a transport failed (LatchFaults() names it); kOk otherwise. @rt safe
  core::Status Read(core::JointSample* out) noexcept override;
  /// Encodes and sends one command per joint (knee converted to the actuator, fields clipped to the ranges and
  /// counted). Never blocks: a full queue drops the frame and counts it. kNotInitialised before Enable();
  /// kWouldBlock when a frame was dropped; kIoError for a transport failure. @rt safe
  core::Status Write(const core::JointCommandSet& cmd) noexcept override;
  /// Sends enable frames and waits until every driver confirms motor mode. kTimeout otherwise. @rt init-only
  core::Status Enable() noexcept override;
  /// Sends disable frames and waits (bounded) for the confirmations. @rt init-only
  core::Status Disable() noexcept override;
  /// Newest IMU sample. kNotInitialised before the first one; kTimeout when older than max_imu_age_cycles. @rt safe
  core::Status Read(core::ImuSample* out) noexcept override;

  /// Latches what only the backend can see: kBusOff / kBusErrorPassive (index = bus), kHalReadError for a failed
  /// transport (index = bus, value = errno), kImuError (value = sample age in cycles). @rt safe
  void LatchFaults(std::uint64_t cycle, core::FaultSet* faults) const noexcept;

  /// Bus pacing: blocks in poll() until every driver that answered the previous command has answered the last
  /// one (and the IMU, if it did), or until timeout_ns. Drivers already missing are not waited for. kOk or kTimeout.
  /// @rt safe for a bus-paced loop (it is the loop's sleep)
  core::Status WaitForReplies(std::int64_t timeout_ns) noexcept;

  /// Shutdown: `cycles` damping commands (kp = 0, kd = damping_kd, tau_ff = 0, q_des = measured q) paced by `clock`
  /// at `period_ns`, then Disable(). @rt init-only
  core::Status Shutdown(hal::Clock& clock, std::int64_t period_ns, int cycles, const core::ActuatedVector& damping_kd);

  int num_buses() const noexcept { return num_buses_; }
  const BusStats& stats(int bus) const noexcept { return buses_[static_cast<std::size_t>(bus)].stats; }
  const std::string& interface(int bus) const noexcept { return interfaces_[static_cast<std::size_t>(bus)]; }
  /// "l_hip_ie (can0 id 1)" for messages.
  std::string DescribeJoint(int actuated) const;
  bool enabled() const noexcept { return enabled_; }
  std::uint64_t imu_samples() const noexcept { return imu_samples_; }
  std::uint64_t wait_timeouts() const noexcept { return wait_timeouts_; }

 private:
  struct Slot {
    int bus = -1;
    std::uint8_t node = 0;
    double ratio = 1.0;
    DriverRanges ranges;
    core::JointMeasurement meas;
    std::uint32_t since_reply = 0;  // commands sent since the last reply
    bool expected = false;          // WaitForReplies waits for it
    bool answered = false;          // a reply arrived since the last special frame (start-up)
    bool enabled_reported = false;  // the last reply had the motor-mode bit
    std::uint64_t replies = 0;
  };
  struct Bus {
    std::unique_ptr<CanTransport> transport;
    BusStats stats;
    int num_joints = 0;
    std::array<int, kMaxJointsPerBus> joints{};
    std::array<std::int8_t, kMaxNode + 1> node_to_slot{};  // node -> actuated index, -1: none
    bool fd = false;
    bool brs = false;
    bool transport_failed = false;
  };

  void Drain(int bus) noexcept;
  void Dispatch(int bus, const CanFrame& f) noexcept;
  core::Status SendSpecialToAll(Special s) noexcept;
  bool WaitUntil(double timeout_s, bool (SocketCanJointBus::*done)() const noexcept, double resend_s,
                 Special resend) noexcept;
  bool AllAnswered() const noexcept;
  bool AllEnabled() const noexcept;
  bool AllDisabled() const noexcept;
  bool ImuSeen() const noexcept { return imu_samples_ > 0; }
  void PollAll(int timeout_ms) noexcept;
  double Now() const noexcept;

  int num_buses_ = 0;
  std::array<Bus, kMaxBuses> buses_;
  std::array<std::string, kMaxBuses> interfaces_;
  std::array<Slot, core::kNumActuated> slots_;
  std::array<std::string, core::kNumActuated> names_;
  std::array<double, core::kNumActuated> q_lo_{}, q_hi_{};
  BackendOptions opt_;
  int imu_bus_ = -1;
  std::uint32_t imu_base_id_ = kDefaultImuBaseId;
  ImuAssembler imu_asm_;
  core::ImuSample imu_;
  std::uint64_t imu_samples_ = 0;
  std::uint32_t imu_since_ = 0;  // commands sent since the last IMU sample
  bool imu_expected_ = false;
  bool enabled_ = false;
  const hal::Clock* clock_ = nullptr;
  std::uint64_t wait_timeouts_ = 0;
};

/// Bus-paced clock: time advances by exactly the requested deadline each cycle, and SleepUntil() waits for the
/// drivers' replies instead of the wall clock (the bus paces the loop, as DRACO3's EtherCAT bridge does). Use it
/// when the other end steps its physics per received command set (strider-busim, slow qemu). @rt safe
class BusPacedClock final : public hal::Clock {
 public:
  BusPacedClock(SocketCanJointBus& bus, std::int64_t wait_timeout_ns) noexcept
      : bus_(bus), wait_timeout_ns_(wait_timeout_ns) {}
  std::int64_t now_ns() const noexcept override { return t_ns_; }
  void SleepUntil(std::int64_t t_ns) noexcept override;
  std::uint64_t timeouts() const noexcept { return timeouts_; }

 private:
  SocketCanJointBus& bus_;
  std::int64_t wait_timeout_ns_;
  std::int64_t t_ns_ = 0;
  std::uint64_t timeouts_ = 0;
};

}  // namespace strider::hal::socketcan
