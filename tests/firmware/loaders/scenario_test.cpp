// SPDX-License-Identifier: MIT
#include "firmware/loaders/scenario.hpp"

#include <gtest/gtest.h>

#include "control/core/status.hpp"

namespace strider::firmware {
namespace {

std::string ErrorOf(const std::string& yaml) {
  try {
    ParseScenario(yaml, "s.yaml");
  } catch (const core::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioTest, BuiltinsLoadWithThePaperSettings) {
  const Scenario stand = LoadScenario("stand");
  EXPECT_EQ(stand.name, "stand");
  EXPECT_FALSE(stand.walk.enabled);
  const Scenario ob = LoadScenario("obstacle");
  ASSERT_EQ(ob.obstacles.size(), 1u);
  EXPECT_EQ(ob.obstacles[0].shape, core::ShapeType::kSphere);
  EXPECT_DOUBLE_EQ(ob.obstacles[0].size.x(), 0.3);
  EXPECT_DOUBLE_EQ(ob.obstacles[0].move_start_s, 2.0);
  EXPECT_DOUBLE_EQ(ob.obstacles[0].move_duration_s, 2.0);
  EXPECT_DOUBLE_EQ(ob.obstacles[0].stop_xyz.y(), 0.0);
  ASSERT_TRUE(ob.goal_x_m.has_value());
  const Scenario push = LoadScenario("push");
  ASSERT_EQ(push.pushes.size(), 2u);
  EXPECT_DOUBLE_EQ(push.pushes[0].force_n.x(), 97.5);
  EXPECT_GE(LoadScenario("walk").walk.steps, 12);
}

TEST(ScenarioTest, UnknownKeysAreErrorsNamingTheKey) {
  EXPECT_NE(ErrorOf("name: a\nduration_s: 3\nspeed: 2\n").find("speed"), std::string::npos);
  const auto e = ErrorOf("name: a\nduration_s: 3\nwalk: {steps: 2, step_length_m: 0.2, step_width_m: 0.2, "
                         "step_time_s: 0.75, start_s: 1, stride: 3}\n");
  EXPECT_NE(e.find("walk.stride"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
  // Keys that are lists or maps (found by fuzz_topology_parser) are errors naming where they are, not a crash.
  const auto seq_key = ErrorOf("name: a\nduration_s: 3\n[x, y]: 1\n");
  EXPECT_NE(seq_key.find("not a plain name (line 3)"), std::string::npos) << seq_key;
  const auto map_key = ErrorOf("name: a\nduration_s: 3\nwalk: {steps: 2, step_length_m: 0.2, step_width_m: 0.2, "
                               "step_time_s: 0.75, start_s: 1, {k: v}: 2}\n");
  EXPECT_NE(map_key.find("walk has a key that is not a plain name"), std::string::npos) << map_key;
}

TEST(ScenarioTest, OutOfRangeValuesNameTheFieldAndTheRange) {
  const auto e = ErrorOf("name: a\nduration_s: 3\nwalk: {steps: 2, step_length_m: 1.5, step_width_m: 0.2, "
                         "step_time_s: 0.75, start_s: 1}\n");
  EXPECT_NE(e.find("walk.step_length_m = 1.5 is out of range [-0.3, 0.4] m"), std::string::npos) << e;
  EXPECT_NE(ErrorOf("name: a\nduration_s: -1\n").find("duration_s"), std::string::npos);
  const auto r = ErrorOf("name: a\nduration_s: 3\nobstacles:\n  - {shape: sphere, radius_m: 0, start_xyz: [0,0,0]}\n");
  EXPECT_NE(r.find("obstacles[0].radius_m"), std::string::npos) << r;
  const auto sh = ErrorOf("name: a\nduration_s: 3\nobstacles:\n  - {shape: cone, start_xyz: [0,0,0]}\n");
  EXPECT_NE(sh.find("not one of: sphere, cylinder, box"), std::string::npos) << sh;
}

TEST(ScenarioTest, MissingFieldsAndMalformedYamlAreReported) {
  EXPECT_NE(ErrorOf("duration_s: 3\n").find("name is missing"), std::string::npos);
  EXPECT_NE(ErrorOf("name: a\nduration_s: [3\n").find("malformed YAML"), std::string::npos);
  EXPECT_NE(ErrorOf("name: a\nduration_s: 3\npushes:\n  - {at_s: 1, force_n: [1, 2]}\n").find("pushes[0].force_n"),
            std::string::npos);
  EXPECT_NE(ErrorOf("- a\n- b\n").find("mapping"), std::string::npos);
  EXPECT_THROW(LoadScenario("no_such_scenario"), core::ConfigError);
  EXPECT_THROW(LoadScenario("/nonexistent/x.yaml"), core::ConfigError);
}

TEST(ScenarioTest, WrittenScenariosReadBackToTheSameValues) {
  Scenario s = LoadScenario("obstacle");
  s.pushes.push_back(PushSpec{3.25, core::Vec3(10.5, -3.0, 0.0), 0.1});
  ObstacleSpec box;
  box.shape = core::ShapeType::kBox;
  box.size = core::Vec3(0.1, 0.2, 0.3);
  box.start_xyz = core::Vec3(1.0 / 3.0, 2.0, 0.3);
  box.stop_xyz = core::Vec3(1.0, 0.0, 0.3);
  box.move_start_s = 1.5;
  box.move_duration_s = 2.0;
  s.obstacles.push_back(box);
  const Scenario r = ParseScenario(ScenarioToYaml(s), "round.yaml");
  EXPECT_EQ(r.name, s.name);
  EXPECT_EQ(r.walk.steps, s.walk.steps);
  EXPECT_EQ(r.walk.step_length_m, s.walk.step_length_m);
  ASSERT_EQ(r.obstacles.size(), 2u);
  EXPECT_EQ(r.obstacles[1].shape, core::ShapeType::kBox);
  EXPECT_EQ(r.obstacles[1].start_xyz, s.obstacles[1].start_xyz);  // bit-exact (17 digits)
  ASSERT_EQ(r.pushes.size(), 1u);
  EXPECT_EQ(r.pushes[0].force_n, s.pushes[0].force_n);
  EXPECT_EQ(r.goal_x_m, s.goal_x_m);
}

TEST(ScenarioTest, GoalFormOfWalkReadsAndReadsBack) {
  const Scenario s = ParseScenario("name: g\nduration_s: 20\nwalk: {goal: [2.0, -1.0, 1.5], max_steps: 40, "
                                   "timeout_s: 15}\n", "g.yaml");
  ASSERT_TRUE(s.walk.enabled);
  ASSERT_TRUE(s.walk.goal.has_value());
  EXPECT_DOUBLE_EQ(s.walk.goal->x(), 2.0);
  EXPECT_DOUBLE_EQ(s.walk.goal->y(), -1.0);
  EXPECT_DOUBLE_EQ(s.walk.goal->z(), 1.5);
  EXPECT_DOUBLE_EQ(s.walk.step_time_s, 0.75);  // defaults
  EXPECT_DOUBLE_EQ(s.walk.start_s, 1.0);
  EXPECT_DOUBLE_EQ(s.walk.max_step_length_m, 0.2);
  EXPECT_EQ(s.walk.max_steps, 40);
  EXPECT_DOUBLE_EQ(s.walk.timeout_s, 15.0);
  const Scenario back = ParseScenario(ScenarioToYaml(s), "back.yaml");
  ASSERT_TRUE(back.walk.goal.has_value());
  EXPECT_EQ(*back.walk.goal, *s.walk.goal);
  EXPECT_EQ(back.walk.max_steps, 40);
}

TEST(ScenarioTest, GoalFormErrorsNameTheField) {
  const std::string head = "name: g\nduration_s: 20\nwalk: {";
  EXPECT_NE(ErrorOf(head + "goal: [1, 0, 0], steps: 4}\n").find("steps"), std::string::npos);
  EXPECT_NE(ErrorOf(head + "goal: [1, 0]}\n").find("goal"), std::string::npos);
  const std::string yaw = ErrorOf(head + "goal: [1, 0, 4.0]}\n");
  EXPECT_NE(yaw.find("yaw"), std::string::npos) << yaw;
  EXPECT_NE(ErrorOf(head + "goal: [1, 0, 0], max_step_length_m: 0.5}\n").find("max_step_length_m"),
            std::string::npos);
  EXPECT_NE(ErrorOf(head + "goal: [1, 0, 0], timeout_s: -1}\n").find("timeout_s"), std::string::npos);
}

TEST(ScenarioTest, EndWhenSettledReadsBackAndItsErrorsNameTheKey) {
  const std::string walk = "name: e\nduration_s: 20\nwalk: {goal: [1, 0, 0]}\n";
  const Scenario s = ParseScenario(walk + "end_when_settled_s: 2.5\n", "e.yaml");
  ASSERT_TRUE(s.end_when_settled_s.has_value());
  EXPECT_DOUBLE_EQ(*s.end_when_settled_s, 2.5);
  const Scenario back = ParseScenario(ScenarioToYaml(s), "back.yaml");
  EXPECT_EQ(back.end_when_settled_s, s.end_when_settled_s);
  EXPECT_FALSE(ParseScenario(walk, "e.yaml").end_when_settled_s.has_value()) << "absent: the run lasts duration_s";
  const std::string range = ErrorOf(walk + "end_when_settled_s: 0.1\n");
  EXPECT_NE(range.find("end_when_settled_s"), std::string::npos) << range;
  EXPECT_NE(range.find("0.5"), std::string::npos) << range;
  const std::string no_walk = ErrorOf("name: e\nduration_s: 20\nend_when_settled_s: 2\n");
  EXPECT_NE(no_walk.find("needs a walk"), std::string::npos) << no_walk;
  const std::string cmds = ErrorOf(walk + "end_when_settled_s: 2\ncommands:\n  - {at_s: 2, stop: true}\n");
  EXPECT_NE(cmds.find("commands"), std::string::npos) << cmds;
}

}  // namespace
}  // namespace strider::firmware
