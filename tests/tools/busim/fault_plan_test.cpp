// SPDX-License-Identifier: MIT
// Fault plans from flags and YAML, and their resolution against the topology.
#include "tools/busim/fault_plan.hpp"

#include <gtest/gtest.h>

#include "control/core/status.hpp"
#include "firmware/loaders/can_topology_file.hpp"
#include "tests/support/test_paths.hpp"

namespace strider::busim {
namespace {

hal::socketcan::Topology Topo() {
  return firmware::LoadTopologyFile(test::SourcePath("firmware/params/can_topology.yaml"));
}

TEST(FaultPlanTest, ParsesFlagSpecs) {
  auto f = ParseFaultFlags("silent:r_ankle_fe@2.0;drop:can1@1+0.5,fraction=0.3,dir=tx;driver_error:l_hip_fe@1,flags=0x04");
  ASSERT_EQ(f.size(), 3U);
  EXPECT_EQ(f[0].kind, FaultKind::kSilent);
  EXPECT_EQ(f[0].target, "r_ankle_fe");
  EXPECT_DOUBLE_EQ(f[0].start_s, 2.0);
  EXPECT_FALSE(std::isfinite(f[0].duration_s));
  EXPECT_EQ(f[1].kind, FaultKind::kDrop);
  EXPECT_DOUBLE_EQ(f[1].duration_s, 0.5);
  EXPECT_DOUBLE_EQ(f[1].fraction, 0.3);
  EXPECT_EQ(f[1].direction, Direction::kTx);
  EXPECT_EQ(f[2].flags, 0x04);
  ResolveFaults(Topo(), 0.001, &f);
  EXPECT_EQ(f[0].bus, 1);
  EXPECT_EQ(f[0].actuated, 10);
  EXPECT_EQ(f[0].start_step, 2000);
  EXPECT_EQ(f[1].bus, 1);
  EXPECT_EQ(f[1].actuated, -1);
  EXPECT_EQ(f[1].end_step, 1500);
}

TEST(FaultPlanTest, ParsesYaml) {
  auto f = ParseFaultYaml(
      "faults:\n"
      "  - {kind: bus_off, target: can2, start_s: 1.5}\n"
      "  - {kind: corrupt, target: neck_pitch, start_s: 1, mode: length}\n"
      "  - {kind: out_of_range, target: l_knee_fe_jd, start_s: 1, field: velocity}\n"
      "  - {kind: delay, target: r_hip_aa, start_s: 1, cycles: 7}\n",
      "f.yaml");
  ASSERT_EQ(f.size(), 4U);
  EXPECT_EQ(f[1].mode, CorruptMode::kLength);
  EXPECT_EQ(f[2].field, Field::kVelocity);
  EXPECT_EQ(f[3].cycles, 7);
  EXPECT_NO_THROW(ResolveFaults(Topo(), 0.001, &f));
}

TEST(FaultPlanTest, RejectsBadSpecsWithAMessage) {
  const char* bad[] = {"silent:r_ankle_fe", "nosuch:can0@1", "drop:can0@x", "drop:can0@1,fraction=2",
                       "drop:can0@1,bogus=1", "delay:can0@1,cycles=0"};
  for (const char* b : bad) EXPECT_THROW(ParseFaultFlags(b), core::ConfigError) << b;
  EXPECT_THROW(ParseFaultYaml("faults:\n  - {kind: silent, target: x, start_s: 1, extra: 2}\n", "f.yaml"),
               core::ConfigError);
  auto wrong_target = ParseFaultFlags("bus_off:l_hip_ie@1");
  EXPECT_THROW(ResolveFaults(Topo(), 0.001, &wrong_target), core::ConfigError);
  auto joint_needed = ParseFaultFlags("silent:can0@1");
  EXPECT_THROW(ResolveFaults(Topo(), 0.001, &joint_needed), core::ConfigError);
  auto unknown = ParseFaultFlags("silent:l_toe@1");
  EXPECT_THROW(ResolveFaults(Topo(), 0.001, &unknown), core::ConfigError);
}

}  // namespace
}  // namespace strider::busim
