// SPDX-License-Identifier: MIT
// Joint-driver codec: hand-computed golden frames, round trips, every field at its range limits, the special-frame
// collision rule, malformed frames, the knee transmission, IMU frames and error frames.
#include "hal/socketcan/codec.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

namespace strider::hal::socketcan {
namespace {

// MIT Mini-Cheetah style register set (the golden vectors below are computed by hand from PROTOCOL.md §2 with it).
DriverRanges MitRanges() {
  DriverRanges r;
  r.q = {-12.5, 12.5};
  r.qd = {-65.0, 65.0};
  r.kp = {0.0, 500.0};
  r.kd = {0.0, 5.0};
  r.tau = {-18.0, 18.0};
  return r;
}

using Bytes = std::array<std::uint8_t, 8>;

Bytes Encode(const DriverCommand& c, const DriverRanges& r, std::uint8_t* clipped = nullptr) {
  Bytes b{};
  const std::uint8_t m = EncodeCommand(c, r, b.data());
  if (clipped != nullptr) *clipped = m;
  return b;
}

TEST(CodecTest, QuantisesWithTheDocumentedRoundingRule) {
  const Range r{-12.5, 12.5};
  // (0 + 12.5) * 65535 / 25 = 32767.5 -> floor(32768.0) = 32768: half-way rounds up.
  EXPECT_EQ(Quantise(0.0, r, 16, nullptr), 32768U);
  EXPECT_EQ(Quantise(-12.5, r, 16, nullptr), 0U);
  EXPECT_EQ(Quantise(12.5, r, 16, nullptr), 65535U);
  EXPECT_DOUBLE_EQ(Dequantise(0, r, 16), -12.5);
  EXPECT_DOUBLE_EQ(Dequantise(65535, r, 16), 12.5);
  bool clipped = false;
  EXPECT_EQ(Quantise(13.0, r, 16, &clipped), 65535U);
  EXPECT_TRUE(clipped);
  EXPECT_EQ(Quantise(-100.0, r, 16, &clipped), 0U);
  EXPECT_TRUE(clipped);
  EXPECT_EQ(Quantise(std::nan(""), r, 16, &clipped), 32768U);  // non-finite encodes 0 (clipped into the range)
  EXPECT_TRUE(clipped);
  (void)Quantise(1.0, r, 16, &clipped);
  EXPECT_FALSE(clipped);
}

TEST(CodecTest, EncodesTheZeroCommandAsTheGoldenFrame) {
  // q 0x8000, qd 0x800, kp 0, kd 0, tau 0x800.
  EXPECT_EQ(Encode(DriverCommand{}, MitRanges()), (Bytes{0x80, 0x00, 0x80, 0x00, 0x00, 0x00, 0x08, 0x00}));
}

TEST(CodecTest, EncodesATypicalCommandAsTheGoldenFrame) {
  // q 1.0 -> 35389 = 0x8A3D; qd -2 -> 1985 = 0x7C1; kp 100 -> 819 = 0x333; kd 1.5 -> 1229 = 0x4CD;
  // tau 3 -> 2389 = 0x955. Big-endian bit packing: 8A 3D | 7C | 1-3 | 33 | 4C | D-9 | 55.
  DriverCommand c;
  c.q_des = 1.0;
  c.qd_des = -2.0;
  c.kp = 100.0;
  c.kd = 1.5;
  c.tau_ff = 3.0;
  std::uint8_t clipped = 0xFF;
  EXPECT_EQ(Encode(c, MitRanges(), &clipped), (Bytes{0x8A, 0x3D, 0x7C, 0x13, 0x33, 0x4C, 0xD9, 0x55}));
  EXPECT_EQ(clipped, 0);
}

TEST(CodecTest, DecodesTheGoldenReply) {
  // node 3 + motor-mode bit, q -1 -> 0x75C2, qd 5 -> 0x89D, tau -2 -> 0x71C, 45 degC -> 85, flags 0x02.
  const Bytes b{0x83, 0x75, 0xC2, 0x89, 0xD7, 0x1C, 0x55, 0x02};
  DriverState s;
  std::uint8_t rail = 0xFF;
  ASSERT_EQ(DecodeReply(b.data(), 8, MitRanges(), 3, &s, &rail), ReplyStatus::kOk);
  const DriverRanges r = MitRanges();
  EXPECT_NEAR(s.q, -1.0, HalfStep(r.q, 16));
  EXPECT_NEAR(s.qd, 5.0, HalfStep(r.qd, 12));
  EXPECT_NEAR(s.tau, -2.0, HalfStep(r.tau, 12));
  EXPECT_DOUBLE_EQ(s.temperature_c, 45.0);
  EXPECT_EQ(s.error_flags, 0x02);
  EXPECT_TRUE(s.enabled);
  EXPECT_EQ(rail, 0);
  // And the encoder produces exactly these bytes.
  DriverState e;
  e.q = -1.0;
  e.qd = 5.0;
  e.tau = -2.0;
  e.temperature_c = 45.0;
  e.error_flags = 0x02;
  e.enabled = true;
  Bytes out{};
  EXPECT_EQ(EncodeReply(e, r, 3, out.data()), 0);
  EXPECT_EQ(out, b);
}

TEST(CodecTest, RoundTripsRandomCommandsWithinHalfAStep) {
  const DriverRanges r = MitRanges();
  std::mt19937 rng(7);
  auto in = [&rng](Range x) { return std::uniform_real_distribution<double>(x.min, x.max)(rng); };
  for (int i = 0; i < 20000; ++i) {
    DriverCommand c{in(r.q), in(r.qd), in(r.kp), in(r.kd), in(r.tau)};
    std::uint8_t clipped = 0;
    const Bytes b = Encode(c, r, &clipped);
    ASSERT_EQ(clipped, 0);
    DriverCommand d;
    Special sp = Special::kEnable;
    ASSERT_EQ(DecodeCommand(b.data(), 8, r, &d, &sp), CommandKind::kImpedance);
    EXPECT_EQ(sp, Special::kNone);
    EXPECT_NEAR(d.q_des, c.q_des, HalfStep(r.q, 16) * (1 + 1e-9));
    EXPECT_NEAR(d.qd_des, c.qd_des, HalfStep(r.qd, 12) * (1 + 1e-9));
    EXPECT_NEAR(d.kp, c.kp, HalfStep(r.kp, 12) * (1 + 1e-9));
    EXPECT_NEAR(d.kd, c.kd, HalfStep(r.kd, 12) * (1 + 1e-9));
    EXPECT_NEAR(d.tau_ff, c.tau_ff, HalfStep(r.tau, 12) * (1 + 1e-9));
    // Decode -> encode is the identity on the wire.
    EXPECT_EQ(Encode(d, r), b);
  }
}

TEST(CodecTest, RoundTripsRandomRepliesWithinHalfAStep) {
  const DriverRanges r = MitRanges();
  std::mt19937 rng(11);
  auto in = [&rng](Range x) { return std::uniform_real_distribution<double>(x.min, x.max)(rng); };
  for (int i = 0; i < 20000; ++i) {
    DriverState s;
    s.q = in(r.q);
    s.qd = in(r.qd);
    s.tau = in(r.tau);
    s.temperature_c = std::floor(std::uniform_real_distribution<double>(-40, 215)(rng));
    s.error_flags = static_cast<std::uint8_t>(i & 0x1F);
    s.enabled = (i & 1) != 0;
    const auto node = static_cast<std::uint8_t>(1 + i % 127);
    Bytes b{};
    ASSERT_EQ(EncodeReply(s, r, node, b.data()), 0);
    DriverState d;
    ASSERT_EQ(DecodeReply(b.data(), 8, r, node, &d), ReplyStatus::kOk);
    EXPECT_NEAR(d.q, s.q, HalfStep(r.q, 16) * (1 + 1e-9));
    EXPECT_NEAR(d.qd, s.qd, HalfStep(r.qd, 12) * (1 + 1e-9));
    EXPECT_NEAR(d.tau, s.tau, HalfStep(r.tau, 12) * (1 + 1e-9));
    EXPECT_DOUBLE_EQ(d.temperature_c, s.temperature_c);
    EXPECT_EQ(d.error_flags, s.error_flags);
    EXPECT_EQ(d.enabled, s.enabled);
  }
}

TEST(CodecTest, EveryCommandFieldReachesBothLimitsExactly) {
  const DriverRanges r = MitRanges();
  const std::array<Range DriverRanges::*, 5> fields = {&DriverRanges::q, &DriverRanges::qd, &DriverRanges::kp,
                                                       &DriverRanges::kd, &DriverRanges::tau};
  const std::array<double DriverCommand::*, 5> cmd = {&DriverCommand::q_des, &DriverCommand::qd_des, &DriverCommand::kp,
                                                      &DriverCommand::kd, &DriverCommand::tau_ff};
  for (std::size_t f = 0; f < fields.size(); ++f) {
    for (const bool top : {false, true}) {
      DriverCommand c;  // other fields at a mid value
      c.kp = 10.0;
      c.kd = 0.5;
      const Range rg = r.*fields[f];
      c.*cmd[f] = top ? rg.max : rg.min;
      std::uint8_t clipped = 0xFF;
      const Bytes b = Encode(c, r, &clipped);
      EXPECT_EQ(clipped, 0) << "field " << f;
      DriverCommand d;
      ASSERT_EQ(DecodeCommand(b.data(), 8, r, &d, nullptr), CommandKind::kImpedance);
      EXPECT_DOUBLE_EQ(d.*cmd[f], top ? rg.max : rg.min) << "field " << f << (top ? " max" : " min");
      // Beyond the limit: clipped to it, and reported.
      c.*cmd[f] = top ? rg.max + 1.0 : rg.min - 1.0;
      const Bytes b2 = Encode(c, r, &clipped);
      EXPECT_NE(clipped, 0) << "field " << f;
      EXPECT_EQ(b2, b) << "field " << f;
    }
  }
}

TEST(CodecTest, EveryReplyFieldReachesBothLimitsAndFlagsTheRail) {
  const DriverRanges r = MitRanges();
  for (int field = 0; field < 3; ++field) {
    for (const bool top : {false, true}) {
      DriverState s;
      double* v = field == 0 ? &s.q : (field == 1 ? &s.qd : &s.tau);
      const Range rg = field == 0 ? r.q : (field == 1 ? r.qd : r.tau);
      *v = top ? rg.max : rg.min;
      Bytes b{};
      EXPECT_EQ(EncodeReply(s, r, 1, b.data()), 0);
      DriverState d;
      std::uint8_t rail = 0;
      ASSERT_EQ(DecodeReply(b.data(), 8, r, 1, &d, &rail), ReplyStatus::kOk);
      const double got = field == 0 ? d.q : (field == 1 ? d.qd : d.tau);
      EXPECT_DOUBLE_EQ(got, top ? rg.max : rg.min);
      const auto bit = static_cast<std::uint8_t>(field == 0 ? ClampBit::kQ : (field == 1 ? ClampBit::kQd : ClampBit::kTau));
      EXPECT_EQ(rail & bit, bit) << "field " << field;
    }
  }
  DriverState hot;
  hot.temperature_c = 300.0;  // above the byte's range: 255 - 40
  Bytes b{};
  (void)EncodeReply(hot, r, 1, b.data());
  EXPECT_EQ(b[6], 255);
}

TEST(CodecTest, ACommandThatWouldLookSpecialLowersKdByOneStep) {
  const DriverRanges r = MitRanges();
  DriverCommand c{r.q.max, r.qd.max, r.kp.max, r.kd.max, r.tau.max};
  const Bytes b = Encode(c, r);
  EXPECT_EQ(b, (Bytes{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xEF, 0xFF}));
  DriverCommand d;
  Special sp = Special::kEnable;
  ASSERT_EQ(DecodeCommand(b.data(), 8, r, &d, &sp), CommandKind::kImpedance);
  EXPECT_EQ(sp, Special::kNone);
  EXPECT_NEAR(d.kd, r.kd.max, 2.0 * HalfStep(r.kd, 12) * (1 + 1e-9));
  EXPECT_DOUBLE_EQ(d.tau_ff, r.tau.max);
}

TEST(CodecTest, SpecialFramesMatchTheMitConvention) {
  const DriverRanges r = MitRanges();
  const std::array<std::pair<Special, std::uint8_t>, 3> cases = {
      {{Special::kEnable, 0xFC}, {Special::kDisable, 0xFD}, {Special::kSetZero, 0xFE}}};
  for (const auto& [s, last] : cases) {
    Bytes b{};
    EncodeSpecial(s, b.data());
    EXPECT_EQ(b, (Bytes{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, last}));
    Special got = Special::kNone;
    DriverCommand d;
    EXPECT_EQ(DecodeCommand(b.data(), 8, r, &d, &got), CommandKind::kSpecial);
    EXPECT_EQ(got, s);
  }
}

TEST(CodecTest, RejectsMalformedFrames) {
  const DriverRanges r = MitRanges();
  const Bytes zero = Encode(DriverCommand{}, r);
  DriverCommand d;
  for (std::size_t len : {0U, 1U, 6U, 7U, 12U, 64U})
    EXPECT_EQ(DecodeCommand(zero.data(), len, r, &d, nullptr), CommandKind::kMalformed) << len;
  const Bytes unknown_special{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x00};
  EXPECT_EQ(DecodeCommand(unknown_special.data(), 8, r, &d, nullptr), CommandKind::kMalformed);
  DriverState s;
  const Bytes reply{0x03, 0x80, 0x00, 0x80, 0x08, 0x00, 0x40, 0x00};
  EXPECT_EQ(DecodeReply(reply.data(), 6, r, 3, &s), ReplyStatus::kWrongLength);
  EXPECT_EQ(DecodeReply(reply.data(), 7, r, 3, &s), ReplyStatus::kWrongLength);
  EXPECT_EQ(DecodeReply(reply.data(), 8, r, 4, &s), ReplyStatus::kWrongNode);
  EXPECT_EQ(DecodeReply(reply.data(), 8, r, 3, &s), ReplyStatus::kOk);
  EXPECT_FALSE(s.enabled);
}

TEST(CodecTest, KneeTransmissionDoublesTheAngleAndHalvesTheTorque) {
  // DRACO3's knee actuator sees 2 q_jd and tau_jd / 2; gains scale by 1 / ratio^2.
  core::JointCommand j{20.0, 0.5, 1.0, 800.0, 8.0};
  const DriverCommand a = ToActuator(j, 2.0);
  EXPECT_DOUBLE_EQ(a.q_des, 1.0);
  EXPECT_DOUBLE_EQ(a.qd_des, 2.0);
  EXPECT_DOUBLE_EQ(a.tau_ff, 10.0);
  EXPECT_DOUBLE_EQ(a.kp, 200.0);
  EXPECT_DOUBLE_EQ(a.kd, 2.0);
  const core::JointCommand back = ToJoint(a, 2.0);
  EXPECT_DOUBLE_EQ(back.q_des, j.q_des);
  EXPECT_DOUBLE_EQ(back.kp, j.kp);
  EXPECT_DOUBLE_EQ(back.tau_ff, j.tau_ff);
  // The impedance law is the same seen from either side: tau_jd = r tau_a = r (kp_a (r dq)) = kp dq.
  const double dq = 0.01;
  EXPECT_NEAR(2.0 * (a.kp * (2.0 * dq)), j.kp * dq, 1e-12);
  DriverState s;
  s.q = 1.2;
  s.qd = -3.0;
  s.tau = 40.0;
  core::JointMeasurement m;
  ToJointMeasurement(s, 2.0, &m);
  EXPECT_DOUBLE_EQ(m.q, 0.6);
  EXPECT_DOUBLE_EQ(m.qd, -1.5);
  EXPECT_DOUBLE_EQ(m.tau, 80.0);
  const DriverState s2 = ToActuatorState(m, 2.0);
  EXPECT_DOUBLE_EQ(s2.q, s.q);
  EXPECT_DOUBLE_EQ(s2.tau, s.tau);
}

core::ImuSample TestImu() {
  core::ImuSample s;
  s.quat_WI = Eigen::Vector4d(0.5, -0.5, 0.0, 0.7071068);
  s.w_I = core::Vec3(1.0, -1.0, 0.0);
  s.a_I = core::Vec3(0.0, 0.0, 9.81);
  return s;
}

TEST(CodecTest, EncodesTheImuAsThreeClassicFramesWithGoldenBytes) {
  CanFrame f[3];
  ASSERT_EQ(EncodeImu(TestImu(), 0x2A, ImuRanges{}, 0x180, false, false, f), 3);
  const Bytes a{0x40, 0x00, 0xC0, 0x01, 0x00, 0x00, 0x5A, 0x82};  // 0.5, -0.5, 0, 0.7071068 in 1/32767
  const Bytes b{0x03, 0xAB, 0xFC, 0x55, 0x00, 0x00, 0x2A, 0x00};  // +-1 rad/s of 34.9 -> +-939, seq, flags
  const Bytes c{0x00, 0x00, 0x00, 0x00, 0x08, 0x01, 0x2A, 0x00};  // 9.81 of 156.9 m/s^2 -> 2049
  EXPECT_EQ(f[0].id, 0x180U);
  EXPECT_EQ(f[1].id, 0x181U);
  EXPECT_EQ(f[2].id, 0x182U);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(f[i].len, 8);
  EXPECT_TRUE(std::equal(a.begin(), a.end(), f[0].data.begin()));
  EXPECT_TRUE(std::equal(b.begin(), b.end(), f[1].data.begin()));
  EXPECT_TRUE(std::equal(c.begin(), c.end(), f[2].data.begin()));
}

TEST(CodecTest, ImuRoundTripsClassicAndFd) {
  for (const bool fd : {false, true}) {
    CanFrame f[3];
    const int n = EncodeImu(TestImu(), 7, ImuRanges{}, 0x180, fd, fd, f);
    ASSERT_EQ(n, fd ? 1 : 3);
    if (fd) {
      EXPECT_EQ(f[0].len, kImuFdBytes);
      EXPECT_TRUE(f[0].fd);
      EXPECT_EQ(f[0].fd_flags, CANFD_BRS);
    }
    ImuAssembler as;
    as.Configure(0x180, ImuRanges{});
    core::ImuSample out;
    std::uint8_t seq = 0;
    int r = 0;
    for (int i = 0; i < n; ++i) r = as.Feed(f[i], &out, &seq);
    ASSERT_EQ(r, 1);
    EXPECT_EQ(seq, 7);
    const core::ImuSample in = TestImu();
    EXPECT_NEAR((out.quat_WI - in.quat_WI).cwiseAbs().maxCoeff(), 0.0, 0.5 / 32767.0 + 1e-12);
    EXPECT_NEAR((out.w_I - in.w_I).cwiseAbs().maxCoeff(), 0.0, 0.5 * 34.9 / 32767.0 + 1e-12);
    EXPECT_NEAR((out.a_I - in.a_I).cwiseAbs().maxCoeff(), 0.0, 0.5 * 156.9 / 32767.0 + 1e-12);
  }
}

TEST(CodecTest, ImuAssemblerDropsMismatchedOrMalformedParts) {
  CanFrame f[3];
  ASSERT_EQ(EncodeImu(TestImu(), 1, ImuRanges{}, 0x180, false, false, f), 3);
  CanFrame g[3];
  ASSERT_EQ(EncodeImu(TestImu(), 2, ImuRanges{}, 0x180, false, false, g), 3);
  ImuAssembler as;
  as.Configure(0x180, ImuRanges{});
  core::ImuSample out;
  EXPECT_EQ(as.Feed(f[0], &out, nullptr), 0);
  EXPECT_EQ(as.Feed(f[1], &out, nullptr), 0);
  EXPECT_EQ(as.Feed(g[2], &out, nullptr), 0);  // sequence 2 does not complete sequence 1
  CanFrame bad = f[1];
  bad.len = 6;
  EXPECT_EQ(as.Feed(bad, &out, nullptr), -1);
  EXPECT_EQ(as.Feed(g[0], &out, nullptr), 0);
  EXPECT_EQ(as.Feed(g[1], &out, nullptr), 0);
  EXPECT_EQ(as.Feed(g[2], &out, nullptr), 1);
}

TEST(CodecTest, DecodesErrorFrames) {
  const ErrorFrameInfo off = DecodeErrorFrame(MakeErrorFrame(CAN_ERR_BUSOFF, 0));
  EXPECT_TRUE(off.bus_off);
  EXPECT_FALSE(off.error_passive);
  const ErrorFrameInfo pas = DecodeErrorFrame(MakeErrorFrame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE));
  EXPECT_TRUE(pas.error_passive);
  EXPECT_FALSE(pas.bus_off);
  const ErrorFrameInfo warn = DecodeErrorFrame(MakeErrorFrame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_WARNING));
  EXPECT_TRUE(warn.warning);
  EXPECT_FALSE(warn.error_passive);
  const ErrorFrameInfo misc =
      DecodeErrorFrame(MakeErrorFrame(CAN_ERR_TX_TIMEOUT | CAN_ERR_ACK | CAN_ERR_RESTARTED, CAN_ERR_CRTL_RX_OVERFLOW));
  EXPECT_TRUE(misc.tx_timeout);
  EXPECT_TRUE(misc.ack_error);
  EXPECT_TRUE(misc.restarted);
  EXPECT_FALSE(misc.overflow);  // data[1] only counts with the CRTL class
  const CanFrame e = MakeErrorFrame(CAN_ERR_BUSOFF, 0);
  EXPECT_TRUE(e.is_error());
  EXPECT_EQ(e.len, CAN_ERR_DLC);
  EXPECT_EQ(kErrorMask & CAN_ERR_BUSERROR, 0U);  // bus errors may flood: not subscribed
}

TEST(CodecTest, WireImagesAreTheKernelStructs) {
  CanFrame f;
  f.id = 0x123;
  f.len = 8;
  for (int i = 0; i < 8; ++i) f.data[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(i + 1);
  std::uint8_t w[kFdMtu];
  ASSERT_EQ(ToWire(f, w), 16U);
  EXPECT_EQ(w[0], 0x23);  // can_id, host order (little-endian here)
  EXPECT_EQ(w[1], 0x01);
  EXPECT_EQ(w[4], 8);     // len
  EXPECT_EQ(w[8], 1);     // data at offset 8
  CanFrame back;
  ASSERT_TRUE(FromWire(w, 16, &back));
  EXPECT_EQ(back.id, f.id);
  EXPECT_FALSE(back.fd);
  f.fd = true;
  f.fd_flags = CANFD_BRS;
  f.len = 24;
  ASSERT_EQ(ToWire(f, w), 72U);
  EXPECT_EQ(w[5], CANFD_BRS);
  ASSERT_TRUE(FromWire(w, 72, &back));
  EXPECT_TRUE(back.fd);
  EXPECT_EQ(back.len, 24);
  EXPECT_FALSE(FromWire(w, 20, &back));  // neither 16 nor 72 bytes
  f.len = 13;
  EXPECT_EQ(ToWire(f, w), 0U);  // not a CAN FD length
  f.fd = false;
  f.len = 9;
  EXPECT_EQ(ToWire(f, w), 0U);
}

}  // namespace
}  // namespace strider::hal::socketcan
