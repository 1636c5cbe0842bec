// SPDX-License-Identifier: MIT
// Topology: the shipped files, the worst-case bus-load arithmetic and refusal above 70 %, and parser errors that
// name the field.
#include "hal/socketcan/topology.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "control/core/status.hpp"
#include "firmware/loaders/can_topology_file.hpp"
#include "firmware/loaders/urdf_loader.hpp"
#include "tests/support/test_paths.hpp"

namespace strider::hal::socketcan {
namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string DefaultYaml() { return ReadFile(test::SourcePath("firmware/params/can_topology.yaml")); }

// Replaces the first occurrence of `from` in the default topology.
std::string Edited(const std::string& from, const std::string& to) {
  std::string s = DefaultYaml();
  const auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  if (p != std::string::npos) s.replace(p, from.size(), to);
  return s;
}

// The message of the ConfigError thrown by parsing `yaml` (empty when it parses).
std::string ParseError(const std::string& yaml) {
  try {
    (void)firmware::ParseTopologyYaml(yaml, "t.yaml");
  } catch (const core::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(TopologyTest, FrameTimesFollowTheDocumentedWorstCase) {
  BusSpec classic;
  classic.fd = false;
  classic.bitrate = 1e6;
  EXPECT_DOUBLE_EQ(FrameTimeUs(classic, 8), 135.0);  // 55 + 10 * 8 bits at 1 Mbit/s
  EXPECT_DOUBLE_EQ(FrameTimeUs(classic, 0), 55.0);
  BusSpec fd;
  fd.fd = true;
  fd.bitrate = 1e6;
  fd.data_bitrate = 5e6;
  // 1.25 (46 + 64) = 137.5 bits, of which 1.25 (23 + 64) = 108.75 at 5 Mbit/s: 28.75 + 21.75 us.
  EXPECT_NEAR(FrameTimeUs(fd, 8), 50.5, 1e-9);
  // 24 bytes use the 21-bit CRC: 1.25 (50 + 192) = 302.5 bits, 1.25 (27 + 192) = 273.75 at the data rate.
  EXPECT_NEAR(FrameTimeUs(fd, 24), 28.75 + 54.75, 1e-9);
  fd.data_bitrate = 1e6;  // no bit-rate switch: everything at the nominal rate
  EXPECT_NEAR(FrameTimeUs(fd, 8), 137.5, 1e-9);
}

TEST(TopologyTest, TheDefaultFdTopologyLoadsEachLimbBusToAbout61Percent) {
  const Topology t = firmware::LoadTopologyFile(test::SourcePath("firmware/params/can_topology.yaml"));
  ASSERT_EQ(t.buses.size(), 5U);
  EXPECT_EQ(t.imu.bus, 4);
  const auto loads = ComputeBusLoads(t, 1000.0);
  for (int b = 0; b < 4; ++b) {
    EXPECT_EQ(loads[static_cast<std::size_t>(b)].joints, 6);
    EXPECT_NEAR(loads[static_cast<std::size_t>(b)].load, 0.606, 1e-9) << t.buses[static_cast<std::size_t>(b)].interface;
  }
  EXPECT_NEAR(loads[4].load, (101.0 + 83.5) / 1000.0, 1e-9);  // neck + one 24-byte IMU frame
  EXPECT_NO_THROW(CheckBusLoad(t, 1000.0));
  // 800 Hz (the paper's rate): 48.5 %.
  EXPECT_NEAR(ComputeBusLoads(t, 800.0)[0].load, 0.4848, 1e-9);
  // The knees are the ratio-2 joints.
  for (const BusSpec& bus : t.buses)
    for (const JointSpec& j : bus.joints) EXPECT_EQ(j.ratio, j.name.find("knee") != std::string::npos ? 2.0 : 1.0) << j.name;
  const core::RobotDescription desc = config::LoadUrdf(test::ModelPath());
  EXPECT_NO_THROW(ValidateAgainstRobot(t, desc));
}

TEST(TopologyTest, TheClassicVariantIsRefusedAt1kHzWithTheFigure) {
  const Topology t = firmware::LoadTopologyFile(test::SourcePath("firmware/params/can_topology_classic.yaml"));
  const auto loads = ComputeBusLoads(t, 1000.0);
  EXPECT_NEAR(loads[0].load, 1.62, 1e-9);  // 6 x (135 + 135) us
  EXPECT_NEAR(loads[4].load, 0.675, 1e-9);  // neck 270 us + three 8-byte IMU frames
  try {
    CheckBusLoad(t, 1000.0);
    FAIL() << "the classic topology must be refused at 1 kHz";
  } catch (const core::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("can0"), std::string::npos) << m;
    EXPECT_NE(m.find("162.0 %"), std::string::npos) << m;
    EXPECT_NE(m.find("70 %"), std::string::npos) << m;
  }
  // The same buses are fine at a rate that fits: 6 joints need <= 432 Hz at 70 %.
  EXPECT_NO_THROW(CheckBusLoad(t, 400.0));
}

TEST(TopologyTest, ParserErrorsNameTheField) {
  EXPECT_EQ(ParseError(DefaultYaml()), "");
  const struct {
    const char* from;
    const char* to;
    const char* expect;
  } cases[] = {
      {"command_timeout_ms: 20", "command_timeout_ms: 20\nbogus_key: 1", "bogus_key"},
      {"command_timeout_ms: 20", "command_timeout_ms: 5000", "command_timeout_ms"},
      {"{name: l_hip_aa,      id: 2,", "{name: l_hip_aa,      id: 1,", "used twice on can0"},
      {"{name: l_hip_aa,      id: 2,", "{name: l_hip_aa,      id: 200,", "id"},
      {"{name: l_hip_aa,      id: 2,", "{name: l_hip_ie,      id: 2,", "more than once"},
      {"{name: l_hip_aa,      id: 2,", "{name: l_hip_xx,      id: 2,", "not an actuated joint"},
      {"profile: hip_aa}", "profile: nope}", "not a profile"},
      {"{name: hip_ie,      q: [-1.2, 1.2]", "{name: hip_ie,      q: [1.2, -1.2]", "min < max"},
      {"kp: [0, 1000], kd: [0, 25], tau: [-50, 50]", "kp: [-1, 1000], kd: [0, 25], tau: [-50, 50]", "must be >= 0"},
      {"imu: {bus: can4", "imu: {bus: can9", "imu.bus"},
      {"imu: {bus: can4, id: 0x180", "imu: {bus: can4, id: 0x101", "imu.id"},
      {"    bitrate: 1000000", "    bitrate: 2000000", "bitrate"},
      {"  - interface: can1", "  - interface: can0", "listed twice"},
      {"ratio: 2}", "ratio: 0}", "ratio"},
  };
  for (const auto& c : cases) {
    const std::string err = ParseError(Edited(c.from, c.to));
    EXPECT_NE(err.find(c.expect), std::string::npos) << "edit '" << c.from << "' -> '" << c.to << "': " << err;
    EXPECT_NE(err.find("t.yaml"), std::string::npos) << err;
  }
  // A joint missing from every bus.
  const std::string err = ParseError(Edited("      - {name: l_ankle_ie,    id: 6, profile: ankle_ie}\n", ""));
  EXPECT_NE(err.find("'l_ankle_ie' is on no bus"), std::string::npos) << err;
  EXPECT_NE(ParseError("buses: [").find("malformed YAML"), std::string::npos);
}

TEST(TopologyTest, RangesMustCoverTheRobotsLimits) {
  const core::RobotDescription desc = config::LoadUrdf(test::ModelPath());
  // The knee actuator sees twice the joint range: [-0.6, 3.6] covers 2 x [-0.087 - 0.1, 1.527 + 0.1]; [0, 3] not.
  const Topology narrow = firmware::ParseTopologyYaml(Edited("q: [-0.6, 3.6]", "q: [0.0, 3.0]"), "t.yaml");
  try {
    ValidateAgainstRobot(narrow, desc);
    FAIL();
  } catch (const core::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("l_knee_fe_jd"), std::string::npos) << m;
    EXPECT_NE(m.find(".q"), std::string::npos) << m;
  }
  const Topology weak = firmware::ParseTopologyYaml(Edited("tau: [-85, 85]", "tau: [-60, 60]"), "t.yaml");
  EXPECT_THROW(ValidateAgainstRobot(weak, desc), core::ConfigError);  // 163.4 / 2 = 81.7 N m needed
}

TEST(TopologyTest, GainsMustFitTheDriversRanges) {
  const Topology t = firmware::ParseTopologyYaml(DefaultYaml(), "t.yaml");
  core::ActuatedVector kp = core::ActuatedVector::Constant(10.0), kd = core::ActuatedVector::Constant(0.1);
  EXPECT_NO_THROW(ValidateGains(t, kp, kd, "test gains"));
  kp(3) = 2000.0;  // left knee (jd): 2000 / 4 = 500 at the actuator: the top of its range
  EXPECT_NO_THROW(ValidateGains(t, kp, kd, "test gains"));
  kp(3) = 2004.0;
  try {
    ValidateGains(t, kp, kd, "test gains");
    FAIL();
  } catch (const core::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("test gains: kp of l_knee_fe_jd"), std::string::npos) << m;
  }
}

TEST(TopologyTest, InterfacesCanBeRenamedForVirtualCan) {
  Topology t = firmware::ParseTopologyYaml(DefaultYaml(), "t.yaml");
  firmware::RenameInterfaces("vcan0,vcan1,vcan2,vcan3,vcan4", &t);
  EXPECT_EQ(t.buses[3].interface, "vcan3");
  EXPECT_EQ(FindBus(t, "vcan4"), 4);
  EXPECT_THROW(firmware::RenameInterfaces("vcan0,vcan1", &t), core::ConfigError);
  EXPECT_THROW(firmware::RenameInterfaces("a,a,b,c,d", &t), core::ConfigError);
}

}  // namespace
}  // namespace strider::hal::socketcan
