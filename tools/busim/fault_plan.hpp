// SPDX-License-Identifier: MIT
// Fault injection plan of strider-busim: what goes wrong, where and when, from --fault flags or a YAML file
// (tools/busim/README.md lists every kind).
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "hal/socketcan/topology.hpp"

namespace strider::busim {

enum class FaultKind : std::uint8_t {
  kDrop,          ///< drop a fraction of frames of a bus or joint (direction rx, tx or both)
  kDelay,         ///< hold a joint's replies for `cycles` physics steps
  kSilent,        ///< a joint's driver stops answering (it still receives and applies commands)
  kDriverError,   ///< a joint's replies carry error `flags`
  kBusOff,        ///< a bus goes bus-off: a CAN_ERR_BUSOFF error frame, then no traffic in either direction
  kErrorPassive,  ///< a bus's controller reports error-passive (error frame), traffic continues
  kCorrupt,       ///< a joint's replies are corrupted: mode length (DLC 6), node (wrong node byte) or random bytes
  kOutOfRange,    ///< a joint reports a value beyond its range (field position, velocity or torque at the rail)
};
const char* ToString(FaultKind k) noexcept;

enum class Direction : std::uint8_t { kBoth, kRx, kTx };  ///< rx = host -> driver, tx = driver -> host
enum class CorruptMode : std::uint8_t { kNode, kLength, kRandom };
enum class Field : std::uint8_t { kPosition, kVelocity, kTorque };

struct FaultSpec {
  FaultKind kind = FaultKind::kSilent;
  std::string target;   ///< joint name (kDelay, kSilent, kDriverError, kCorrupt, kOutOfRange), bus interface
                        ///< (kBusOff, kErrorPassive) or either (kDrop)
  double start_s = 0.0;  ///< simulated time the fault starts [s]
  double duration_s = std::numeric_limits<double>::infinity();
  double fraction = 1.0;      ///< kDrop: probability per frame, (0, 1]
  Direction direction = Direction::kBoth;
  int cycles = 5;             ///< kDelay: physics steps a reply is held
  std::uint8_t flags = 0x02;  ///< kDriverError: DriverError bits (default over-current)
  CorruptMode mode = CorruptMode::kNode;
  Field field = Field::kPosition;

  // Resolved against the topology and the step (ResolveFaults).
  int bus = -1;        ///< bus index (joint faults: the joint's bus)
  int actuated = -1;   ///< actuated joint index, -1 for a bus fault
  std::int64_t start_step = 0;  ///< first physics step the fault is active
  std::int64_t end_step = std::numeric_limits<std::int64_t>::max();
  // Outcome.
  std::int64_t effective_step = -1;  ///< first step the fault changed a frame (what the firmware can first see)
  std::uint64_t frames_affected = 0;
};

/// Parses one or more flag specs separated by ';': KIND:TARGET@START_S[+DURATION_S][,key=value]... with keys
/// fraction, dir (rx|tx|both), cycles, flags (0x.. or decimal), mode (node|length|random), field
/// (position|velocity|torque). Example: "silent:r_ankle_fe@2.0", "drop:can1@1+0.5,fraction=0.3,dir=tx".
/// @throws core::ConfigError naming the spec and the problem.
std::vector<FaultSpec> ParseFaultFlags(const std::string& spec);

/// Parses a fault file: `faults: [{kind, target, start_s, duration_s, fraction, direction, cycles, flags, mode,
/// field}]`. @throws core::ConfigError naming file and field.
std::vector<FaultSpec> ParseFaultYaml(const std::string& yaml, const std::string& origin);
std::vector<FaultSpec> LoadFaultFile(const std::string& path);

/// Maps targets to bus / joint indices and times to physics steps of `step_s`. @throws core::ConfigError.
void ResolveFaults(const hal::socketcan::Topology& t, double step_s, std::vector<FaultSpec>* faults);

}  // namespace strider::busim
