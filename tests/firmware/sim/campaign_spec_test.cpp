// SPDX-License-Identifier: MIT
// Campaign files: `extends:` (another campaign's parameters with this file's keys on top) and its errors; the
// held-out and reference campaigns resolve to obstacles.yaml's parameters with their own seed and run count; the
// push campaign has obstacles.yaml's scenes with one push each inside its ranges, and bad push ranges are refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>

#include "control/core/status.hpp"
#include "firmware/sim/campaign.hpp"

namespace strider::firmware {
namespace {

namespace fs = std::filesystem;

const std::string kCampaigns = std::string(STRIDER_SOURCE_DIR) + "/firmware/campaigns/";

class CampaignSpecTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("campaign_spec_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    Write("parent.yaml",
          "name: parent\nkind: obstacles\nseed: 5\njobs: 2\nbase: obstacle_goal.yaml\nduration_s: 20\n"
          "obstacles:\n  runs: 10\n  count: [1, 3]\n  radius_m: [0.2, 0.45]\n  speed_mps: [0.1, 0.8]\n");
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  std::string ErrorOf(const std::string& name, const std::string& text) {
    try {
      (void)LoadCampaign(Write(name, text));
    } catch (const core::ConfigError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

// obstacle_goal.yaml is resolved next to the campaign file: copy it beside the temporary campaigns.
TEST_F(CampaignSpecTest, ExtendsKeepsTheParentsParametersAndOverridesTheGivenKeys) {
  fs::copy_file(kCampaigns + "obstacle_goal.yaml", dir_ / "obstacle_goal.yaml");
  const CampaignSpec parent = LoadCampaign((dir_ / "parent.yaml").string());
  const CampaignSpec child =
      LoadCampaign(Write("child.yaml", "name: child\nextends: parent.yaml\nseed: 9\nobstacles:\n  runs: 40\n"));
  EXPECT_EQ(child.name, "child");
  EXPECT_EQ(child.kind, "obstacles");
  EXPECT_EQ(child.seed, 9u);
  EXPECT_EQ(child.jobs, 2);
  EXPECT_EQ(child.obstacles.runs, 40);
  EXPECT_EQ(child.obstacles.count.hi, 3.0);
  EXPECT_EQ(child.obstacles.radius_m.hi, 0.45);
  EXPECT_EQ(child.obstacles.speed_mps.hi, 0.8);
  EXPECT_EQ(child.obstacles.entry_time_s.lo, parent.obstacles.entry_time_s.lo);
  EXPECT_EQ(child.base.duration_s, 20.0);
  EXPECT_EQ(ScenarioToYaml(child.base), ScenarioToYaml(parent.base));
  // Two levels, the middle one overriding the duration and a range.
  Write("middle.yaml", "name: middle\nextends: parent.yaml\nduration_s: 25\nobstacles: {count: [2, 2]}\n");
  const CampaignSpec leaf = LoadCampaign(Write("leaf.yaml", "name: leaf\nextends: middle.yaml\njobs: 1\n"));
  EXPECT_EQ(leaf.base.duration_s, 25.0);
  EXPECT_EQ(leaf.obstacles.count.lo, 2.0);
  EXPECT_EQ(leaf.obstacles.runs, 10);
  EXPECT_EQ(leaf.seed, 5u);
  EXPECT_EQ(leaf.jobs, 1);
}

TEST_F(CampaignSpecTest, ExtendsErrorsNameTheKey) {
  fs::copy_file(kCampaigns + "obstacle_goal.yaml", dir_ / "obstacle_goal.yaml");
  std::string e = ErrorOf("a.yaml", "name: a\nextends: parent.yaml\nbase: walk\n");
  EXPECT_NE(e.find("a.yaml: base is not allowed with extends"), std::string::npos) << e;
  e = ErrorOf("b.yaml", "name: b\nextends: parent.yaml\nkind: push_map\n");
  EXPECT_NE(e.find("b.yaml: kind must be the extended campaign's (obstacles)"), std::string::npos) << e;
  e = ErrorOf("c.yaml", "name: c\nextends: parent.yaml\nobstacles: {runs: 0}\n");
  EXPECT_NE(e.find("obstacles.runs"), std::string::npos) << e;
  e = ErrorOf("d.yaml", "name: d\nextends: missing.yaml\n");
  EXPECT_NE(e.find("missing.yaml"), std::string::npos) << e;
  e = ErrorOf("e.yaml", "name: e\nextends: parent.yaml\nobstacles: {runs: 3, speed: 2}\n");
  EXPECT_NE(e.find("speed"), std::string::npos) << e;
  Write("loop_b.yaml", "name: loop_b\nextends: loop_a.yaml\n");
  e = ErrorOf("loop_a.yaml", "name: loop_a\nextends: loop_b.yaml\n");
  EXPECT_NE(e.find("extends nests more than 4 campaign files"), std::string::npos) << e;
  e = ErrorOf("f.yaml", "name: f\nkind: obstacles\nbase: obstacle_goal.yaml\n");  // no extends: obstacles required
  EXPECT_NE(e.find("obstacles"), std::string::npos) << e;
}

TEST(CampaignFilesTest, HeldOutAndReferenceCampaignsAreObstaclesYamlWithAnotherSeed) {
  const CampaignSpec s1 = LoadCampaign(kCampaigns + "obstacles.yaml");
  const CampaignSpec s2 = LoadCampaign(kCampaigns + "obstacles_seed2.yaml");
  const CampaignSpec s3 = LoadCampaign(kCampaigns + "obstacles_500.yaml");
  EXPECT_EQ(s1.seed, 1u);
  EXPECT_EQ(s2.seed, 2u);
  EXPECT_EQ(s3.seed, 3u);
  EXPECT_EQ(s2.obstacles.runs, 100);
  EXPECT_EQ(s3.obstacles.runs, 500);
  EXPECT_EQ(s3.jobs, 1);
  for (const CampaignSpec* s : {&s2, &s3}) {
    EXPECT_EQ(ScenarioToYaml(s->base), ScenarioToYaml(s1.base));
    const ObstacleCampaign& a = s1.obstacles;
    const ObstacleCampaign& b = s->obstacles;
    for (const auto& [ra, rb] : {std::pair{a.count, b.count}, std::pair{a.radius_m, b.radius_m},
                                 std::pair{a.entry_time_s, b.entry_time_s}, std::pair{a.speed_mps, b.speed_mps},
                                 std::pair{a.stop_x_m, b.stop_x_m}, std::pair{a.stop_offset_m, b.stop_offset_m},
                                 std::pair{a.start_distance_m, b.start_distance_m}}) {
      EXPECT_EQ(ra.lo, rb.lo);
      EXPECT_EQ(ra.hi, rb.hi);
    }
    EXPECT_EQ(a.goal_clearance_m, b.goal_clearance_m);
  }
}

// The wide tuning campaign (seed 7) and the second held-out one (seed 11) are the wide one with another seed.
TEST(CampaignFilesTest, TheWideTuningCampaignIsTheWideOneWithAnotherSeed) {
  const CampaignSpec w = LoadCampaign(kCampaigns + "obstacles_wide.yaml");
  EXPECT_EQ(w.seed, 1u);
  for (const auto& [file, seed] : {std::pair<const char*, unsigned>{"obstacles_wide_tune.yaml", 7u},
                                   std::pair<const char*, unsigned>{"obstacles_wide_seed11.yaml", 11u}}) {
    const CampaignSpec t = LoadCampaign(kCampaigns + file);
    EXPECT_EQ(t.seed, seed) << file;
    EXPECT_EQ(t.obstacles.runs, w.obstacles.runs) << file;
    EXPECT_EQ(ScenarioToYaml(t.base), ScenarioToYaml(w.base)) << file;
    EXPECT_EQ(t.obstacles.count.hi, w.obstacles.count.hi) << file;
    EXPECT_EQ(t.obstacles.radius_m.hi, w.obstacles.radius_m.hi) << file;
    EXPECT_EQ(t.obstacles.speed_mps.hi, w.obstacles.speed_mps.hi) << file;
    EXPECT_EQ(t.obstacles.stop_offset_m.lo, w.obstacles.stop_offset_m.lo) << file;
  }
}

TEST(CampaignFilesTest, ThePushCampaignHasTheFirstScenesOfObstaclesYamlEachWithOnePushInItsRanges) {
  const CampaignSpec s1 = LoadCampaign(kCampaigns + "obstacles.yaml");
  const CampaignSpec pu = LoadCampaign(kCampaigns + "obstacles_push.yaml");
  EXPECT_EQ(pu.seed, s1.seed);
  EXPECT_EQ(pu.obstacles.runs, 40);
  EXPECT_EQ(s1.obstacles.push_impulse_ns.hi, 0.0);  // no pushes unless asked for
  double min_dir = 180.0, max_dir = -180.0;
  for (int i = 0; i < pu.obstacles.runs; ++i) {
    const Scenario a = GenerateObstacleRun(s1, i), b = GenerateObstacleRun(pu, i);
    EXPECT_TRUE(a.pushes.empty()) << i;
    ASSERT_EQ(b.pushes.size(), 1u) << i;
    // The same scene: obstacles, goal and duration.
    ASSERT_EQ(a.obstacles.size(), b.obstacles.size()) << i;
    for (std::size_t k = 0; k < a.obstacles.size(); ++k) {
      EXPECT_EQ(a.obstacles[k].start_xyz, b.obstacles[k].start_xyz) << i;
      EXPECT_EQ(a.obstacles[k].stop_xyz, b.obstacles[k].stop_xyz) << i;
      EXPECT_EQ(a.obstacles[k].move_start_s, b.obstacles[k].move_start_s) << i;
      EXPECT_EQ(a.obstacles[k].size, b.obstacles[k].size) << i;
    }
    ASSERT_TRUE(b.walk.goal.has_value());
    EXPECT_EQ(*a.walk.goal, *b.walk.goal) << i;
    EXPECT_EQ(a.duration_s, b.duration_s) << i;
    const PushSpec& p = b.pushes[0];
    const double impulse = p.force_n.norm() * p.duration_s;
    EXPECT_GE(impulse, 2.0 - 1e-9) << i;
    EXPECT_LE(impulse, 6.0 + 1e-9) << i;
    EXPECT_GE(p.at_s, 2.0) << i;
    EXPECT_LE(p.at_s, 10.0) << i;
    EXPECT_DOUBLE_EQ(p.duration_s, 0.1);
    EXPECT_EQ(p.force_n.z(), 0.0);
    const double dir = std::atan2(p.force_n.y(), p.force_n.x()) * 180.0 / M_PI;
    min_dir = std::min(min_dir, dir);
    max_dir = std::max(max_dir, dir);
  }
  EXPECT_LT(min_dir, -120.0);  // directions all around
  EXPECT_GT(max_dir, 120.0);
  // The hard version: the same scenes, push times and directions, impulses 4-8 N s.
  const CampaignSpec hard = LoadCampaign(kCampaigns + "obstacles_push_hard.yaml");
  EXPECT_EQ(hard.obstacles.runs, pu.obstacles.runs);
  for (int i = 0; i < hard.obstacles.runs; ++i) {
    const Scenario a = GenerateObstacleRun(pu, i), b = GenerateObstacleRun(hard, i);
    ASSERT_EQ(b.pushes.size(), 1u) << i;
    EXPECT_EQ(a.pushes[0].at_s, b.pushes[0].at_s) << i;
    EXPECT_NEAR(a.pushes[0].force_n.normalized().dot(b.pushes[0].force_n.normalized()), 1.0, 1e-12) << i;
    const double impulse = b.pushes[0].force_n.norm() * b.pushes[0].duration_s;
    EXPECT_GE(impulse, 4.0 - 1e-9) << i;
    EXPECT_LE(impulse, 8.0 + 1e-9) << i;
  }
}

TEST_F(CampaignSpecTest, PushRangesAreCheckedAgainstTheRun) {
  fs::copy_file(kCampaigns + "obstacle_goal.yaml", dir_ / "obstacle_goal.yaml");
  std::string e = ErrorOf("p.yaml", "name: p\nextends: parent.yaml\nobstacles: {push_impulse_ns: [1, 300]}\n");
  EXPECT_NE(e.find("obstacles.push_impulse_ns"), std::string::npos) << e;
  EXPECT_NE(e.find("[0, 200] N s"), std::string::npos) << e;
  e = ErrorOf("q.yaml", "name: q\nextends: parent.yaml\nobstacles: {push_impulse_ns: 4, push_time_s: [2, 20]}\n");
  EXPECT_NE(e.find("obstacles.push_time_s = [2, 20] s: a push must end before the run's 20 s"), std::string::npos)
      << e;
  e = ErrorOf("r.yaml", "name: r\nextends: parent.yaml\nobstacles: {push_impulse_ns: 4, push_duration_s: 0}\n");
  EXPECT_NE(e.find("obstacles.push_duration_s"), std::string::npos) << e;
  // Without an impulse range the time range is not checked (no push is drawn).
  EXPECT_EQ(ErrorOf("s.yaml", "name: s\nextends: parent.yaml\nobstacles: {push_time_s: [2, 20]}\n"), "");
}

}  // namespace
}  // namespace strider::firmware
