// SPDX-License-Identifier: MIT
#include "firmware/loaders/urdf_loader.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "control/core/status.hpp"
#include "tests/support/test_paths.hpp"

namespace strider::config {
namespace {

std::string ModelText() {
  std::ifstream in(test::ModelPath());
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Expects ParseUrdf to throw a ConfigError whose message contains every fragment.
void ExpectRejected(const std::string& xml, std::initializer_list<const char*> fragments) {
  try {
    ParseUrdf(xml, "test.urdf");
    FAIL() << "accepted a bad model";
  } catch (const core::ConfigError& e) {
    const std::string msg = e.what();
    for (const char* f : fragments) EXPECT_NE(msg.find(f), std::string::npos) << "message: " << msg;
  }
}

TEST(UrdfLoaderTest, LoadsTheProjectModel) {
  const auto d = LoadUrdf(test::ModelPath());
  EXPECT_NEAR(d.total_mass(), 39.153358, 1e-5);
  EXPECT_EQ(d.joints[4].name.view(), "l_knee_fe_jd");
  EXPECT_EQ(d.joints[4].parent_body, 4);  // jd hangs from the body moved by jp (joint 3)
  EXPECT_DOUBLE_EQ(d.joints[4].effort, 163.4);
  EXPECT_DOUBLE_EQ(d.joints[3].effort, 0.0);
  EXPECT_EQ(d.num_collisions, 25);
  EXPECT_EQ(d.num_frames, 40);
  // knee_adj_link (0.156 kg) is merged into the body of knee_fe_jp (0.211 kg); the gripper into wrist_pitch.
  EXPECT_NEAR(d.bodies[4].mass, 0.211 + 0.156, 1e-8);
  EXPECT_NEAR(d.bodies[20].mass, 0.498, 1e-8);
  const int foot = d.FindFrame("l_foot_contact");
  ASSERT_GE(foot, 0);
  EXPECT_EQ(d.frames[static_cast<std::size_t>(foot)].body, 7);  // l_ankle_ie is joint 6
  EXPECT_NEAR(d.frames[static_cast<std::size_t>(foot)].X_BF.p.z(), -0.0877995, 1e-12);
  for (const auto& b : d.bodies) EXPECT_GT(b.inertia.llt().matrixL().toDenseMatrix().diagonal().minCoeff(), 0.0);
}

TEST(UrdfLoaderTest, RejectsAMissingJointNamingIt) {
  std::string xml = std::regex_replace(ModelText(), std::regex("name=\"neck_pitch\" type=\"revolute\""),
                                       "name=\"neck_pitch\" type=\"fixed\"");
  ExpectRejected(xml, {"neck_pitch", "revolute"});
  xml = std::regex_replace(ModelText(), std::regex("joint name=\"r_wrist_ps\""), "joint name=\"r_wrist_roll\"");
  ExpectRejected(xml, {"r_wrist_ps", "missing"});
}

TEST(UrdfLoaderTest, RejectsNonPositiveMassNamingTheLink) {
  const std::string xml =
      std::regex_replace(ModelText(), std::regex("<mass value=\"5\"/>"), "<mass value=\"-5\"/>", std::regex_constants::format_first_only);
  ExpectRejected(xml, {"l_hip_fe_link", "mass"});
}

TEST(UrdfLoaderTest, RejectsANonPositiveDefiniteInertiaNamingTheLink) {
  const std::string xml = std::regex_replace(ModelText(), std::regex("ixx=\"0.06102151\""), "ixx=\"-0.06102151\"",
                                             std::regex_constants::format_first_only);
  ASSERT_NE(xml, ModelText());
  ExpectRejected(xml, {"l_hip_fe_link", "positive definite"});
}

TEST(UrdfLoaderTest, RejectsAnUnknownMovableJoint) {
  std::string xml = ModelText();
  xml.replace(xml.rfind("</robot>"), 8,
              "<joint name=\"extra\" type=\"revolute\"><parent link=\"torso_link\"/><child link=\"x\"/>"
              "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"1\"/></joint>"
              "<link name=\"x\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" "
              "izz=\"1\"/></inertial></link></robot>");
  ExpectRejected(xml, {"extra", "not in the compiled model"});
}

TEST(UrdfLoaderTest, RejectsMeshesAndInconsistentLimits) {
  std::string xml = std::regex_replace(ModelText(), std::regex("<sphere radius=\"0.076\"/>"),
                                       "<mesh filename=\"elbow.stl\"/>", std::regex_constants::format_first_only);
  ExpectRejected(xml, {"l_elbow_fe_link", "mesh"});
  xml = std::regex_replace(ModelText(), std::regex("lower=\"-0.523599\" upper=\"1.309\""), "lower=\"1.4\" upper=\"1.309\"");
  ExpectRejected(xml, {"neck_pitch", "lower"});
}

TEST(UrdfLoaderTest, RejectsGarbageAndMissingFiles) {
  ExpectRejected("<robot name=\"x\"><link", {"not a valid URDF"});
  EXPECT_THROW(LoadUrdf("/nonexistent/model.urdf"), core::ConfigError);
}

}  // namespace
}  // namespace strider::config
