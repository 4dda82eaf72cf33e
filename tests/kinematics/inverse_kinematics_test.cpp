// IK against FK: solutions reproduce the target, stay within limits, and fail as a status.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <random>

#include "brickkit/errors.hpp"
#include "brickkit/inverse_kinematics.hpp"
#include "brickkit/paths.hpp"

namespace brickkit {
namespace {

const Chain& Panda() {
  static const Chain chain = Chain::FromUrdfFile(ProjectPath("models/panda/panda.urdf"));
  return chain;
}

JointVector Home() { return JointVector(panda::kHomeQ.data()); }

// Angle between two top-down orientations modulo pi about the TCP z.
double AngleModuloPi(const Eigen::Matrix3d& R_target, const Eigen::Matrix3d& R) {
  const Eigen::Matrix3d R_flip = R_target * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ());
  return std::min(Eigen::AngleAxisd(R_target.transpose() * R).angle(),
                  Eigen::AngleAxisd(R_flip.transpose() * R).angle());
}

TEST(InverseKinematics, TopDownPosesOverTheTable) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> x(0.3, 0.65), y(-0.3, 0.3), z(0.02, 0.25),
      yaw(-M_PI, M_PI);
  int solved = 0;
  const int n = 1000;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d p(x(rng), y(rng), z(rng));
    const double a = yaw(rng);
    const IkResult r = SolveTopDownIk(Panda(), p, a, Home());
    ASSERT_TRUE(Panda().WithinLimits(r.q)) << r.q.transpose();
    if (r.status != IkStatus::kSolved) continue;
    ++solved;
    const Eigen::Isometry3d X = ForwardKinematics(Panda(), r.q);
    EXPECT_LT((X.translation() - p).norm(), 1e-6);
    EXPECT_LT(AngleModuloPi(TopDownPose(p, a).linear(), X.linear()), 1e-6);
    EXPECT_NEAR(r.position_error, (X.translation() - p).norm(), 1e-12);
    // Joint 7 is the equivalent (mod pi) farthest from its limits: within +-pi/2 of 0.
    EXPECT_LE(std::abs(r.q[6]), M_PI / 2 + 1e-9);
  }
  EXPECT_GE(solved, n * 999 / 1000) << "solved " << solved << " of " << n;
}

TEST(InverseKinematics, YawModuloPiGivesTheSameJoints) {
  const Eigen::Vector3d p(0.5, 0.1, 0.05);
  const IkResult a = SolveTopDownIk(Panda(), p, 0.3, Home());
  const IkResult b = SolveTopDownIk(Panda(), p, 0.3 + M_PI, Home());
  ASSERT_EQ(a.status, IkStatus::kSolved) << a.position_error << " " << a.orientation_error << " "
                                         << a.iterations << " " << a.q.transpose();
  ASSERT_EQ(b.status, IkStatus::kSolved);
  EXPECT_LT((a.q - b.q).norm(), 1e-5);
}

TEST(InverseKinematics, WarmStartStaysNearTheStart) {
  JointVector q = Home();
  q[0] = 0.2;
  const Eigen::Isometry3d X = ForwardKinematics(Panda(), q);
  const IkResult r = SolveIk(Panda(), X, q);
  ASSERT_EQ(r.status, IkStatus::kSolved);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_LT((r.q - q).norm(), 1e-12);
}

TEST(InverseKinematics, FullPoseFromRandomConfigurations) {
  std::mt19937_64 rng(11);
  int solved = 0;
  for (int k = 0; k < 200; ++k) {
    JointVector q;
    for (int i = 0; i < kChainDof; ++i) {
      q[i] = std::uniform_real_distribution<double>(Panda().limits()[i].lower,
                                                    Panda().limits()[i].upper)(rng);
    }
    const IkResult r = SolveIk(Panda(), ForwardKinematics(Panda(), q), Home());
    ASSERT_TRUE(Panda().WithinLimits(r.q));
    solved += r.status == IkStatus::kSolved;
  }
  // Arbitrary poses, many near the joint limits: measured 200 of 200 with the defaults.
  EXPECT_GE(solved, 198);
}

TEST(InverseKinematics, UnreachableIsAStatus) {
  IkOptions options;
  options.max_restarts = 5;
  const IkResult r = SolveTopDownIk(Panda(), Eigen::Vector3d(1.5, 0, 0.1), 0, Home(), options);
  EXPECT_EQ(r.status, IkStatus::kUnreachable);
  EXPECT_GT(r.position_error, 0.4);
  EXPECT_TRUE(Panda().WithinLimits(r.q));
}

TEST(InverseKinematics, SameSeedSameResult) {
  IkOptions options;
  options.seed = 42;
  // Far from the start so that restarts are used.
  const Eigen::Vector3d p(0.3, -0.55, 0.05);
  JointVector start = Home();
  start[0] = 2.8;
  const IkResult a = SolveTopDownIk(Panda(), p, 1.0, start, options);
  const IkResult b = SolveTopDownIk(Panda(), p, 1.0, start, options);
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.iterations, b.iterations);
}

TEST(InverseKinematics, NonFiniteInputIsAnError) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(SolveTopDownIk(Panda(), Eigen::Vector3d(0.5, nan, 0.1), 0, Home()), InputError);
  EXPECT_THROW(SolveTopDownIk(Panda(), Eigen::Vector3d(0.5, 0, 0.1),
                              std::numeric_limits<double>::infinity(), Home()),
               InputError);
  JointVector start = Home();
  start[2] = nan;
  try {
    SolveTopDownIk(Panda(), Eigen::Vector3d(0.5, 0, 0.1), 0, start);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("IK start joints"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("joint 3"));
  }
}

}  // namespace
}  // namespace brickkit
