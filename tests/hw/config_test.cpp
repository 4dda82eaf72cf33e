// config/franka.yaml and the errors a bad one gives.
#include <gtest/gtest.h>

#include <fstream>

#include "brickkit/errors.hpp"
#include "brickkit/franka_config.hpp"
#include "test_util.hpp"

namespace brickkit {
namespace {

const char* kGood = R"(robot_ip: 10.0.0.2
collision:
  lower_torque: [20, 20, 18, 18, 16, 14, 12]
  upper_torque: [40, 40, 36, 36, 32, 28, 24]
  lower_force: [20, 20, 20, 25, 25, 25]
  upper_force: [40, 40, 40, 50, 50, 50]
gripper:
  grasp_force: 15
camera:
  source: images
  camera_file: CAMERA.yaml
)";

std::string Write(const std::string& name, const std::string& text) {
  const auto dir = testing::TempDir("hw_config");
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

// Expects InputError whose message names the file and every one of `needles`.
void ExpectInputError(const std::string& text, std::initializer_list<const char*> needles) {
  const std::string path = Write("franka.yaml", text);
  try {
    LoadFrankaConfig(path);
    ADD_FAILURE() << "expected an InputError for:\n" << text;
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path), std::string::npos) << m;
    for (const char* n : needles) EXPECT_NE(m.find(n), std::string::npos) << m;
  }
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

TEST(FrankaConfig, ShippedFileLoads) {
  const FrankaConfig c = LoadFrankaConfig(testing::SourcePath("config/franka.yaml"));
  EXPECT_EQ(c.robot_ip, "172.16.0.2");
  EXPECT_DOUBLE_EQ(c.grasp_force, 20);
  EXPECT_DOUBLE_EQ(c.gripper_speed, 0.1);
  EXPECT_DOUBLE_EQ(c.collision.upper_torque[6], 12);
  EXPECT_DOUBLE_EQ(c.collision.lower_force[3], 25);
  EXPECT_EQ(c.camera_source, "0");
}

TEST(FrankaConfig, FieldsAndRelativePaths) {
  const std::string path = Write("franka.yaml", kGood);
  const FrankaConfig c = LoadFrankaConfig(path);
  EXPECT_EQ(c.robot_ip, "10.0.0.2");
  EXPECT_DOUBLE_EQ(c.grasp_force, 15);
  EXPECT_DOUBLE_EQ(c.collision.upper_torque[0], 40);
  EXPECT_DOUBLE_EQ(c.timeout_margin_s, 1.0);  // default
  EXPECT_EQ(c.camera_file, (std::filesystem::path(path).parent_path() / "CAMERA.yaml").string());
}

TEST(FrankaConfig, BadFileNamesFileAndField) {
  ExpectInputError(Replace(kGood, "robot_ip: 10.0.0.2\n", ""), {"robot_ip"});
  ExpectInputError(Replace(kGood, "[40, 40, 36, 36, 32, 28, 24]", "[40, 40]"),
                   {"collision.upper_torque", "7 numbers"});
  ExpectInputError(Replace(kGood, "[40, 40, 40, 50, 50, 50]", "[40, 40, 10, 50, 50, 50]"),
                   {"collision.upper_force", "element 2", "below lower_force"});
  ExpectInputError(Replace(kGood, "[20, 20, 18, 18, 16, 14, 12]", "[20, 20, 18, 18, 16, 14, x]"),
                   {"collision.lower_torque[6]", "not a number"});
  ExpectInputError(Replace(kGood, "grasp_force: 15", "grasp_force: -3"),
                   {"gripper.grasp_force", "must be in"});
  ExpectInputError(Replace(kGood, "grasp_force: 15", "grasp_forse: 15"),
                   {"unknown field 'gripper.grasp_forse'"});
  ExpectInputError(Replace(kGood, "robot_ip: 10.0.0.2", "robot_ip: 'a b'"), {"robot_ip"});
  ExpectInputError("robot_ip: [1, 2\n", {"YAML syntax error"});
}

TEST(FrankaConfig, MissingFileIsAnInputError) {
  EXPECT_THROW(LoadFrankaConfig("/nonexistent/franka.yaml"), InputError);
}

}  // namespace
}  // namespace brickkit
