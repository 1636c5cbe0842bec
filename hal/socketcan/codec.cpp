// SPDX-License-Identifier: MIT
// Joint-driver protocol codec (PROTOCOL.md): bit packing, quantisation, transmission and IMU/error frames.
#include "hal/socketcan/codec.hpp"

#include <cmath>

namespace strider::hal::socketcan {
namespace {

constexpr std::uint32_t FullScale(int bits) noexcept { return (std::uint32_t{1} << bits) - 1U; }

std::uint8_t Byte(std::uint32_t v) noexcept { return static_cast<std::uint8_t>(v & 0xFFU); }

// int16 fields of the IMU frames: raw = round(x / scale * 32767), clipped to +-32767 (-32768 is never sent).
std::int16_t ToI16(double x, double scale) noexcept {
  if (!std::isfinite(x)) return 0;
  double v = std::floor(x / scale * 32767.0 + 0.5);
  v = v > 32767.0 ? 32767.0 : (v < -32767.0 ? -32767.0 : v);
  return static_cast<std::int16_t>(v);
}
double FromI16(std::int16_t raw, double scale) noexcept { return static_cast<double>(raw) * scale / 32767.0; }
void PutI16(std::int16_t v, std::uint8_t* p) noexcept {
  const auto u = static_cast<std::uint16_t>(v);
  p[0] = static_cast<std::uint8_t>(u >> 8);
  p[1] = static_cast<std::uint8_t>(u & 0xFFU);
}
std::int16_t GetI16(const std::uint8_t* p) noexcept {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>((p[0] << 8) | p[1]));
}

void EncodeImuA(const core::ImuSample& s, std::uint8_t* p) noexcept {
  for (int i = 0; i < 4; ++i) PutI16(ToI16(s.quat_WI(i), 1.0), p + 2 * i);
}
void EncodeImuVec(const core::Vec3& v, double scale, std::uint8_t seq, std::uint8_t flags, std::uint8_t* p) noexcept {
  for (int i = 0; i < 3; ++i) PutI16(ToI16(v(i), scale), p + 2 * i);
  p[6] = seq;
  p[7] = flags;
}
void DecodeImuA(const std::uint8_t* p, core::ImuSample* s) noexcept {
  for (int i = 0; i < 4; ++i) s->quat_WI(i) = FromI16(GetI16(p + 2 * i), 1.0);
}
void DecodeImuVec(const std::uint8_t* p, double scale, core::Vec3* v) noexcept {
  for (int i = 0; i < 3; ++i) (*v)(i) = FromI16(GetI16(p + 2 * i), scale);
}

}  // namespace

std::uint32_t Quantise(double x, Range r, int bits, bool* clipped) noexcept {
  const std::uint32_t full = FullScale(bits);
  bool clip = false;
  if (!std::isfinite(x)) {
    clip = true;
    x = 0.0;
  }
  if (x < r.min) {
    clip = true;
    x = r.min;
  } else if (x > r.max) {
    clip = true;
    x = r.max;
  }
  if (clipped != nullptr) *clipped = clip;
  const double span = r.span();
  if (!(span > 0.0)) return 0;
  double v = std::floor((x - r.min) * static_cast<double>(full) / span + 0.5);
  v = v < 0.0 ? 0.0 : (v > static_cast<double>(full) ? static_cast<double>(full) : v);
  return static_cast<std::uint32_t>(v);
}

double Dequantise(std::uint32_t raw, Range r, int bits) noexcept {
  const std::uint32_t full = FullScale(bits);
  if (raw > full) raw = full;
  return r.min + static_cast<double>(raw) * r.span() / static_cast<double>(full);
}

double HalfStep(Range r, int bits) noexcept { return 0.5 * r.span() / static_cast<double>(FullScale(bits)); }

std::uint8_t EncodeCommand(const DriverCommand& c, const DriverRanges& r, std::uint8_t out[kCommandBytes]) noexcept {
  bool cq = false, cv = false, ckp = false, ckd = false, ct = false;
  const std::uint32_t q = Quantise(c.q_des, r.q, kPositionBits, &cq);
  const std::uint32_t v = Quantise(c.qd_des, r.qd, kFieldBits, &cv);
  const std::uint32_t kp = Quantise(c.kp, r.kp, kFieldBits, &ckp);
  std::uint32_t kd = Quantise(c.kd, r.kd, kFieldBits, &ckd);
  const std::uint32_t t = Quantise(c.tau_ff, r.tau, kFieldBits, &ct);
  // A command whose first seven bytes are all 0xFF would read as a special frame: q, qd, kp and kd at full scale
  // and the top nibble of tau all ones. Lower kd by one step (PROTOCOL.md §2).
  if (q == 0xFFFFU && v == 0xFFFU && kp == 0xFFFU && kd == 0xFFFU && (t >> 8) == 0xFU) kd = 0xFFEU;
  out[0] = Byte(q >> 8);
  out[1] = Byte(q);
  out[2] = Byte(v >> 4);
  out[3] = Byte(((v & 0xFU) << 4) | (kp >> 8));
  out[4] = Byte(kp);
  out[5] = Byte(kd >> 4);
  out[6] = Byte(((kd & 0xFU) << 4) | (t >> 8));
  out[7] = Byte(t);
  std::uint8_t mask = 0;
  if (cq) mask |= static_cast<std::uint8_t>(ClampBit::kQ);
  if (cv) mask |= static_cast<std::uint8_t>(ClampBit::kQd);
  if (ckp) mask |= static_cast<std::uint8_t>(ClampBit::kKp);
  if (ckd) mask |= static_cast<std::uint8_t>(ClampBit::kKd);
  if (ct) mask |= static_cast<std::uint8_t>(ClampBit::kTau);
  return mask;
}

CommandKind DecodeCommand(const std::uint8_t* d, std::size_t len, const DriverRanges& r, DriverCommand* cmd,
                          Special* special) noexcept {
  if (len != kCommandBytes) return CommandKind::kMalformed;
  bool all_ff = true;
  for (std::size_t i = 0; i < 7; ++i) all_ff = all_ff && d[i] == 0xFF;
  if (all_ff) {
    if (d[7] == static_cast<std::uint8_t>(Special::kEnable) || d[7] == static_cast<std::uint8_t>(Special::kDisable) ||
        d[7] == static_cast<std::uint8_t>(Special::kSetZero)) {
      if (special != nullptr) *special = static_cast<Special>(d[7]);
      return CommandKind::kSpecial;
    }
    return CommandKind::kMalformed;
  }
  const std::uint32_t q = (std::uint32_t{d[0]} << 8) | d[1];
  const std::uint32_t v = (std::uint32_t{d[2]} << 4) | (std::uint32_t{d[3]} >> 4);
  const std::uint32_t kp = ((std::uint32_t{d[3]} & 0xFU) << 8) | d[4];
  const std::uint32_t kd = (std::uint32_t{d[5]} << 4) | (std::uint32_t{d[6]} >> 4);
  const std::uint32_t t = ((std::uint32_t{d[6]} & 0xFU) << 8) | d[7];
  cmd->q_des = Dequantise(q, r.q, kPositionBits);
  cmd->qd_des = Dequantise(v, r.qd, kFieldBits);
  cmd->kp = Dequantise(kp, r.kp, kFieldBits);
  cmd->kd = Dequantise(kd, r.kd, kFieldBits);
  cmd->tau_ff = Dequantise(t, r.tau, kFieldBits);
  if (special != nullptr) *special = Special::kNone;
  return CommandKind::kImpedance;
}

void EncodeSpecial(Special s, std::uint8_t out[kCommandBytes]) noexcept {
  for (std::size_t i = 0; i < 7; ++i) out[i] = 0xFF;
  out[7] = static_cast<std::uint8_t>(s);
}

std::uint8_t EncodeReply(const DriverState& s, const DriverRanges& r, std::uint8_t node,
                         std::uint8_t out[kReplyBytes]) noexcept {
  bool cq = false, cv = false, ct = false;
  const std::uint32_t q = Quantise(s.q, r.q, kPositionBits, &cq);
  const std::uint32_t v = Quantise(s.qd, r.qd, kFieldBits, &cv);
  const std::uint32_t t = Quantise(s.tau, r.tau, kFieldBits, &ct);
  double temp = std::isfinite(s.temperature_c) ? std::floor(s.temperature_c + 40.0 + 0.5) : 0.0;
  temp = temp < 0.0 ? 0.0 : (temp > 255.0 ? 255.0 : temp);
  out[0] = static_cast<std::uint8_t>((node & kMaxNode) | (s.enabled ? 0x80U : 0U));
  out[1] = Byte(q >> 8);
  out[2] = Byte(q);
  out[3] = Byte(v >> 4);
  out[4] = Byte(((v & 0xFU) << 4) | (t >> 8));
  out[5] = Byte(t);
  out[6] = static_cast<std::uint8_t>(temp);
  out[7] = s.error_flags;
  std::uint8_t mask = 0;
  if (cq) mask |= static_cast<std::uint8_t>(ClampBit::kQ);
  if (cv) mask |= static_cast<std::uint8_t>(ClampBit::kQd);
  if (ct) mask |= static_cast<std::uint8_t>(ClampBit::kTau);
  return mask;
}

ReplyStatus DecodeReply(const std::uint8_t* d, std::size_t len, const DriverRanges& r, std::uint8_t expected_node,
                        DriverState* s, std::uint8_t* rail) noexcept {
  if (len != kReplyBytes) return ReplyStatus::kWrongLength;
  if ((d[0] & kMaxNode) != (expected_node & kMaxNode)) return ReplyStatus::kWrongNode;
  const std::uint32_t q = (std::uint32_t{d[1]} << 8) | d[2];
  const std::uint32_t v = (std::uint32_t{d[3]} << 4) | (std::uint32_t{d[4]} >> 4);
  const std::uint32_t t = ((std::uint32_t{d[4]} & 0xFU) << 8) | d[5];
  s->enabled = (d[0] & 0x80U) != 0;
  s->q = Dequantise(q, r.q, kPositionBits);
  s->qd = Dequantise(v, r.qd, kFieldBits);
  s->tau = Dequantise(t, r.tau, kFieldBits);
  s->temperature_c = static_cast<double>(d[6]) - 40.0;
  s->error_flags = d[7];
  if (rail != nullptr) {
    std::uint8_t m = 0;
    if (q == 0U || q == 0xFFFFU) m |= static_cast<std::uint8_t>(ClampBit::kQ);
    if (v == 0U || v == 0xFFFU) m |= static_cast<std::uint8_t>(ClampBit::kQd);
    if (t == 0U || t == 0xFFFU) m |= static_cast<std::uint8_t>(ClampBit::kTau);
    *rail = m;
  }
  return ReplyStatus::kOk;
}

DriverCommand ToActuator(const core::JointCommand& j, double ratio) noexcept {
  DriverCommand a;
  a.q_des = ratio * j.q_des;
  a.qd_des = ratio * j.qd_des;
  a.tau_ff = j.tau_ff / ratio;
  a.kp = j.kp / (ratio * ratio);
  a.kd = j.kd / (ratio * ratio);
  return a;
}

core::JointCommand ToJoint(const DriverCommand& a, double ratio) noexcept {
  core::JointCommand j;
  j.q_des = a.q_des / ratio;
  j.qd_des = a.qd_des / ratio;
  j.tau_ff = a.tau_ff * ratio;
  j.kp = a.kp * ratio * ratio;
  j.kd = a.kd * ratio * ratio;
  return j;
}

void ToJointMeasurement(const DriverState& a, double ratio, core::JointMeasurement* m) noexcept {
  m->q = a.q / ratio;
  m->qd = a.qd / ratio;
  m->tau = a.tau * ratio;
  m->temperature_c = a.temperature_c;
  m->error_flags = a.error_flags;
}

DriverState ToActuatorState(const core::JointMeasurement& m, double ratio) noexcept {
  DriverState a;
  a.q = m.q * ratio;
  a.qd = m.qd * ratio;
  a.tau = m.tau / ratio;
  a.temperature_c = m.temperature_c;
  a.error_flags = m.error_flags;
  return a;
}

int EncodeImu(const core::ImuSample& s, std::uint8_t seq, const ImuRanges& r, std::uint32_t base_id, bool fd,
              bool brs, CanFrame out[3]) noexcept {
  if (fd) {
    CanFrame& f = out[0];
    f = CanFrame{};
    f.id = base_id;
    f.fd = true;
    f.fd_flags = brs ? CANFD_BRS : 0;
    f.len = static_cast<std::uint8_t>(kImuFdBytes);
    EncodeImuA(s, f.data.data());
    EncodeImuVec(s.w_I, r.rate_rad_s, seq, s.error_flags, f.data.data() + 8);
    EncodeImuVec(s.a_I, r.accel_m_s2, seq, s.error_flags, f.data.data() + 16);
    return 1;
  }
  for (int i = 0; i < 3; ++i) {
    out[i] = CanFrame{};
    out[i].id = base_id + static_cast<std::uint32_t>(i);
    out[i].len = 8;
  }
  EncodeImuA(s, out[0].data.data());
  EncodeImuVec(s.w_I, r.rate_rad_s, seq, s.error_flags, out[1].data.data());
  EncodeImuVec(s.a_I, r.accel_m_s2, seq, s.error_flags, out[2].data.data());
  return 3;
}

int ImuAssembler::Feed(const CanFrame& f, core::ImuSample* out, std::uint8_t* seq) noexcept {
  const std::uint32_t id = f.std_id();
  if (id == base_ && f.len == kImuFdBytes) {
    core::ImuSample s;
    DecodeImuA(f.data.data(), &s);
    DecodeImuVec(f.data.data() + 8, ranges_.rate_rad_s, &s.w_I);
    DecodeImuVec(f.data.data() + 16, ranges_.accel_m_s2, &s.a_I);
    if (f.data[14] != f.data[22]) return -1;  // rate and acceleration of one sample carry one sequence number
    s.error_flags = static_cast<std::uint8_t>(f.data[15] | f.data[23]);
    *out = s;
    if (seq != nullptr) *seq = f.data[14];
    have_ = 0;
    return 1;
  }
  if (f.len != 8) return -1;
  if (id == base_) {
    DecodeImuA(f.data.data(), &partial_);
    have_ = static_cast<std::uint8_t>(have_ | 1U);
    return 0;
  }
  if (id == base_ + 1) {
    DecodeImuVec(f.data.data(), ranges_.rate_rad_s, &partial_.w_I);
    seq_b_ = f.data[6];
    partial_.error_flags = f.data[7];
    have_ = static_cast<std::uint8_t>(have_ | 2U);
    return 0;
  }
  if (id == base_ + 2) {
    if ((have_ & 3U) != 3U || f.data[6] != seq_b_) {  // C without its A and B: drop the partial sample
      have_ = 0;
      return 0;
    }
    DecodeImuVec(f.data.data(), ranges_.accel_m_s2, &partial_.a_I);
    partial_.error_flags = static_cast<std::uint8_t>(partial_.error_flags | f.data[7]);
    *out = partial_;
    if (seq != nullptr) *seq = seq_b_;
    have_ = 0;
    return 1;
  }
  return -1;
}

ErrorFrameInfo DecodeErrorFrame(const CanFrame& f) noexcept {
  ErrorFrameInfo e;
  const std::uint32_t c = f.id & CAN_ERR_MASK;
  const std::uint8_t ctrl = f.len > 1 ? f.data[1] : 0;
  e.bus_off = (c & CAN_ERR_BUSOFF) != 0;
  e.restarted = (c & CAN_ERR_RESTARTED) != 0;
  e.tx_timeout = (c & CAN_ERR_TX_TIMEOUT) != 0;
  e.ack_error = (c & CAN_ERR_ACK) != 0;
  if ((c & CAN_ERR_CRTL) != 0) {
    e.error_passive = (ctrl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0;
    e.warning = (ctrl & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0;
    e.overflow = (ctrl & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW)) != 0;
    e.back_to_active = (ctrl & CAN_ERR_CRTL_ACTIVE) != 0;
  }
  e.other = (c & (CAN_ERR_LOSTARB | CAN_ERR_PROT | CAN_ERR_TRX | CAN_ERR_BUSERROR)) != 0;
  return e;
}

CanFrame MakeErrorFrame(std::uint32_t classes, std::uint8_t controller) noexcept {
  CanFrame f;
  f.id = CAN_ERR_FLAG | (classes & CAN_ERR_MASK);
  f.len = CAN_ERR_DLC;
  f.data[1] = controller;
  return f;
}

}  // namespace strider::hal::socketcan
