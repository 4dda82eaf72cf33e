// Chain parsing: limits come from the URDF and the limits table; bad URDFs say what is missing.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "brickkit/errors.hpp"
#include "brickkit/kinematics.hpp"
#include "brickkit/paths.hpp"

namespace brickkit {
namespace {

using ::testing::HasSubstr;

std::string PandaUrdf() {
  std::ifstream in(ProjectPath("models/panda/panda.urdf"));
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no InputError";
}

TEST(Chain, LimitsFromUrdfAndTable) {
  const Chain chain = Chain::FromUrdfFile(ProjectPath("models/panda/panda.urdf"));
  EXPECT_EQ(chain.joint_names()[0], "panda_joint1");
  EXPECT_EQ(chain.joint_names()[6], "panda_joint7");
  EXPECT_DOUBLE_EQ(chain.limits()[3].lower, -3.0718);
  EXPECT_DOUBLE_EQ(chain.limits()[3].upper, -0.0698);
  EXPECT_DOUBLE_EQ(chain.limits()[5].velocity, 2.61);
  EXPECT_DOUBLE_EQ(chain.limits()[1].acceleration, 7.5);
  EXPECT_DOUBLE_EQ(chain.limits()[6].jerk, 10000);
  EXPECT_DOUBLE_EQ(chain.limits()[4].effort, 12);
}

TEST(Chain, ConfigurableTip) {
  const Chain flange =
      Chain::FromUrdfFile(ProjectPath("models/panda/panda.urdf"), "panda_link0", "panda_link8");
  const Chain tcp = Chain::FromUrdfFile(ProjectPath("models/panda/panda.urdf"));
  JointVector q;
  q << 0.1, -0.3, 0.2, -2.0, 0.1, 1.8, 0.4;
  const Eigen::Isometry3d X_flange_tcp =
      ForwardKinematics(flange, q).inverse() * ForwardKinematics(tcp, q);
  EXPECT_NEAR(X_flange_tcp.translation().z(), 0.1034, 1e-12);
  EXPECT_NEAR(X_flange_tcp.translation().head<2>().norm(), 0.0, 1e-12);
}

TEST(Chain, MissingTipLinkIsNamed) {
  const std::string xml = Replace(PandaUrdf(), "<link name=\"panda_hand_tcp\"/>", "");
  EXPECT_THAT(ErrorOf([&] { Chain::FromUrdfString(xml); }), HasSubstr("panda_hand_tcp"));
  EXPECT_THAT(ErrorOf([&] {
                Chain::FromUrdfFile(ProjectPath("models/panda/panda.urdf"), "panda_link0",
                                    "panda_gripper");
              }),
              HasSubstr("tip link 'panda_gripper' is missing"));
}

TEST(Chain, JointWithoutLimitsIsNamed) {
  const std::string xml = Replace(
      PandaUrdf(), "<limit lower=\"-2.8973\" upper=\"2.8973\" velocity=\"2.61\" effort=\"12\"/>",
      "");  // the first such limit is panda_joint5's
  EXPECT_THAT(ErrorOf([&] { Chain::FromUrdfString(xml); }), HasSubstr("panda_joint5"));
}

TEST(Chain, JointMissingFromLimitsTableIsNamed) {
  HigherOrderLimitTable table = PandaHigherOrderLimits();
  table.erase("panda_joint6");
  EXPECT_THAT(ErrorOf([&] {
                Chain::FromUrdfFile(ProjectPath("models/panda/panda.urdf"), "panda_link0",
                                    "panda_hand_tcp", table);
              }),
              HasSubstr("'panda_joint6' has no acceleration and jerk limits"));
}

TEST(Chain, MalformedXmlIsAnInputError) {
  EXPECT_THAT(
      ErrorOf([] { Chain::FromUrdfString("<robot name='x'><link", "a", "b", {}, "my.urdf"); }),
      HasSubstr("my.urdf: not a valid URDF"));
  // The chain still parses afterwards (urdfdom's log handler was restored).
  EXPECT_NO_THROW(Chain::FromUrdfFile(ProjectPath("models/panda/panda.urdf")));
}

TEST(Chain, MissingBaseLinkIsNamed) {
  EXPECT_THAT(ErrorOf([] { Chain::FromUrdfFile(ProjectPath("models/panda/panda.urdf"), "world"); }),
              HasSubstr("base link 'world' is missing"));
}

TEST(Chain, UnreadableFileIsNamed) {
  EXPECT_THAT(ErrorOf([] { Chain::FromUrdfFile("/nonexistent/panda.urdf"); }),
              HasSubstr("/nonexistent/panda.urdf"));
}

TEST(ForwardKinematics, NonFiniteJointsAreRejected) {
  const Chain chain = Chain::FromUrdfFile(ProjectPath("models/panda/panda.urdf"));
  JointVector q = JointVector::Zero();
  q[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(ErrorOf([&] { ForwardKinematics(chain, q); }), HasSubstr("joint 4"));
  q[3] = std::numeric_limits<double>::infinity();
  EXPECT_THAT(ErrorOf([&] { ForwardKinematics(chain, q); }), HasSubstr("not finite"));
}

TEST(ForwardKinematics, JacobianMatchesFiniteDifferences) {
  const Chain chain = Chain::FromUrdfFile(ProjectPath("models/panda/panda.urdf"));
  JointVector q;
  q << 0.3, 0.2, -0.4, -1.9, 0.5, 2.1, -0.6;
  Eigen::Isometry3d X;
  Jacobian J;
  ForwardKinematics(chain, q, &X, &J);
  const double h = 1e-6;
  for (int i = 0; i < kChainDof; ++i) {
    JointVector qp = q, qm = q;
    qp[i] += h;
    qm[i] -= h;
    const Eigen::Isometry3d Xp = ForwardKinematics(chain, qp), Xm = ForwardKinematics(chain, qm);
    const Eigen::Vector3d v = (Xp.translation() - Xm.translation()) / (2 * h);
    const Eigen::AngleAxisd dR(Xp.linear() * Xm.linear().transpose());
    const Eigen::Vector3d w = dR.axis() * dR.angle() / (2 * h);
    EXPECT_LT((J.block<3, 1>(0, i) - v).norm(), 1e-8) << "column " << i;
    EXPECT_LT((J.block<3, 1>(3, i) - w).norm(), 1e-8) << "column " << i;
  }
}

}  // namespace
}  // namespace brickkit
