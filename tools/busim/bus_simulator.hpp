// SPDX-License-Identifier: MIT
// strider-busim's core: the robot seen from the CAN side. The ODE world of DRACO3 behind emulated joint drivers and
// an IMU node, one transport per bus, fault injection, obstacle datagrams over UDP, and bus-paced stepping: the
// physics advances one step per complete command set received, so the firmware's bus paces the loop (slow qemu).
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "hal/socketcan/topology.hpp"
#include "hal/socketcan/transport.hpp"
#include "hal/udp_obstacles/udp_obstacle_source.hpp"
#include "sim_hal/world/world.hpp"
#include "tools/busim/driver_emulator.hpp"
#include "tools/busim/fault_plan.hpp"

namespace strider::busim {

struct BusimConfig {
  double quiet_s = 0.05;       ///< wall time after which an incomplete command set is stepped anyway [s]
  double idle_imu_s = 0.02;    ///< IMU samples of the frozen world this often while no set arrives [s] (wall)
  double idle_exit_s = 30.0;   ///< no frame for this long ends the session [s] (wall)
  double max_sim_s = std::numeric_limits<double>::infinity();  ///< simulated time limit [s]
  std::uint64_t seed = 1;      ///< fault-injection randomness (drops, random corruption)
  int obstacle_port = 0;       ///< UDP port on 127.0.0.1 for obstacle datagrams (0: none)
};

/// What happened, printed as the `STRIDER-BUSIM RESULT` line.
struct BusimResult {
  std::int64_t steps = 0;
  double sim_time_s = 0.0;
  bool fell = false;                ///< base below 0.5 m or torso tilt above 45 deg at any step
  double fell_at_s = -1.0;
  bool fell_under_control = false;  ///< fell while some command had kp > 0 (not during damping)
  std::int64_t last_controlled_step = -1;  ///< last step with an impedance command with kp > 0
  std::int64_t first_damping_step = -1;    ///< first step after control in which every command had kp = 0
  core::Vec3 base_start = core::Vec3::Zero();
  core::Vec3 base_controlled_end = core::Vec3::Zero();  ///< base position at last_controlled_step
  double min_height_controlled = std::numeric_limits<double>::infinity();
  double max_tilt_controlled = 0.0;
  std::uint64_t incomplete_sets = 0;
  std::uint64_t rx_frames = 0, rx_malformed = 0, rx_unknown = 0, rx_dropped = 0, rx_errors = 0;
  std::uint64_t tx_frames = 0, tx_dropped = 0, tx_would_block = 0;
  std::uint64_t replies = 0, imu_samples = 0, obstacle_datagrams = 0, driver_timeouts = 0;
  std::uint64_t enables = 0, disables = 0;
  std::uint64_t rejected_commands = 0;  ///< command sets the world refused (would be a codec bug)
  bool session_over = false;  ///< every reachable driver was disabled after having been enabled
  bool peer_closed = false;
  bool idle_exit = false;
  bool diverged = false;
  bool signalled = false;
};

class BusSimulator {
 public:
  /// The world must be placed (SetState) and is stepped with its configured step. @throws core::ConfigError.
  BusSimulator(const hal::socketcan::Topology& topology, sim::World& world, std::vector<FaultSpec> faults,
               const BusimConfig& config);
  /// Hands over a bus's transport (filters: the command ids of its drivers).
  void Attach(int bus, std::unique_ptr<hal::socketcan::CanTransport> transport);
  /// Serves frames until the session ends (all drivers disabled, peer closed, idle, time limit, signal or a
  /// diverged world). Returns 0, or 1 when the world diverged.
  int Run();
  /// Asks Run() to return (async-signal-safe).
  static void RequestStop() noexcept;

  const BusimResult& result() const noexcept { return res_; }
  const std::vector<FaultSpec>& faults() const noexcept { return faults_; }
  /// "STRIDER-BUSIM RESULT key=value ..." (one line).
  std::string ResultLine() const;

 private:
  struct Bus {
    std::unique_ptr<hal::socketcan::CanTransport> transport;
    std::array<int, hal::socketcan::kMaxNode + 1> node_to_driver{};  // node -> actuated index, -1: none
    bool fd = false, brs = false;
    bool off = false;  // injected bus-off: no traffic either way
    hal::socketcan::CanFrame held;  // a received command that belongs to the next set
    bool has_held = false;
  };
  struct Pending {
    std::int64_t due_step;
    hal::socketcan::CanFrame frame;
  };

  void HandleFrame(int bus, const hal::socketcan::CanFrame& f);
  bool NextSetCommand(int bus, const hal::socketcan::CanFrame& f) const noexcept;
  void Step();
  void SendReply(int a);
  void SendImu();
  void Send(int bus, const hal::socketcan::CanFrame& f);
  bool SetComplete() const noexcept;
  bool Active(const FaultSpec& f) const noexcept { return step_ >= f.start_step && step_ < f.end_step; }
  bool Applies(const FaultSpec& f, int bus, int actuated) const noexcept;
  bool Drop(int bus, int actuated, Direction d);
  void ActivateBusFaults();
  bool AllDisabled() const noexcept;
  static double WallS() noexcept;

  const hal::socketcan::Topology& topo_;
  sim::World& world_;
  std::vector<FaultSpec> faults_;
  BusimConfig cfg_;
  std::array<Bus, hal::socketcan::kMaxBuses> buses_;
  std::array<DriverEmulator, core::kNumActuated> drivers_;
  std::array<bool, core::kNumActuated> in_set_{};        // an impedance command arrived for the open set
  std::array<bool, core::kNumActuated> dropped_set_{};   // its command was dropped by injection
  std::array<bool, core::kNumActuated> disabled_after_enable_{};
  std::array<std::deque<Pending>, core::kNumActuated> delayed_;
  std::array<int, core::kNumActuated> bus_of_{};       // bus index of each driver
  bool set_open_ = false;
  bool set_controlled_ = false;  // some command of the open set has kp > 0
  int set_commands_ = 0;         // impedance commands in the open set
  std::int64_t step_ = 0;
  double dt_ = 0.001;
  std::uint8_t imu_seq_ = 0;
  std::mt19937_64 rng_;
  std::unique_ptr<hal::udp::UdpObstacleSender> obstacles_;
  BusimResult res_;
};

}  // namespace strider::busim
