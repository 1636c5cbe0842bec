// SPDX-License-Identifier: MIT
// The operator link's wire protocol as pure functions, shared by the robot (hal/lcm/lcm_comms) and strider-ctl:
// channel names, the key file, HMAC-SHA256 signing and constant-time verification, the replay table, field bounds
// (hal/operator_limits.hpp) and a reject reason for every message that is not acted on. No LCM runtime calls here (only the generated
// encoders), and time comes in as an argument, so every rule is testable and fuzzable on its own.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "control/core/messages/obstacle.hpp"
#include "control/core/messages/operator.hpp"
#include "hal/operator_limits.hpp"

namespace strider::hal::lcm {

inline constexpr const char* kCommandChannel = "STRIDER_COMMAND";    ///< command_t, operator -> robot, signed
inline constexpr const char* kObstacleChannel = "STRIDER_OBSTACLES";  ///< obstacles_t, perception -> robot, signed
inline constexpr const char* kStateChannel = "STRIDER_STATE";        ///< telemetry_t, robot -> operators
inline constexpr const char* kEventChannel = "STRIDER_EVENT";        ///< event_t, robot -> operators
/// Host-local multicast (ttl=0: the datagrams never leave the machine).
inline constexpr const char* kDefaultUrl = "udpm://239.255.76.67:7667?ttl=0";

inline constexpr std::size_t kKeyBytes = 32;  ///< HMAC-SHA256 key (256 bits)
inline constexpr std::size_t kMacBytes = 32;  ///< HMAC-SHA256 tag, the last field of every signed message
/// Largest signed message (obstacles_t); both signed types have a fixed encoded size (checked in protocol.cpp).
inline constexpr std::size_t kMaxSignedBytes = 1024;

/// A per-robot key, shared by the robot and its operators.
struct Key {
  std::array<std::uint8_t, kKeyBytes> bytes{};
};

/// Loads a key file: a regular file of exactly 32 bytes that grants nothing to group or others (mode 0600 or
/// 0400). @throws core::ConfigError naming the file and what is wrong with it. @rt init-only
Key LoadKeyFile(const std::string& path);
/// Creates a key file of 32 random bytes with mode 0600; refuses to overwrite. @throws core::ConfigError
/// @rt init-only
void CreateKeyFile(const std::string& path);

/// HMAC-SHA256(key, channel || 0x00 || data[0, n)), libsodium (no allocation). @rt worker
void ComputeMac(const Key& key, std::string_view channel, const std::uint8_t* data, std::size_t n,
                std::uint8_t mac[kMacBytes]) noexcept;

/// Names of the enumerations as they appear in events, telemetry views and test output. @rt safe
const char* ToString(core::RejectReason r) noexcept;
/// @rt safe
const char* ToString(core::OperatorCommandKind k) noexcept;
/// @rt safe
const char* ToString(core::OperatorMode m) noexcept;

/// Sender side: a signed command_t for cmd.kind, cmd.sender, cmd.seq, cmd.stamp_us and the kind's fields (the
/// other kind's fields are sent as 0). Returns the encoded size, 0 when `cap` is too small. @rt worker
std::size_t EncodeCommand(const core::OperatorCommand& cmd, const Key& key, std::uint8_t* out,
                          std::size_t cap) noexcept;

/// An obstacle update as it travels: the set (its `t` unused on the wire) with the sender's stamp and sequence.
struct ObstacleMessage {
  core::ObstacleSet set;
  std::uint64_t sender = 0;
  std::uint64_t seq = 0;
  std::int64_t stamp_us = 0;  ///< measurement time [us since the epoch, sender's CLOCK_REALTIME]
};

/// Sender side: a signed obstacles_t (world frame). Returns the encoded size, 0 when `cap` is too small or the set's
/// count is outside [0, core::kMaxObstacles]. @rt worker
std::size_t EncodeObstacles(const ObstacleMessage& msg, const Key& key, std::uint8_t* out, std::size_t cap) noexcept;

/// Replay protection: per sender, the last accepted sequence number and stamp, in a fixed table. A sender's entry
/// is kept while a message of its could still pass the time window (expiry_us after its last acceptance), then its
/// slot may go to a new sender; a replayed message of an expired sender is stale by then.
class ReplayGuard {
 public:
  static constexpr int kSlots = 16;
  /// @param expiry_us how long an entry is kept after its last acceptance [us] (the window: max_age + max_future)
  /// @rt init-only
  explicit ReplayGuard(std::int64_t expiry_us) noexcept : expiry_us_(expiry_us) {}
  /// kNone (and the entry advances) when seq and stamp are above the sender's last ones; kReplayed when not;
  /// kTooManySenders when the sender is new and every slot is live. @rt worker
  core::RejectReason Admit(std::uint64_t sender, std::uint64_t seq, std::int64_t stamp_us,
                           std::int64_t now_us) noexcept;

 private:
  struct Entry {
    std::uint64_t sender = 0;  // 0: free
    std::uint64_t seq = 0;
    std::int64_t stamp_us = 0;
    std::int64_t accepted_us = 0;  // robot time of the last acceptance
  };
  std::int64_t expiry_us_;
  std::array<Entry, kSlots> slots_{};
};

/// Receiver side: authenticates, checks freshness, replay and bounds, in that order, and decodes. A message whose
/// MAC does not verify is never parsed beyond its length. One per robot link (it owns the replay table).
class MessageVerifier {
 public:
  /// @param key nullptr: no key file, every message is rejected with kNoKey
  /// @param start_us robot time the link started [us since the epoch]: anything stamped earlier is stale (no
  ///                 replay across restarts of the robot)
  /// @rt init-only
  MessageVerifier(const Key* key, const OperatorLimits& limits, std::int64_t start_us) noexcept;
  /// A command_t received on `channel`. kNone: *out holds the command (arrival_ns 0). @rt worker
  core::RejectReason VerifyCommand(std::string_view channel, const std::uint8_t* data, std::size_t n,
                                   std::int64_t now_us, core::OperatorCommand* out) noexcept;
  /// An obstacles_t received on `channel`. kNone: *out holds it (set.t 0). @rt worker
  core::RejectReason VerifyObstacles(std::string_view channel, const std::uint8_t* data, std::size_t n,
                                     std::int64_t now_us, ObstacleMessage* out) noexcept;
  const OperatorLimits& limits() const noexcept { return limits_; }
  bool has_key() const noexcept { return has_key_; }

 private:
  core::RejectReason Authenticate(std::string_view channel, const std::uint8_t* data, std::size_t n,
                                  std::size_t expected_n) const noexcept;
  core::RejectReason CheckTime(std::int64_t stamp_us, std::int64_t now_us, double max_age_s) const noexcept;

  Key key_{};
  bool has_key_ = false;
  OperatorLimits limits_;
  std::int64_t start_us_;
  ReplayGuard replay_;
};

/// The robot's CLOCK_REALTIME [us since the epoch] (the clock of every stamp). @rt safe
std::int64_t RealtimeNowUs() noexcept;
/// CLOCK_MONOTONIC [ns]. @rt safe
std::int64_t MonotonicNowNs() noexcept;

}  // namespace strider::hal::lcm
