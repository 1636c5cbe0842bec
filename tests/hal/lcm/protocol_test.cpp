// SPDX-License-Identifier: MIT
// The operator-link protocol: sign/verify round trips, the MAC against OpenSSL's HMAC-SHA256 (an independent
// implementation), and every reject reason: forged, replayed, stale, future, malformed, out of range, no key, a full
// replay table; the key file loader's refusals.
#include "hal/lcm/protocol.hpp"

#include <gtest/gtest.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "control/core/status.hpp"
#include "strider_lcm/command_t.hpp"
#include "strider_lcm/obstacles_t.hpp"

namespace strider::hal::lcm {
namespace {

using core::OperatorCommand;
using core::OperatorCommandKind;
using core::RejectReason;
using Bytes = std::vector<std::uint8_t>;

constexpr std::int64_t kNow = 1'800'000'000'000'000;  // robot time of the tests [us since the epoch]
constexpr std::int64_t kStart = kNow - 10'000'000;    // the link started 10 s earlier

Key TestKey(std::uint8_t fill = 0x5a) {
  Key k;
  for (std::size_t i = 0; i < kKeyBytes; ++i) k.bytes[i] = static_cast<std::uint8_t>(fill + i);
  return k;
}

OperatorCommand Cmd(OperatorCommandKind kind, std::uint64_t seq, std::int64_t stamp = kNow) {
  OperatorCommand c;
  c.kind = kind;
  c.sender = 0x1234'5678'9abc'def0ULL;
  c.seq = seq;
  c.stamp_us = stamp;
  return c;
}

Bytes Encode(const OperatorCommand& c, const Key& key = TestKey()) {
  Bytes b(kMaxSignedBytes);
  b.resize(EncodeCommand(c, key, b.data(), b.size()));
  return b;
}

// Signs an arbitrary (possibly invalid) message the way a sender holding the key would.
template <typename Msg>
Bytes SignRaw(Msg m, const char* channel, const Key& key = TestKey()) {
  Bytes b(static_cast<std::size_t>(m.getEncodedSize()));
  std::fill(std::begin(m.mac), std::end(m.mac), 0);
  EXPECT_EQ(m.encode(b.data(), 0, static_cast<int>(b.size())), static_cast<int>(b.size()));
  ComputeMac(key, channel, b.data(), b.size() - kMacBytes, b.data() + b.size() - kMacBytes);
  return b;
}

strider_lcm::command_t RawCommand(std::int8_t kind, std::int64_t seq) {
  strider_lcm::command_t m{};
  m.utime = kNow;
  m.sender_id = 77;
  m.seq = seq;
  m.kind = kind;
  return m;
}

struct Fixture : ::testing::Test {
  Key key = TestKey();
  MessageVerifier verifier{&key, OperatorLimits{}, kStart};
  RejectReason Verify(const Bytes& b, std::int64_t now = kNow, OperatorCommand* out = nullptr) {
    OperatorCommand c;
    return verifier.VerifyCommand(kCommandChannel, b.data(), b.size(), now, out ? out : &c);
  }
};

using ProtocolTest = Fixture;

TEST_F(ProtocolTest, EveryCommandKindRoundTrips) {
  std::uint64_t seq = 1;
  OperatorCommand goal = Cmd(OperatorCommandKind::kWalkToGoal, seq++);
  goal.goal_x_m = 1.5;
  goal.goal_y_m = 0.3;
  goal.goal_yaw_rad = 0.5;
  OperatorCommand vel = Cmd(OperatorCommandKind::kVelocity, seq++);
  vel.vx_mps = 0.25;
  vel.vy_mps = -0.1;
  vel.wz_radps = 0.2;
  std::vector<OperatorCommand> cmds = {goal, vel};
  for (auto k : {OperatorCommandKind::kStop, OperatorCommandKind::kStand, OperatorCommandKind::kEstop,
                 OperatorCommandKind::kHeartbeat})
    cmds.push_back(Cmd(k, seq++));
  for (const OperatorCommand& c : cmds) {
    OperatorCommand got;
    ASSERT_EQ(Verify(Encode(c), kNow, &got), RejectReason::kNone) << ToString(c.kind);
    EXPECT_EQ(got.kind, c.kind);
    EXPECT_EQ(got.sender, c.sender);
    EXPECT_EQ(got.seq, c.seq);
    EXPECT_EQ(got.stamp_us, c.stamp_us);
    EXPECT_EQ(got.goal_x_m, c.goal_x_m);
    EXPECT_EQ(got.goal_y_m, c.goal_y_m);
    EXPECT_EQ(got.goal_yaw_rad, c.goal_yaw_rad);
    EXPECT_EQ(got.vx_mps, c.vx_mps);
    EXPECT_EQ(got.vy_mps, c.vy_mps);
    EXPECT_EQ(got.wz_radps, c.wz_radps);
  }
}

TEST_F(ProtocolTest, MacIsHmacSha256OfChannelZeroAndMessageAsOpenSslComputesIt) {
  const Bytes b = Encode(Cmd(OperatorCommandKind::kStop, 1));
  std::string input = std::string(kCommandChannel) + '\0';
  input.append(reinterpret_cast<const char*>(b.data()), b.size() - kMacBytes);
  unsigned char ref[EVP_MAX_MD_SIZE];
  unsigned int ref_len = 0;
  ASSERT_NE(HMAC(EVP_sha256(), key.bytes.data(), static_cast<int>(kKeyBytes),
                 reinterpret_cast<const unsigned char*>(input.data()), input.size(), ref, &ref_len),
            nullptr);
  ASSERT_EQ(ref_len, kMacBytes);
  EXPECT_TRUE(std::equal(ref, ref + kMacBytes, b.end() - kMacBytes));
}

TEST_F(ProtocolTest, ForgedMessagesAreRejectedAsBadMac) {
  const Bytes good = Encode(Cmd(OperatorCommandKind::kWalkToGoal, 5));
  Bytes bad_tag = good;
  bad_tag.back() ^= 0x01;
  EXPECT_EQ(Verify(bad_tag), RejectReason::kBadMac);
  Bytes bad_body = good;
  bad_body[30] ^= 0x80;  // inside seq
  EXPECT_EQ(Verify(bad_body), RejectReason::kBadMac);
  EXPECT_EQ(Verify(Encode(Cmd(OperatorCommandKind::kWalkToGoal, 6), TestKey(0x11))), RejectReason::kBadMac);
  // Signed for another channel (a captured obstacle-channel signature does not carry over).
  OperatorCommand c = Cmd(OperatorCommandKind::kStop, 7);
  strider_lcm::command_t m{};
  m.utime = c.stamp_us;
  m.sender_id = static_cast<std::int64_t>(c.sender);
  m.seq = 7;
  m.kind = strider_lcm::command_t::KIND_STOP;
  EXPECT_EQ(Verify(SignRaw(m, kObstacleChannel)), RejectReason::kBadMac);
  EXPECT_EQ(Verify(SignRaw(m, kCommandChannel)), RejectReason::kNone);  // the same message, the right channel
}

TEST_F(ProtocolTest, ReplayedSequenceOrStampIsRejected) {
  const Bytes first = Encode(Cmd(OperatorCommandKind::kStop, 10));
  EXPECT_EQ(Verify(first), RejectReason::kNone);
  EXPECT_EQ(Verify(first), RejectReason::kReplayed);  // the same bytes again
  EXPECT_EQ(Verify(Encode(Cmd(OperatorCommandKind::kStop, 9))), RejectReason::kReplayed);
  EXPECT_EQ(Verify(Encode(Cmd(OperatorCommandKind::kStop, 11, kNow - 1))), RejectReason::kReplayed);  // stamp back
  EXPECT_EQ(Verify(Encode(Cmd(OperatorCommandKind::kStop, 12, kNow))), RejectReason::kNone);  // gaps are fine
}

TEST_F(ProtocolTest, StaleAndFutureStampsAreRejectedAtTheWindowEdges) {
  const OperatorLimits l;
  const auto us = [](double s) { return static_cast<std::int64_t>(std::llround(s * 1e6)); };
  EXPECT_EQ(Verify(Encode(Cmd(OperatorCommandKind::kStand, 1, kNow - us(l.max_age_s) - 1))), RejectReason::kStale);
  EXPECT_EQ(Verify(Encode(Cmd(OperatorCommandKind::kStand, 2, kNow + us(l.max_future_s) + 1))),
            RejectReason::kFuture);
  EXPECT_EQ(Verify(Encode(Cmd(OperatorCommandKind::kStand, 3, kNow - us(l.max_age_s)))), RejectReason::kNone);
  // Stamped before the link started: a message captured before a robot restart is never accepted after it.
  MessageVerifier fresh(&key, l, kNow - 1000);
  OperatorCommand out;
  const Bytes old = Encode(Cmd(OperatorCommandKind::kStand, 1, kNow - 2000));
  EXPECT_EQ(fresh.VerifyCommand(kCommandChannel, old.data(), old.size(), kNow, &out), RejectReason::kStale);
}

TEST_F(ProtocolTest, MalformedBytesAreRejectedBeforeAnythingIsParsed) {
  const Bytes good = Encode(Cmd(OperatorCommandKind::kStop, 1));
  EXPECT_EQ(Verify(Bytes{}), RejectReason::kMalformed);
  EXPECT_EQ(Verify(Bytes(good.begin(), good.end() - 1)), RejectReason::kMalformed);
  Bytes longer = good;
  longer.push_back(0);
  EXPECT_EQ(Verify(longer), RejectReason::kMalformed);
  OperatorCommand out;
  EXPECT_EQ(verifier.VerifyCommand(kCommandChannel, nullptr, good.size(), kNow, &out), RejectReason::kMalformed);
  // Correctly signed but a wrong type fingerprint, a zero sender, a zero sequence.
  Bytes wrong_type = good;
  wrong_type[0] ^= 0x40;
  ComputeMac(key, kCommandChannel, wrong_type.data(), wrong_type.size() - kMacBytes,
             wrong_type.data() + wrong_type.size() - kMacBytes);
  EXPECT_EQ(Verify(wrong_type), RejectReason::kMalformed);
  strider_lcm::command_t m = RawCommand(strider_lcm::command_t::KIND_STOP, 2);
  m.sender_id = 0;
  EXPECT_EQ(Verify(SignRaw(m, kCommandChannel)), RejectReason::kMalformed);
  m = RawCommand(strider_lcm::command_t::KIND_STOP, 0);
  EXPECT_EQ(Verify(SignRaw(m, kCommandChannel)), RejectReason::kMalformed);
}

TEST_F(ProtocolTest, OutOfRangeNonFiniteAndUnknownFieldsAreRejected) {
  std::int64_t seq = 1;
  // A signed command of `kind` with (a, b, c) in the array member `field` (goal or velocity).
  const auto signed_with = [&](std::int8_t kind, double (strider_lcm::command_t::*field)[3], double a, double b,
                               double c) {
    strider_lcm::command_t m = RawCommand(kind, seq++);
    (m.*field)[0] = a;
    (m.*field)[1] = b;
    (m.*field)[2] = c;
    return Verify(SignRaw(m, kCommandChannel));
  };
  const auto goal = [&](double x, double y, double yaw) {
    return signed_with(strider_lcm::command_t::KIND_WALK_TO_GOAL, &strider_lcm::command_t::goal, x, y, yaw);
  };
  const OperatorLimits l;
  EXPECT_EQ(goal(l.goal_range_m, -l.goal_range_m, 3.14), RejectReason::kNone);
  EXPECT_EQ(goal(l.goal_range_m + 0.01, 0, 0), RejectReason::kOutOfRange);
  EXPECT_EQ(goal(0, -l.goal_range_m - 0.01, 0), RejectReason::kOutOfRange);
  EXPECT_EQ(goal(0, 0, 3.15), RejectReason::kOutOfRange);
  EXPECT_EQ(goal(std::nan(""), 0, 0), RejectReason::kNonFinite);
  EXPECT_EQ(goal(0, std::numeric_limits<double>::infinity(), 0), RejectReason::kNonFinite);
  const auto vel = [&](double vx, double vy, double wz) {
    return signed_with(strider_lcm::command_t::KIND_VELOCITY, &strider_lcm::command_t::velocity, vx, vy, wz);
  };
  EXPECT_EQ(vel(l.max_vx_mps, -l.max_vy_mps, l.max_wz_radps), RejectReason::kNone);
  EXPECT_EQ(vel(l.max_vx_mps + 0.01, 0, 0), RejectReason::kOutOfRange);
  EXPECT_EQ(vel(0, l.max_vy_mps + 0.01, 0), RejectReason::kOutOfRange);
  EXPECT_EQ(vel(0, 0, -l.max_wz_radps - 0.01), RejectReason::kOutOfRange);
  // A stop that carries a goal; unknown kinds.
  strider_lcm::command_t m = RawCommand(strider_lcm::command_t::KIND_STOP, seq++);
  m.goal[0] = 1.0;
  EXPECT_EQ(Verify(SignRaw(m, kCommandChannel)), RejectReason::kOutOfRange);
  EXPECT_EQ(Verify(SignRaw(RawCommand(0, seq++), kCommandChannel)), RejectReason::kBadKind);
  EXPECT_EQ(Verify(SignRaw(RawCommand(7, seq++), kCommandChannel)), RejectReason::kBadKind);
  EXPECT_EQ(Verify(SignRaw(RawCommand(-3, seq++), kCommandChannel)), RejectReason::kBadKind);
}

TEST_F(ProtocolTest, WithoutAKeyNothingIsAccepted) {
  MessageVerifier none(nullptr, OperatorLimits{}, kStart);
  const Bytes b = Encode(Cmd(OperatorCommandKind::kEstop, 1));
  OperatorCommand out;
  EXPECT_FALSE(none.has_key());
  EXPECT_EQ(none.VerifyCommand(kCommandChannel, b.data(), b.size(), kNow, &out), RejectReason::kNoKey);
}

TEST(ReplayGuardTest, AFullTableRefusesNewSendersUntilAnEntryExpires) {
  ReplayGuard g(1'000'000);
  for (std::uint64_t s = 1; s <= ReplayGuard::kSlots; ++s) EXPECT_EQ(g.Admit(s, 1, kNow, kNow), RejectReason::kNone);
  EXPECT_EQ(g.Admit(100, 1, kNow, kNow), RejectReason::kTooManySenders);
  EXPECT_EQ(g.Admit(3, 2, kNow, kNow + 500'000), RejectReason::kNone);  // known senders go on
  // Past the expiry of sender 1 (and the others but 3), a new sender gets a slot; 3's entry is still live.
  EXPECT_EQ(g.Admit(100, 1, kNow + 1'000'001, kNow + 1'000'001), RejectReason::kNone);
  EXPECT_EQ(g.Admit(3, 2, kNow, kNow + 1'000'002), RejectReason::kReplayed);
}

TEST_F(ProtocolTest, AReplayAfterItsSenderExpiredIsStale) {
  const Bytes b = Encode(Cmd(OperatorCommandKind::kStop, 1));
  EXPECT_EQ(Verify(b), RejectReason::kNone);
  const OperatorLimits l;
  const auto later = kNow + static_cast<std::int64_t>((l.max_age_s + l.max_future_s) * 1e6) + 1;
  EXPECT_EQ(Verify(b, later), RejectReason::kStale);
}

// ---- obstacles ----

core::ObstacleSet TwoObstacles() {
  core::ObstacleSet s;
  s.count = 2;
  s.obstacle[0].id = 3;
  s.obstacle[0].shape = core::ShapeType::kSphere;
  s.obstacle[0].p_WO = core::Vec3(1.3, 0.4, 0.3);
  s.obstacle[0].v_WO = core::Vec3(0.0, -0.5, 0.0);
  s.obstacle[0].size = core::Vec3(0.3, 0, 0);
  s.obstacle[1].id = 4;
  s.obstacle[1].shape = core::ShapeType::kBox;
  s.obstacle[1].p_WO = core::Vec3(-2, 1, 0.5);
  s.obstacle[1].size = core::Vec3(0.2, 0.3, 0.5);
  return s;
}

RejectReason VerifyObs(MessageVerifier& v, const Bytes& b, ObstacleMessage* out, std::int64_t now = kNow) {
  return v.VerifyObstacles(kObstacleChannel, b.data(), b.size(), now, out);
}

TEST_F(ProtocolTest, ObstaclesRoundTripAndAreBounded) {
  ObstacleMessage msg;
  msg.set = TwoObstacles();
  msg.sender = 9;
  msg.seq = 1;
  msg.stamp_us = kNow - 100'000;
  Bytes b(kMaxSignedBytes);
  b.resize(EncodeObstacles(msg, key, b.data(), b.size()));
  ASSERT_FALSE(b.empty());
  ObstacleMessage got;
  ASSERT_EQ(VerifyObs(verifier, b, &got), RejectReason::kNone);
  EXPECT_EQ(got.stamp_us, msg.stamp_us);
  ASSERT_EQ(got.set.count, 2);
  for (int i = 0; i < 2; ++i) {
    const auto& a = msg.set.obstacle[static_cast<std::size_t>(i)];
    const auto& g = got.set.obstacle[static_cast<std::size_t>(i)];
    EXPECT_EQ(g.id, a.id);
    EXPECT_EQ(g.shape, a.shape);
    EXPECT_EQ(g.p_WO, a.p_WO);
    EXPECT_EQ(g.v_WO, a.v_WO);
    EXPECT_EQ(g.size, a.size);
  }
  EXPECT_EQ(VerifyObs(verifier, b, &got), RejectReason::kReplayed);

  std::int64_t seq = 2;
  const auto raw = [&](auto edit) {
    strider_lcm::obstacles_t m{};
    m.utime = kNow;
    m.sender_id = 9;
    m.seq = seq++;
    m.count = 1;
    m.obstacle[0].shape = strider_lcm::obstacle_t::SHAPE_CYLINDER;
    m.obstacle[0].size[0] = 0.2;
    m.obstacle[0].size[1] = 1.0;
    edit(m);
    ObstacleMessage out;
    return VerifyObs(verifier, SignRaw(m, kObstacleChannel), &out);
  };
  const OperatorLimits l;
  EXPECT_EQ(raw([](auto&) {}), RejectReason::kNone);
  EXPECT_EQ(raw([](auto& m) { m.count = 9; }), RejectReason::kOutOfRange);
  EXPECT_EQ(raw([](auto& m) { m.count = -1; }), RejectReason::kOutOfRange);
  EXPECT_EQ(raw([](auto& m) { m.frame = 1; }), RejectReason::kBadKind);
  EXPECT_EQ(raw([](auto& m) { m.obstacle[0].shape = 3; }), RejectReason::kBadKind);
  EXPECT_EQ(raw([](auto& m) { m.obstacle[0].size[0] = -0.2; }), RejectReason::kOutOfRange);
  EXPECT_EQ(raw([](auto& m) { m.obstacle[0].size[2] = 0.1; }), RejectReason::kOutOfRange);  // unused for a cylinder
  EXPECT_EQ(raw([&](auto& m) { m.obstacle[0].size[1] = l.obstacle_max_size_m + 0.1; }), RejectReason::kOutOfRange);
  EXPECT_EQ(raw([&](auto& m) { m.obstacle[0].velocity[0] = l.obstacle_max_speed_mps + 0.1; }),
            RejectReason::kOutOfRange);
  EXPECT_EQ(raw([&](auto& m) { m.obstacle[0].position[2] = -l.obstacle_range_m - 1; }), RejectReason::kOutOfRange);
  EXPECT_EQ(raw([](auto& m) { m.obstacle[0].position[1] = std::nan(""); }), RejectReason::kNonFinite);
  EXPECT_EQ(raw([](auto& m) { m.obstacle[3].position[0] = 1.0; }), RejectReason::kOutOfRange);  // beyond count
  EXPECT_EQ(raw([&](auto& m) { m.utime = kNow - static_cast<std::int64_t>(l.obstacle_max_age_s * 1e6) - 1; }),
            RejectReason::kStale);
}

// ---- key files ----

class KeyFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "/strider_key_test_" + std::to_string(::getpid());
    ::mkdir(dir_.c_str(), 0700);
  }
  void TearDown() override {
    for (const char* f : {"/k", "/short", "/open", "/new"}) std::remove((dir_ + f).c_str());
    ::rmdir(dir_.c_str());
  }
  std::string Write(const char* name, std::size_t n, mode_t mode) {
    const std::string p = dir_ + name;
    std::ofstream(p, std::ios::binary) << std::string(n, 'k');
    ::chmod(p.c_str(), mode);
    return p;
  }
  static std::string Error(const std::string& path) {
    try {
      (void)LoadKeyFile(path);
    } catch (const core::ConfigError& e) {
      return e.what();
    }
    return "";
  }
  std::string dir_;
};

TEST_F(KeyFileTest, RefusesWrongModesLengthsAndNonFiles) {
  EXPECT_NO_THROW((void)LoadKeyFile(Write("/k", kKeyBytes, 0600)));
  EXPECT_NO_THROW((void)LoadKeyFile(Write("/k", kKeyBytes, 0400)));
  EXPECT_NE(Error(Write("/open", kKeyBytes, 0644)).find("has mode 0644"), std::string::npos);
  EXPECT_NE(Error(Write("/open", kKeyBytes, 0620)).find("has mode 0620"), std::string::npos);
  EXPECT_NE(Error(Write("/short", 31, 0600)).find("holds 31 bytes: it must hold exactly 32"), std::string::npos);
  EXPECT_NE(Error(Write("/short", 64, 0600)).find("holds 64 bytes"), std::string::npos);
  EXPECT_NE(Error(dir_ + "/missing").find("cannot open"), std::string::npos);
  EXPECT_NE(Error(dir_).find("not a regular file"), std::string::npos);
}

TEST_F(KeyFileTest, CreatesRandomPrivateKeysAndNeverOverwrites) {
  const std::string p = dir_ + "/new";
  CreateKeyFile(p);
  struct stat st {};
  ASSERT_EQ(::stat(p.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0600U);
  EXPECT_EQ(st.st_size, static_cast<off_t>(kKeyBytes));
  const Key a = LoadKeyFile(p);
  EXPECT_THROW(CreateKeyFile(p), core::ConfigError);
  EXPECT_EQ(LoadKeyFile(p).bytes, a.bytes);  // untouched
  std::remove(p.c_str());
  CreateKeyFile(p);
  EXPECT_NE(LoadKeyFile(p).bytes, a.bytes);
}

}  // namespace
}  // namespace strider::hal::lcm
