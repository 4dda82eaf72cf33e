// Generated trajectories: within every limit, synchronised, near time-optimal, TCP speed caps,
// straight vertical moves.
#include <gtest/gtest.h>

#include <random>

#include "brickkit/errors.hpp"
#include "brickkit/inverse_kinematics.hpp"
#include "brickkit/limit_checker.hpp"
#include "brickkit/panda.hpp"
#include "brickkit/paths.hpp"
#include "brickkit/trajectory.hpp"

namespace brickkit {
namespace {

const Chain& Panda() {
  static const Chain chain = Chain::FromUrdfFile(ProjectPath("models/panda/panda.urdf"));
  return chain;
}

JointVector RandomQ(std::mt19937_64& rng) {
  JointVector q;
  for (int i = 0; i < kChainDof; ++i) {
    q[i] = std::uniform_real_distribution<double>(Panda().limits()[i].lower,
                                                  Panda().limits()[i].upper)(rng);
  }
  return q;
}

double MaxTcpSpeed(const JointTrajectory& t) {
  double v = 0;
  for (size_t k = 1; k < t.positions.size(); ++k) {
    v = std::max(v, (ForwardKinematics(Panda(), t.positions[k]).translation() -
                     ForwardKinematics(Panda(), t.positions[k - 1]).translation())
                            .norm() /
                        t.dt);
  }
  return v;
}

TEST(DoubleSProfile, ReachesTheDistanceWithinLimits) {
  for (double h : {1e-4, 0.01, 0.3, 2.0}) {
    const DoubleSProfile p(h, 2.0, 10.0, 5000.0);
    double s, v, a;
    p.Evaluate(p.duration(), &s, &v, &a);
    EXPECT_DOUBLE_EQ(s, h);
    double v_max = 0, a_max = 0;
    for (double t = 0; t < p.duration(); t += p.duration() / 997) {
      p.Evaluate(t, &s, &v, &a);
      v_max = std::max(v_max, std::abs(v));
      a_max = std::max(a_max, std::abs(a));
    }
    EXPECT_LE(v_max, 2.0 * (1 + 1e-9));
    EXPECT_LE(a_max, 10.0 * (1 + 1e-9));
  }
  // Long move: cruise at the velocity limit, time = h/v + v/a + a/j.
  const DoubleSProfile p(2.0, 2.0, 10.0, 5000.0);
  EXPECT_NEAR(p.duration(), 2.0 / 2.0 + 2.0 / 10.0 + 10.0 / 5000.0, 1e-12);
}

TEST(JointMove, RandomMovesPassTheCheckerAndAreNearTimeOptimal) {
  std::mt19937_64 rng(3);
  const LimitChecker checker(Panda().limits());
  MotionOptions options;
  double worst_ratio = 0;
  int uncapped = 0;
  for (int n = 0; n < 40; ++n) {
    const JointVector q0 = RandomQ(rng), q1 = RandomQ(rng);
    const JointTrajectory t = PlanJointMove(Panda(), q0, q1, options);
    const auto v = checker.Check(t.positions);
    ASSERT_FALSE(v.has_value()) << v->Describe();
    EXPECT_EQ(t.positions.front(), q0);
    EXPECT_LT((t.positions.back() - q1).norm(), 1e-12);
    EXPECT_LE(MaxTcpSpeed(t), panda::kMaxTcpSpeed);
    // Lower bound: the slowest joint alone at its full limits.
    double lower_bound = 0;
    for (int i = 0; i < kChainDof; ++i) {
      const auto& l = Panda().limits()[i];
      lower_bound = std::max(
          lower_bound,
          DoubleSProfile(std::abs(q1[i] - q0[i]), l.velocity, l.acceleration, l.jerk).duration());
    }
    EXPECT_GE(t.duration(), lower_bound - 1e-9);
    // Where the 1.7 m/s TCP cap does not bind: the slowest joint's optimum, but for the 2%
    // margin on the limits (measured worst 1.019).
    if (MaxTcpSpeed(t) < 0.95 * panda::kMaxTcpSpeed) {
      EXPECT_LE(t.duration(), 1.03 * lower_bound + 0.002) << n;
      worst_ratio = std::max(worst_ratio, t.duration() / lower_bound);
      ++uncapped;
    }
  }
  EXPECT_GE(uncapped, 10);
  std::printf("joint moves: %d of 40 not TCP-capped, worst time / single-joint bound %.3f\n",
              uncapped, worst_ratio);
}

TEST(JointMove, SpeedScaleAndCobotMode) {
  const JointVector q0(panda::kHomeQ.data());
  JointVector q1 = q0;
  q1[0] = 1.5;
  q1[1] = 0.5;
  MotionOptions full, half, cobot;
  half.speed_scale = 0.5;
  cobot.cobot = true;
  const JointTrajectory tf = PlanJointMove(Panda(), q0, q1, full);
  const JointTrajectory th = PlanJointMove(Panda(), q0, q1, half);
  const JointTrajectory tc = PlanJointMove(Panda(), q0, q1, cobot);
  EXPECT_NEAR(th.duration(), 2 * tf.duration(), 0.003);
  EXPECT_LE(MaxTcpSpeed(tc), panda::kCobotTcpSpeed);
  EXPECT_GT(MaxTcpSpeed(tc), 0.9 * panda::kCobotTcpSpeed);
  const LimitChecker checker(Panda().limits());
  EXPECT_FALSE(checker.Check(th.positions).has_value());
  EXPECT_FALSE(checker.Check(tc.positions).has_value());
  MotionOptions bad;
  bad.speed_scale = 0;
  EXPECT_THROW(PlanJointMove(Panda(), q0, q1, bad), InputError);
}

TEST(VerticalMove, StraightAtConstantOrientationWithinLimits) {
  const IkResult hover = SolveTopDownIk(Panda(), Eigen::Vector3d(0.45, 0.15, 0.2), 0.4,
                                        JointVector(panda::kHomeQ.data()));
  ASSERT_EQ(hover.status, IkStatus::kSolved);
  const LimitChecker checker(Panda().limits());
  for (bool cobot : {false, true}) {
    MotionOptions options;
    options.cobot = cobot;
    JointTrajectory t;
    ASSERT_TRUE(PlanVerticalMove(Panda(), hover.q, -0.19, options, &t));
    const auto v = checker.Check(t.positions);
    ASSERT_FALSE(v.has_value()) << v->Describe();
    const Eigen::Isometry3d X0 = ForwardKinematics(Panda(), hover.q);
    double off_line = 0, turn = 0;
    for (const auto& q : t.positions) {
      const Eigen::Isometry3d X = ForwardKinematics(Panda(), q);
      off_line = std::max(off_line, (X.translation() - X0.translation()).head<2>().norm());
      turn = std::max(turn, Eigen::AngleAxisd(X0.linear().transpose() * X.linear()).angle());
    }
    EXPECT_LT(off_line, 1e-9);
    EXPECT_LT(turn, 1e-9);
    EXPECT_NEAR(ForwardKinematics(Panda(), t.positions.back()).translation().z(),
                X0.translation().z() - 0.19, 1e-9);
    EXPECT_LE(MaxTcpSpeed(t), cobot ? panda::kCobotTcpSpeed : panda::kMaxTcpSpeed);
    std::printf("vertical 0.19 m %s: %.3f s\n", cobot ? "cobot" : "full", t.duration());
  }
}

TEST(VerticalMove, AsFastAsTheJointsAllowNearTheBaseToo) {
  // Near the base the joint path bends (joints 2 and 4 swing), so joint acceleration binds
  // through the q'' v^2 term, not the Cartesian acceleration: the planner must not slow the
  // whole profile for it (slowing velocity, acceleration and jerk by one factor took up to
  // 1.69 s for these 19 cm; the joints allow about 1.15 s).
  const LimitChecker checker(Panda().limits());
  double slowest = 0;
  for (const Eigen::Vector2d& xy : {Eigen::Vector2d(0.31, 0.21), Eigen::Vector2d(0.55, 0.09)}) {
    for (double yaw = 0; yaw < M_PI; yaw += M_PI / 8) {
      const IkResult hover = SolveTopDownIk(Panda(), Eigen::Vector3d(xy.x(), xy.y(), 0.2), yaw,
                                            JointVector(panda::kHomeQ.data()));
      ASSERT_EQ(hover.status, IkStatus::kSolved);
      JointTrajectory down, up;
      ASSERT_TRUE(PlanVerticalMove(Panda(), hover.q, -0.19, MotionOptions{}, &down));
      ASSERT_TRUE(PlanVerticalMove(Panda(), down.positions.back(), 0.19, MotionOptions{}, &up));
      for (const JointTrajectory* t : {&down, &up}) {
        const auto v = checker.Check(t->positions);
        ASSERT_FALSE(v.has_value()) << v->Describe();
        // Some joint's velocity, acceleration or jerk comes close to its limit.
        LimitChecker peaks(Panda().limits());
        peaks.Reset(t->positions.front());
        for (const auto& q : t->positions) peaks.Push(q);
        const double peak = std::max({peaks.peak_velocity_ratio().maxCoeff(),
                                      peaks.peak_acceleration_ratio().maxCoeff(),
                                      peaks.peak_jerk_ratio().maxCoeff()});
        EXPECT_GT(peak, 0.9) << xy.transpose() << " yaw " << yaw;
        slowest = std::max(slowest, t->duration());
      }
    }
  }
  std::printf("vertical 0.19 m, slowest over the yaws: %.3f s\n", slowest);
  EXPECT_LT(slowest, 1.25);  // the even slow-down: 1.69 s
}

}  // namespace
}  // namespace brickkit
