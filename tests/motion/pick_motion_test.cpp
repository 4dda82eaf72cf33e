// The pick motion: phases in order, continuous, every segment within the limits.
#include <gtest/gtest.h>

#include "brickkit/errors.hpp"
#include "brickkit/limit_checker.hpp"
#include "brickkit/panda.hpp"
#include "brickkit/paths.hpp"
#include "brickkit/pick_motion.hpp"

namespace brickkit {
namespace {

const Chain& Panda() {
  static const Chain chain = Chain::FromUrdfFile(ProjectPath("models/panda/panda.urdf"));
  return chain;
}

// A brick 0.4 m from the bin: brick at (0.5, 0.2), bin at (0.5, -0.2).
PickMotionOptions Options(bool cobot) {
  PickMotionOptions o;
  o.bin_B = Eigen::Vector3d(0.5, -0.2, 0);
  o.motion.cobot = cobot;
  return o;
}

const PickTarget kBrick{Eigen::Vector3d(0.5, 0.2, 0.01), 0.7};

void ExpectValid(const PickPlan& plan) {
  const LimitChecker checker(Panda().limits());
  for (size_t i = 0; i < plan.segments.size(); ++i) {
    const auto& s = plan.segments[i];
    const auto v = checker.Check(s.trajectory.positions);
    EXPECT_FALSE(v.has_value()) << s.phase << ": " << v->Describe();
    if (i > 0) {
      EXPECT_LT((plan.segments[i - 1].trajectory.positions.back() - s.trajectory.positions.front())
                    .norm(),
                1e-12)
          << s.phase;
    }
  }
}

TEST(PickMotion, OnePickCycle) {
  const JointVector home(panda::kHomeQ.data());
  for (bool cobot : {false, true}) {
    const PickPlan plan = PlanPicks(Panda(), home, {kBrick}, Options(cobot));
    ASSERT_TRUE(plan.ok()) << plan.failure;
    std::vector<std::string> phases;
    for (const auto& s : plan.segments) phases.push_back(s.phase);
    EXPECT_EQ(phases,
              (std::vector<std::string>{"approach", "descend", "lift", "transfer", "home"}));
    ExpectValid(plan);
    // The grasp: TCP at the brick, pointing down.
    const Eigen::Isometry3d X =
        ForwardKinematics(Panda(), plan.segments[1].trajectory.positions.back());
    EXPECT_LT((X.translation() - kBrick.grasp_B).norm(), 1e-6);
    EXPECT_NEAR(X.linear()(2, 2), -1.0, 1e-9);
    // Above the bin at the release height.
    const Eigen::Isometry3d X_release =
        ForwardKinematics(Panda(), plan.segments[3].trajectory.positions.back());
    EXPECT_LT((X_release.translation() - Eigen::Vector3d(0.5, -0.2, 0.2)).norm(), 1e-6);
    EXPECT_LT((plan.segments.back().trajectory.positions.back() - home).norm(), 1e-12);
    double tcp_speed = 0;
    for (const auto& s : plan.segments) {
      const auto& q = s.trajectory.positions;
      for (size_t k = 1; k < q.size(); ++k) {
        tcp_speed = std::max(tcp_speed, (ForwardKinematics(Panda(), q[k]).translation() -
                                         ForwardKinematics(Panda(), q[k - 1]).translation())
                                                .norm() /
                                            kControlPeriod);
      }
    }
    EXPECT_LE(tcp_speed, cobot ? panda::kCobotTcpSpeed : panda::kMaxTcpSpeed);
    std::printf("peak TCP speed %.3f m/s\n", tcp_speed);
    std::printf("pick cycle (%s), brick 0.4 m from the bin:", cobot ? "cobot" : "full speed");
    for (const auto& s : plan.segments)
      std::printf(" %s %.3f s", s.phase.c_str(), s.trajectory.duration());
    std::printf("; total %.3f s\n", plan.duration());
  }
}

TEST(PickMotion, SeveralPicksChainThroughTheBin) {
  const PickPlan plan = PlanPicks(
      Panda(), JointVector(panda::kHomeQ.data()),
      {kBrick, {Eigen::Vector3d(0.35, 0.05, 0.01), -1.2}, {Eigen::Vector3d(0.6, 0.3, 0.02), 2.5}},
      Options(false));
  ASSERT_TRUE(plan.ok()) << plan.failure;
  EXPECT_EQ(plan.segments.size(), 3 * 4 + 1u);
  ExpectValid(plan);
}

TEST(PickMotion, UnreachableBrickIsAFailureNotAnException) {
  PickMotionOptions o = Options(false);
  o.ik.max_restarts = 3;
  const PickPlan plan = PlanPicks(Panda(), JointVector(panda::kHomeQ.data()),
                                  {{Eigen::Vector3d(1.4, 0, 0.01), 0}}, o);
  EXPECT_FALSE(plan.ok());
  EXPECT_NE(plan.failure.find("approach"), std::string::npos) << plan.failure;
  EXPECT_TRUE(plan.segments.empty());
}

TEST(PickMotion, BadInputIsAnError) {
  PickMotionOptions o = Options(false);
  o.hover_z = 0.005;
  EXPECT_THROW(PlanPicks(Panda(), JointVector(panda::kHomeQ.data()), {kBrick}, o), InputError);
  PickTarget nan = kBrick;
  nan.yaw = std::nan("");
  EXPECT_THROW(PlanPicks(Panda(), JointVector(panda::kHomeQ.data()), {nan}, Options(false)),
               InputError);
}

}  // namespace
}  // namespace brickkit
