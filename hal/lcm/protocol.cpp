// SPDX-License-Identifier: MIT
// Key file, HMAC-SHA256 (libsodium), replay table, bounds, and the signed command_t / obstacles_t codecs.
#include "hal/lcm/protocol.hpp"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>

#include "control/core/status.hpp"
#include "strider_lcm/command_t.hpp"
#include "strider_lcm/obstacles_t.hpp"

namespace strider::hal::lcm {
namespace {

using core::RejectReason;

static_assert(strider_lcm::obstacles_t::MAX_OBSTACLES == core::kMaxObstacles, "obstacles_t capacity");
static_assert(static_cast<int>(core::OperatorCommandKind::kHeartbeat) == strider_lcm::command_t::KIND_HEARTBEAT,
              "command kinds: the wire numbers are core::OperatorCommandKind's");
static_assert(static_cast<int>(core::ShapeType::kBox) == strider_lcm::obstacle_t::SHAPE_BOX, "shape numbers");

// Both signed types have a fixed size: the MAC is always the last kMacBytes, and a message of any other length is
// malformed before anything is parsed.
std::size_t CommandBytes() {
  static const std::size_t n = static_cast<std::size_t>(strider_lcm::command_t{}.getEncodedSize());
  return n;
}
std::size_t ObstacleBytes() {
  static const std::size_t n = static_cast<std::size_t>(strider_lcm::obstacles_t{}.getEncodedSize());
  return n;
}

void EnsureSodium() {
  static const int rc = sodium_init();  // thread-safe, once; < 0 only when no entropy source exists
  if (rc < 0) throw core::ConfigError("libsodium could not initialise (no entropy source)");
}

// Encodes `msg`, then signs every byte before the MAC (the generated encoder writes the MAC field last).
template <typename Msg>
std::size_t SignAndEncode(Msg* msg, const Key& key, std::string_view channel, std::uint8_t* out,
                          std::size_t cap) noexcept {
  const int n = msg->getEncodedSize();
  if (n <= 0 || static_cast<std::size_t>(n) > cap) return 0;
  std::memset(msg->mac, 0, sizeof msg->mac);
  if (msg->encode(out, 0, n) != n) return 0;
  ComputeMac(key, channel, out, static_cast<std::size_t>(n) - kMacBytes, out + n - kMacBytes);
  return static_cast<std::size_t>(n);
}

bool Zero3(const double* v) noexcept { return v[0] == 0.0 && v[1] == 0.0 && v[2] == 0.0; }

}  // namespace

Key LoadKeyFile(const std::string& path) {
  EnsureSodium();
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0)
    throw core::ConfigError("key file '" + path + "': cannot open it: " + std::strerror(errno) +
                            " (strider-ctl keygen FILE makes one)");
  struct stat st {};
  std::string problem;
  Key key;
  if (::fstat(fd, &st) != 0) {
    problem = std::string("cannot stat it: ") + std::strerror(errno);
  } else if (!S_ISREG(st.st_mode)) {
    problem = "is not a regular file";
  } else if ((st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    problem = std::string("has mode ") + mode + ": it must grant nothing to group or others (chmod 600 '" + path + "')";
  } else if (st.st_size != static_cast<off_t>(kKeyBytes)) {
    problem = "holds " + std::to_string(st.st_size) + " bytes: it must hold exactly " + std::to_string(kKeyBytes) +
              " (a 256-bit HMAC-SHA256 key; strider-ctl keygen FILE makes one)";
  } else if (::read(fd, key.bytes.data(), kKeyBytes) != static_cast<ssize_t>(kKeyBytes)) {
    problem = "could not be read in full";
  }
  ::close(fd);
  if (!problem.empty()) throw core::ConfigError("key file '" + path + "' " + problem);
  return key;
}

void CreateKeyFile(const std::string& path) {
  EnsureSodium();
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0600);
  if (fd < 0)
    throw core::ConfigError("key file '" + path + "': cannot create it: " + std::strerror(errno) +
                            (errno == EEXIST ? " (a key is never overwritten)" : ""));
  Key key;
  randombytes_buf(key.bytes.data(), kKeyBytes);
  const bool ok = ::fchmod(fd, 0600) == 0 &&  // whatever the umask did to the creation mode
                  ::write(fd, key.bytes.data(), kKeyBytes) == static_cast<ssize_t>(kKeyBytes) && ::fsync(fd) == 0;
  const int e = errno;
  ::close(fd);
  sodium_memzero(key.bytes.data(), kKeyBytes);
  if (!ok) {
    ::unlink(path.c_str());
    throw core::ConfigError("key file '" + path + "': cannot write it: " + std::strerror(e));
  }
}

void ComputeMac(const Key& key, std::string_view channel, const std::uint8_t* data, std::size_t n,
                std::uint8_t mac[kMacBytes]) noexcept {
  crypto_auth_hmacsha256_state st;
  crypto_auth_hmacsha256_init(&st, key.bytes.data(), kKeyBytes);
  crypto_auth_hmacsha256_update(&st, reinterpret_cast<const unsigned char*>(channel.data()), channel.size());
  const unsigned char sep = 0;
  crypto_auth_hmacsha256_update(&st, &sep, 1);
  crypto_auth_hmacsha256_update(&st, data, n);
  crypto_auth_hmacsha256_final(&st, mac);
  sodium_memzero(&st, sizeof st);
}

const char* ToString(core::RejectReason r) noexcept {
  switch (r) {
    case RejectReason::kNone: return "none";
    case RejectReason::kMalformed: return "malformed";
    case RejectReason::kNoKey: return "no_key";
    case RejectReason::kBadMac: return "bad_mac";
    case RejectReason::kStale: return "stale";
    case RejectReason::kFuture: return "future";
    case RejectReason::kReplayed: return "replayed";
    case RejectReason::kTooManySenders: return "too_many_senders";
    case RejectReason::kBadKind: return "bad_kind";
    case RejectReason::kNonFinite: return "non_finite";
    case RejectReason::kOutOfRange: return "out_of_range";
    case RejectReason::kQueueFull: return "queue_full";
    case RejectReason::kRejectedByMode: return "rejected_by_mode";
    case RejectReason::kCount: break;
  }
  return "unknown";
}

const char* ToString(core::OperatorCommandKind k) noexcept {
  using K = core::OperatorCommandKind;
  switch (k) {
    case K::kNone: return "none";
    case K::kWalkToGoal: return "goal";
    case K::kVelocity: return "vel";
    case K::kStop: return "stop";
    case K::kStand: return "stand";
    case K::kEstop: return "estop";
    case K::kHeartbeat: return "heartbeat";
  }
  return "unknown";
}

const char* ToString(core::OperatorMode m) noexcept {
  using M = core::OperatorMode;
  switch (m) {
    case M::kInit: return "init";
    case M::kDamping: return "damping";
    case M::kStand: return "stand";
    case M::kWalk: return "walk";
    case M::kStopping: return "stopping";
  }
  return "unknown";
}

std::size_t EncodeCommand(const core::OperatorCommand& cmd, const Key& key, std::uint8_t* out,
                          std::size_t cap) noexcept {
  strider_lcm::command_t m{};
  m.utime = cmd.stamp_us;
  m.sender_id = static_cast<std::int64_t>(cmd.sender);
  m.seq = static_cast<std::int64_t>(cmd.seq);
  m.kind = static_cast<std::int8_t>(cmd.kind);
  if (cmd.kind == core::OperatorCommandKind::kWalkToGoal) {
    m.goal[0] = cmd.goal_x_m;
    m.goal[1] = cmd.goal_y_m;
    m.goal[2] = cmd.goal_yaw_rad;
  }
  if (cmd.kind == core::OperatorCommandKind::kVelocity) {
    m.velocity[0] = cmd.vx_mps;
    m.velocity[1] = cmd.vy_mps;
    m.velocity[2] = cmd.wz_radps;
  }
  return SignAndEncode(&m, key, kCommandChannel, out, cap);
}

std::size_t EncodeObstacles(const ObstacleMessage& msg, const Key& key, std::uint8_t* out, std::size_t cap) noexcept {
  if (msg.set.count < 0 || msg.set.count > core::kMaxObstacles) return 0;
  strider_lcm::obstacles_t m{};
  m.utime = msg.stamp_us;
  m.sender_id = static_cast<std::int64_t>(msg.sender);
  m.seq = static_cast<std::int64_t>(msg.seq);
  m.frame = strider_lcm::obstacles_t::FRAME_WORLD;
  m.count = static_cast<std::int8_t>(msg.set.count);
  for (int i = 0; i < msg.set.count; ++i) {
    const core::ObstacleState& o = msg.set.obstacle[static_cast<std::size_t>(i)];
    strider_lcm::obstacle_t& w = m.obstacle[i];
    w.id = static_cast<std::int8_t>(o.id);
    w.shape = static_cast<std::int8_t>(o.shape);
    for (int k = 0; k < 3; ++k) {
      w.position[k] = o.p_WO(k);
      w.velocity[k] = o.v_WO(k);
      w.size[k] = o.size(k);
    }
  }
  return SignAndEncode(&m, key, kObstacleChannel, out, cap);
}

core::RejectReason ReplayGuard::Admit(std::uint64_t sender, std::uint64_t seq, std::int64_t stamp_us,
                                      std::int64_t now_us) noexcept {
  Entry* free_slot = nullptr;
  for (Entry& e : slots_) {
    if (e.sender == sender) {
      if (seq <= e.seq || stamp_us < e.stamp_us) return RejectReason::kReplayed;
      e.seq = seq;
      e.stamp_us = stamp_us;
      e.accepted_us = now_us;
      return RejectReason::kNone;
    }
    if (free_slot == nullptr && (e.sender == 0 || now_us - e.accepted_us > expiry_us_)) free_slot = &e;
  }
  if (free_slot == nullptr) return RejectReason::kTooManySenders;
  *free_slot = Entry{sender, seq, stamp_us, now_us};
  return RejectReason::kNone;
}

MessageVerifier::MessageVerifier(const Key* key, const OperatorLimits& limits, std::int64_t start_us) noexcept
    : has_key_(key != nullptr),
      limits_(limits),
      start_us_(start_us),
      replay_(static_cast<std::int64_t>(std::ceil((std::fmax(limits.max_age_s, limits.obstacle_max_age_s) +
                                                   limits.max_future_s) * 1e6))) {
  // Idempotent; HMAC-SHA256 needs no entropy, so a failure here (no entropy source) changes nothing for it.
  [[maybe_unused]] const int sodium = sodium_init();
  if (key != nullptr) key_ = *key;
}

core::RejectReason MessageVerifier::Authenticate(std::string_view channel, const std::uint8_t* data, std::size_t n,
                                                 std::size_t expected_n) const noexcept {
  if (data == nullptr || n != expected_n) return RejectReason::kMalformed;
  if (!has_key_) return RejectReason::kNoKey;
  std::uint8_t mac[kMacBytes];
  ComputeMac(key_, channel, data, n - kMacBytes, mac);
  return sodium_memcmp(mac, data + n - kMacBytes, kMacBytes) == 0 ? RejectReason::kNone : RejectReason::kBadMac;
}

core::RejectReason MessageVerifier::CheckTime(std::int64_t stamp_us, std::int64_t now_us,
                                              double max_age_s) const noexcept {
  // In double: any two int64 stamps (a hostile one included) subtract without overflow; microsecond stamps of
  // this century are exact in a double.
  const double age_s = (static_cast<double>(now_us) - static_cast<double>(stamp_us)) * 1e-6;
  if (age_s > max_age_s || stamp_us < start_us_) return RejectReason::kStale;
  if (-age_s > limits_.max_future_s) return RejectReason::kFuture;
  return RejectReason::kNone;
}

core::RejectReason MessageVerifier::VerifyCommand(std::string_view channel, const std::uint8_t* data, std::size_t n,
                                                  std::int64_t now_us, core::OperatorCommand* out) noexcept {
  if (const RejectReason r = Authenticate(channel, data, n, CommandBytes()); r != RejectReason::kNone) return r;
  strider_lcm::command_t m;
  if (m.decode(data, 0, static_cast<int>(n)) != static_cast<int>(n)) return RejectReason::kMalformed;
  if (m.sender_id == 0 || m.seq <= 0) return RejectReason::kMalformed;
  if (const RejectReason r = CheckTime(m.utime, now_us, limits_.max_age_s); r != RejectReason::kNone) return r;
  if (const RejectReason r = replay_.Admit(static_cast<std::uint64_t>(m.sender_id), static_cast<std::uint64_t>(m.seq),
                                           m.utime, now_us);
      r != RejectReason::kNone)
    return r;
  core::OperatorCommand c;
  if (m.kind < 1 || m.kind >= core::kNumOperatorCommandKinds) return RejectReason::kBadKind;
  c.kind = static_cast<core::OperatorCommandKind>(m.kind);
  c.sender = static_cast<std::uint64_t>(m.sender_id);
  c.seq = static_cast<std::uint64_t>(m.seq);
  c.stamp_us = m.utime;
  c.goal_x_m = m.goal[0];
  c.goal_y_m = m.goal[1];
  c.goal_yaw_rad = m.goal[2];
  c.vx_mps = m.velocity[0];
  c.vy_mps = m.velocity[1];
  c.wz_radps = m.velocity[2];
  if (const RejectReason r = CheckCommandFields(c, limits_); r != RejectReason::kNone) return r;
  *out = c;
  return RejectReason::kNone;
}

core::RejectReason MessageVerifier::VerifyObstacles(std::string_view channel, const std::uint8_t* data,
                                                    std::size_t n, std::int64_t now_us,
                                                    ObstacleMessage* out) noexcept {
  if (const RejectReason r = Authenticate(channel, data, n, ObstacleBytes()); r != RejectReason::kNone) return r;
  strider_lcm::obstacles_t m;
  if (m.decode(data, 0, static_cast<int>(n)) != static_cast<int>(n)) return RejectReason::kMalformed;
  if (m.sender_id == 0 || m.seq <= 0) return RejectReason::kMalformed;
  if (const RejectReason r = CheckTime(m.utime, now_us, limits_.obstacle_max_age_s); r != RejectReason::kNone)
    return r;
  if (const RejectReason r = replay_.Admit(static_cast<std::uint64_t>(m.sender_id), static_cast<std::uint64_t>(m.seq),
                                           m.utime, now_us);
      r != RejectReason::kNone)
    return r;
  if (m.frame != strider_lcm::obstacles_t::FRAME_WORLD) return RejectReason::kBadKind;
  if (m.count < 0 || m.count > core::kMaxObstacles) return RejectReason::kOutOfRange;
  ObstacleMessage msg;
  msg.sender = static_cast<std::uint64_t>(m.sender_id);
  msg.seq = static_cast<std::uint64_t>(m.seq);
  msg.stamp_us = m.utime;
  msg.set.count = m.count;
  for (int i = 0; i < core::kMaxObstacles; ++i) {
    const strider_lcm::obstacle_t& w = m.obstacle[i];
    if (i >= m.count) {  // unused entries are sent as zeros
      if (w.id != 0 || w.shape != 0 || !Zero3(w.position) || !Zero3(w.velocity) || !Zero3(w.size))
        return RejectReason::kOutOfRange;
      continue;
    }
    if (w.shape < 0 || w.shape > strider_lcm::obstacle_t::SHAPE_BOX) return RejectReason::kBadKind;
    core::ObstacleState& o = msg.set.obstacle[static_cast<std::size_t>(i)];
    o.id = static_cast<std::uint8_t>(w.id);
    o.shape = static_cast<core::ShapeType>(w.shape);
    o.p_WO = core::Vec3(w.position[0], w.position[1], w.position[2]);
    o.v_WO = core::Vec3(w.velocity[0], w.velocity[1], w.velocity[2]);
    o.size = core::Vec3(w.size[0], w.size[1], w.size[2]);
  }
  if (const RejectReason r = CheckObstacleFields(msg.set, limits_); r != RejectReason::kNone) return r;
  *out = msg;
  return RejectReason::kNone;
}

std::int64_t RealtimeNowUs() noexcept {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

std::int64_t MonotonicNowNs() noexcept {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

}  // namespace strider::hal::lcm
