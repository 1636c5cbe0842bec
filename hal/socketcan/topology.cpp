// SPDX-License-Identifier: MIT
// Topology validation and the worst-case bus-load arithmetic.
#include "hal/socketcan/topology.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <set>

#include "control/core/robot_dims.hpp"
#include "control/core/status.hpp"

namespace strider::hal::socketcan {
namespace {

// %g and %.4g renderings of a number for messages.
std::string G(double a) {
  char b[64];
  std::snprintf(b, sizeof b, "%g", a);
  return b;
}
std::string G4(double a) {
  char b[64];
  std::snprintf(b, sizeof b, "%.4g", a);
  return b;
}

std::string Where(const Topology& t, std::size_t bus, const std::string& what) {
  return t.origin + ": buses[" + std::to_string(bus) + "]" + (what.empty() ? "" : "." + what);
}

std::string JointWhere(const Topology& t, std::size_t bus, std::size_t j, const std::string& what) {
  return Where(t, bus, "joints[" + std::to_string(j) + "] (" + t.buses[bus].joints[j].name + ")" +
                           (what.empty() ? "" : "." + what));
}

int ActuatedIndex(const std::string& name) {
  for (int a = 0; a < core::kNumActuated; ++a)
    if (core::kJointNames[static_cast<std::size_t>(core::kActuatedJoint[static_cast<std::size_t>(a)])] == name)
      return a;
  return -1;
}

void CheckRange(const Range& r, const std::string& where, bool nonnegative) {
  if (!std::isfinite(r.min) || !std::isfinite(r.max) || !(r.min < r.max))
    throw core::ConfigError(where + " = [" + G(r.min) + ", " + G(r.max) +
                            "] must be a finite interval [min, max] with min < max");
  if (nonnegative && r.min < 0.0)
    throw core::ConfigError(where + ".min = " + G(r.min) + " must be >= 0 (gains are never negative)");
}

void Require(bool covered, const std::string& where, const Range& have, double lo, double hi, const char* unit) {
  if (covered) return;
  throw core::ConfigError(where + " = [" + G(have.min) + ", " + G(have.max) + "] " + unit +
                          " must cover [" + G4(lo) + ", " + G4(hi) + "] " + unit +
                          " (actuator units)");
}

}  // namespace

double FrameTimeUs(const BusSpec& bus, int n) noexcept {
  const double bytes = static_cast<double>(n);
  if (!bus.fd) return (55.0 + 10.0 * bytes) / bus.bitrate * 1e6;
  const double crc = n > 16 ? 21.0 : 17.0;
  const double total_bits = 1.25 * (29.0 + crc + 8.0 * bytes);
  const double data_bits = 1.25 * (6.0 + crc + 8.0 * bytes);
  const double data_rate = bus.brs() ? bus.data_bitrate : bus.bitrate;
  return ((total_bits - data_bits) / bus.bitrate + data_bits / data_rate) * 1e6;
}

std::vector<BusLoad> ComputeBusLoads(const Topology& t, double rate_hz) {
  std::vector<BusLoad> out;
  const double period_us = 1e6 / rate_hz;
  for (std::size_t b = 0; b < t.buses.size(); ++b) {
    const BusSpec& bus = t.buses[b];
    BusLoad l;
    l.interface = bus.interface;
    l.joints = static_cast<int>(bus.joints.size());
    l.frames_per_cycle = 2 * l.joints;
    l.busy_us_per_cycle = static_cast<double>(l.joints) *
                          (FrameTimeUs(bus, static_cast<int>(kCommandBytes)) + FrameTimeUs(bus, static_cast<int>(kReplyBytes)));
    if (t.imu.bus == static_cast<int>(b)) {
      if (bus.fd) {
        l.frames_per_cycle += 1;
        l.busy_us_per_cycle += FrameTimeUs(bus, static_cast<int>(kImuFdBytes));
      } else {
        l.frames_per_cycle += 3;
        l.busy_us_per_cycle += 3.0 * FrameTimeUs(bus, 8);
      }
    }
    l.load = l.busy_us_per_cycle / period_us;
    out.push_back(l);
  }
  return out;
}

std::string DescribeLoads(const std::vector<BusLoad>& loads, double rate_hz) {
  std::string s;
  for (const BusLoad& l : loads) {
    char b[160];
    std::snprintf(b, sizeof b, "%s: %d joints, %d frames, %.1f us per %.0f us cycle = %.1f %%\n", l.interface.c_str(),
                  l.joints, l.frames_per_cycle, l.busy_us_per_cycle, 1e6 / rate_hz, 100.0 * l.load);
    s += b;
  }
  return s;
}

void CheckBusLoad(const Topology& t, double rate_hz, double limit) {
  for (const BusLoad& l : ComputeBusLoads(t, rate_hz)) {
    if (l.load <= limit) continue;
    char b[256];
    std::snprintf(b, sizeof b,
                  ": bus %s worst-case load %.1f %% at %.0f Hz exceeds the %.0f %% limit (%d joints, %d frames, %.1f us "
                  "of a %.0f us cycle)",
                  l.interface.c_str(), 100.0 * l.load, rate_hz, 100.0 * limit, l.joints, l.frames_per_cycle,
                  l.busy_us_per_cycle, 1e6 / rate_hz);
    throw core::ConfigError(t.origin + b);
  }
}

void ValidateTopology(const Topology& t) {
  if (t.buses.empty() || t.buses.size() > static_cast<std::size_t>(kMaxBuses))
    throw core::ConfigError(t.origin + ": buses must list 1.." + std::to_string(kMaxBuses) + " buses (has " +
                            std::to_string(t.buses.size()) + ")");
  if (!(t.command_timeout_ms >= 1.0 && t.command_timeout_ms <= 1000.0))
    throw core::ConfigError(t.origin + ": command_timeout_ms = " + G(t.command_timeout_ms) +
                            " is out of range [1, 1000] ms");
  std::set<std::string> names;
  std::array<int, core::kNumActuated> seen{};
  for (std::size_t b = 0; b < t.buses.size(); ++b) {
    const BusSpec& bus = t.buses[b];
    if (bus.interface.empty() || bus.interface.size() >= 16)
      throw core::ConfigError(Where(t, b, "interface") + " must be a network interface name of 1..15 characters");
    if (!names.insert(bus.interface).second)
      throw core::ConfigError(Where(t, b, "interface") + " = '" + bus.interface + "' is listed twice");
    if (!(bus.bitrate >= 1e4 && bus.bitrate <= 1e6))
      throw core::ConfigError(Where(t, b, "bitrate") + " = " + G(bus.bitrate) +
                              " is out of range [10000, 1000000] bit/s");
    if (bus.fd && !(bus.data_bitrate >= bus.bitrate && bus.data_bitrate <= 1.2e7))
      throw core::ConfigError(Where(t, b, "data_bitrate") + " = " + G(bus.data_bitrate) +
                              " is out of range [bitrate, 12000000] bit/s");
    if (bus.joints.size() > static_cast<std::size_t>(kMaxJointsPerBus))
      throw core::ConfigError(Where(t, b, "joints") + " lists " + std::to_string(bus.joints.size()) +
                              " drivers; at most " + std::to_string(kMaxJointsPerBus) + " per bus");
    std::set<std::uint32_t> nodes;
    for (std::size_t j = 0; j < bus.joints.size(); ++j) {
      const JointSpec& js = bus.joints[j];
      const int a = ActuatedIndex(js.name);
      if (a < 0) {
        std::string list;
        for (int k = 0; k < core::kNumActuated; ++k)
          list += std::string(k ? ", " : "") +
                  std::string(core::kJointNames[static_cast<std::size_t>(core::kActuatedJoint[static_cast<std::size_t>(k)])]);
        throw core::ConfigError(Where(t, b, "joints[" + std::to_string(j) + "].name") + " = '" + js.name +
                                "' is not an actuated joint (one of: " + list + ")");
      }
      if (js.actuated != a) throw core::ConfigError(JointWhere(t, b, j, "") + ": actuated index mismatch");
      if (seen[static_cast<std::size_t>(a)]++ != 0)
        throw core::ConfigError(JointWhere(t, b, j, "name") + ": joint listed more than once");
      if (js.node < 1 || js.node > kMaxNode)
        throw core::ConfigError(JointWhere(t, b, j, "id") + " = " + std::to_string(js.node) +
                                " is out of range [1, 127]");
      if (!nodes.insert(js.node).second)
        throw core::ConfigError(JointWhere(t, b, j, "id") + " = " + std::to_string(js.node) +
                                " is used twice on " + bus.interface + " (CAN ids must be unique per bus)");
      if (!(js.ratio >= 0.01 && js.ratio <= 100.0))
        throw core::ConfigError(JointWhere(t, b, j, "ratio") + " = " + G(js.ratio) +
                                " is out of range [0.01, 100]");
      CheckRange(js.ranges.q, JointWhere(t, b, j, "q"), false);
      CheckRange(js.ranges.qd, JointWhere(t, b, j, "qd"), false);
      CheckRange(js.ranges.kp, JointWhere(t, b, j, "kp"), true);
      CheckRange(js.ranges.kd, JointWhere(t, b, j, "kd"), true);
      CheckRange(js.ranges.tau, JointWhere(t, b, j, "tau"), false);
      if (!(js.damping_kd > 0.0 && js.damping_kd <= js.ranges.kd.max))
        throw core::ConfigError(JointWhere(t, b, j, "damping_kd") + " = " + G(js.damping_kd) +
                                " must be in (0, kd.max = " + G(js.ranges.kd.max) + "]");
    }
  }
  for (int a = 0; a < core::kNumActuated; ++a)
    if (seen[static_cast<std::size_t>(a)] == 0)
      throw core::ConfigError(t.origin + ": joint '" +
                              std::string(core::kJointNames[static_cast<std::size_t>(core::kActuatedJoint[static_cast<std::size_t>(a)])]) +
                              "' is on no bus (every actuated joint needs exactly one driver)");
  if (t.imu.bus < 0 || t.imu.bus >= static_cast<int>(t.buses.size()))
    throw core::ConfigError(t.origin + ": imu.bus must name one of the buses");
  if (t.imu.base_id < kReplyIdBase + kMaxNode + 1 || t.imu.base_id + 2 > CAN_SFF_MASK)
    throw core::ConfigError(t.origin + ": imu.id = " + std::to_string(t.imu.base_id) +
                            " must leave id..id+2 inside [0x180, 0x7FF] (clear of command ids 0x001-0x07F and reply "
                            "ids 0x101-0x17F)");
  if (!(t.imu.ranges.rate_rad_s > 0.0 && t.imu.ranges.rate_rad_s <= 100.0))
    throw core::ConfigError(t.origin + ": imu.rate_range_rad_s = " + G(t.imu.ranges.rate_rad_s) +
                            " is out of range (0, 100] rad/s");
  if (!(t.imu.ranges.accel_m_s2 > 0.0 && t.imu.ranges.accel_m_s2 <= 2000.0))
    throw core::ConfigError(t.origin + ": imu.accel_range_m_s2 = " + G(t.imu.ranges.accel_m_s2) +
                            " is out of range (0, 2000] m/s^2");
}

void ValidateAgainstRobot(const Topology& t, const core::RobotDescription& desc) {
  for (std::size_t b = 0; b < t.buses.size(); ++b) {
    for (std::size_t j = 0; j < t.buses[b].joints.size(); ++j) {
      const JointSpec& js = t.buses[b].joints[j];
      const auto& jd = desc.joints[static_cast<std::size_t>(core::kActuatedJoint[static_cast<std::size_t>(js.actuated)])];
      const double r = js.ratio;
      const double qa = r * (jd.lower - 0.1), qb = r * (jd.upper + 0.1);
      const double qlo = std::min(qa, qb), qhi = std::max(qa, qb);
      Require(js.ranges.q.min <= qlo && js.ranges.q.max >= qhi, JointWhere(t, b, j, "q"), js.ranges.q, qlo, qhi,
              "rad");
      const double v = 1.1 * jd.velocity * r;
      Require(js.ranges.qd.min <= -v && js.ranges.qd.max >= v, JointWhere(t, b, j, "qd"), js.ranges.qd, -v, v,
              "rad/s");
      const double e = jd.effort / r;
      Require(js.ranges.tau.min <= -e && js.ranges.tau.max >= e, JointWhere(t, b, j, "tau"), js.ranges.tau, -e, e,
              "N m");
    }
  }
}

void ValidateGains(const Topology& t, const core::ActuatedVector& kp, const core::ActuatedVector& kd,
                   const std::string& what) {
  for (const BusSpec& bus : t.buses) {
    for (const JointSpec& js : bus.joints) {
      const double r2 = js.ratio * js.ratio;
      const double kpa = kp(js.actuated) / r2, kda = kd(js.actuated) / r2;
      if (kpa > js.ranges.kp.max + 1e-9 || kpa < js.ranges.kp.min - 1e-9)
        throw core::ConfigError(what + ": kp of " + js.name + " = " + G(kp(js.actuated)) + " N m/rad (" +
                                G(kpa) + " at the actuator) is outside its driver's kp range [" +
                                G(js.ranges.kp.min) + ", " + G(js.ranges.kp.max) + "] (" + t.origin +
                                ")");
      if (kda > js.ranges.kd.max + 1e-9 || kda < js.ranges.kd.min - 1e-9)
        throw core::ConfigError(what + ": kd of " + js.name + " = " + G(kd(js.actuated)) + " N m s/rad (" +
                                G(kda) + " at the actuator) is outside its driver's kd range [" +
                                G(js.ranges.kd.min) + ", " + G(js.ranges.kd.max) + "] (" + t.origin +
                                ")");
    }
  }
}

int FindBus(const Topology& t, const std::string& interface) {
  for (std::size_t b = 0; b < t.buses.size(); ++b)
    if (t.buses[b].interface == interface) return static_cast<int>(b);
  return -1;
}

}  // namespace strider::hal::socketcan
