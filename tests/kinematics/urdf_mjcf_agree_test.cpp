// models/panda/panda.urdf (read by the controller) and models/panda/panda.xml (read by the
// simulator) describe the same arm: the TCP from the URDF chain equals MuJoCo's site "tcp".
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "brickkit/errors.hpp"
#include "brickkit/kinematics.hpp"
#include "brickkit/paths.hpp"

namespace brickkit {
namespace {

std::vector<std::string>& Warnings() {
  static std::vector<std::string> warnings;
  return warnings;
}
void RecordWarning(const char* message) { Warnings().emplace_back(message); }

// Loads an MJCF file with a warning handler installed; fails the test on any warning or error.
mjModel* LoadMjcf(const std::string& path) {
  Warnings().clear();
  mju_user_warning = RecordWarning;
  char error[1000] = "";
  mjModel* model = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  EXPECT_NE(model, nullptr) << path << ": " << error;
  EXPECT_STREQ(error, "") << path;
  mju_user_warning = nullptr;
  return model;
}

// The largest TCP differences seen, reported on stdout for the closing note.
constexpr double kPositionTolerance = 1e-9;     // m (issue 4's target; issue 2 asks for 1e-6)
constexpr double kOrientationTolerance = 1e-9;  // rad
constexpr int kConfigurations = 2000;

TEST(UrdfMjcfAgree, MjcfCompilesWithoutWarnings) {
  mjModel* model = LoadMjcf(ProjectPath("models/panda/panda.xml"));
  ASSERT_NE(model, nullptr);
  mjData* data = mj_makeData(model);
  Warnings().clear();
  mju_user_warning = RecordWarning;
  for (int i = 0; i < 500; ++i) mj_step(model, data);
  mju_user_warning = nullptr;
  EXPECT_THAT(Warnings(), ::testing::IsEmpty());
  EXPECT_EQ(model->nu, 8);
  EXPECT_EQ(model->nkey, 0) << "panda.xml must stay includable: no keyframe";
  mj_deleteData(data);
  mj_deleteModel(model);
}

TEST(UrdfMjcfAgree, TcpPoseOverRandomConfigurations) {
  const Chain chain = Chain::FromUrdfFile(ProjectPath("models/panda/panda.urdf"));
  mjModel* model = LoadMjcf(ProjectPath("models/panda/panda.xml"));
  ASSERT_NE(model, nullptr);
  ASSERT_THAT(Warnings(), ::testing::IsEmpty());
  mjData* data = mj_makeData(model);
  const int site = mj_name2id(model, mjOBJ_SITE, "tcp");
  ASSERT_GE(site, 0);
  std::array<int, kChainDof> qpos_adr;
  for (int i = 0; i < kChainDof; ++i) {
    const int joint = mj_name2id(model, mjOBJ_JOINT, chain.joint_names()[i].c_str());
    ASSERT_GE(joint, 0) << chain.joint_names()[i] << " missing in panda.xml";
    qpos_adr[i] = model->jnt_qposadr[joint];
    EXPECT_DOUBLE_EQ(model->jnt_range[2 * joint], chain.limits()[i].lower);
    EXPECT_DOUBLE_EQ(model->jnt_range[2 * joint + 1], chain.limits()[i].upper);
  }

  std::mt19937_64 rng(20261214);
  double max_position = 0;
  double max_angle = 0;
  for (int n = 0; n < kConfigurations; ++n) {
    JointVector q;
    for (int i = 0; i < kChainDof; ++i) {
      q[i] = std::uniform_real_distribution<double>(chain.limits()[i].lower,
                                                    chain.limits()[i].upper)(rng);
      data->qpos[qpos_adr[i]] = q[i];
    }
    mj_kinematics(model, data);
    const Eigen::Isometry3d X_BT = ForwardKinematics(chain, q);
    const Eigen::Vector3d p_mj(data->site_xpos + 3 * site);
    const Eigen::Matrix3d R_mj =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(data->site_xmat + 9 * site);
    max_position = std::max(max_position, (X_BT.translation() - p_mj).norm());
    max_angle = std::max(max_angle, Eigen::AngleAxisd(X_BT.linear().transpose() * R_mj).angle());
  }
  std::printf("URDF vs MJCF over %d configurations: max position %.3g m, max angle %.3g rad\n",
              kConfigurations, max_position, max_angle);
  EXPECT_LT(max_position, kPositionTolerance);
  EXPECT_LT(max_angle, kOrientationTolerance);
  mj_deleteData(data);
  mj_deleteModel(model);
}

TEST(UrdfMjcfAgree, ReferenceCheckValue) {
  const Chain chain = Chain::FromUrdfFile(ProjectPath("models/panda/panda.urdf"));
  JointVector q;
  q << 0, 0, 0, -M_PI / 2, 0, M_PI / 2, -M_PI / 4;
  const Eigen::Vector3d p = ForwardKinematics(chain, q).translation();
  EXPECT_NEAR(p.x(), 0.5545, 5e-5);
  EXPECT_NEAR(p.y(), 0.0, 5e-5);
  EXPECT_NEAR(p.z(), 0.5211, 5e-5);
  // Hand pointing down.
  EXPECT_NEAR(ForwardKinematics(chain, q).linear()(2, 2), -1.0, 1e-12);
}

}  // namespace
}  // namespace brickkit
