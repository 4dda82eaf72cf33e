// The LimitChecker catches a stream that breaks each limit, and says where.
#include <gtest/gtest.h>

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

// Joint `joint` follows a double-S from `from` by `distance` with the given limits (as
// multiples of the joint's own), the others stay at home.
std::vector<JointVector> Stream(int joint, double from, double distance, double v_factor,
                                double a_factor, double j_factor) {
  const JointLimits& l = Panda().limits()[joint];
  const DoubleSProfile p(std::abs(distance), v_factor * l.velocity, a_factor * l.acceleration,
                         j_factor * l.jerk);
  std::vector<JointVector> out;
  const int n = static_cast<int>(std::ceil(p.duration() / 0.001));
  for (int k = 0; k <= n; ++k) {
    double s;
    p.Evaluate(k * 0.001, &s);
    JointVector q(panda::kHomeQ.data());
    q[joint] = from + (distance < 0 ? -s : s);
    out.push_back(q);
  }
  return out;
}

TEST(LimitChecker, CleanStreamPasses) {
  const LimitChecker checker(Panda().limits());
  for (int i = 0; i < kChainDof; ++i) {
    const auto& l = Panda().limits()[i];
    const auto stream = Stream(i, l.lower + 0.1, l.upper - l.lower - 0.2, 0.99, 0.99, 0.99);
    const auto v = checker.Check(stream);
    EXPECT_FALSE(v.has_value()) << v->Describe();
  }
}

TEST(LimitChecker, CatchesPosition) {
  const auto& l = Panda().limits()[1];
  const auto v = LimitChecker(Panda().limits()).Check(Stream(1, l.upper - 0.2, 0.3, 0.5, 0.5, 0.5));
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->joint, 1);
  EXPECT_EQ(v->kind, LimitKind::kPosition);
  EXPECT_GT(v->value, l.upper);
  EXPECT_DOUBLE_EQ(v->limit, l.upper);
  EXPECT_GT(v->sample, 0u);
  EXPECT_NE(v->Describe().find("joint 2 breaks its position limit"), std::string::npos);
}

TEST(LimitChecker, CatchesVelocity) {
  const auto v = LimitChecker(Panda().limits()).Check(Stream(0, -2.5, 5.0, 1.1, 0.9, 0.9));
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->joint, 0);
  EXPECT_EQ(v->kind, LimitKind::kVelocity);
  EXPECT_GT(v->value, Panda().limits()[0].velocity);
}

TEST(LimitChecker, CatchesAcceleration) {
  const auto v = LimitChecker(Panda().limits()).Check(Stream(4, -2.5, 5.0, 0.9, 1.2, 0.9));
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->joint, 4);
  EXPECT_EQ(v->kind, LimitKind::kAcceleration);
  EXPECT_GT(std::abs(v->value), Panda().limits()[4].acceleration);
}

TEST(LimitChecker, CatchesJerk) {
  const auto v = LimitChecker(Panda().limits()).Check(Stream(6, 2.0, -3.0, 0.9, 0.9, 1.5));
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->joint, 6);
  EXPECT_EQ(v->kind, LimitKind::kJerk);
  EXPECT_GT(std::abs(v->value), Panda().limits()[6].jerk);
}

TEST(LimitChecker, CatchesAStreamThatStopsInMotion) {
  auto stream = Stream(2, -1.0, 2.0, 0.9, 0.9, 0.9);
  stream.resize(stream.size() / 2);  // cut at full speed: the hold afterwards is a jump
  const auto v = LimitChecker(Panda().limits()).Check(stream);
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->joint, 2);
  EXPECT_GE(v->sample, stream.size());
}

TEST(LimitChecker, StreamingReportsTheFirstSample) {
  LimitChecker checker(Panda().limits());
  JointVector q(panda::kHomeQ.data());
  checker.Reset(q);
  EXPECT_FALSE(checker.Push(q).has_value());
  q[3] += 0.01;  // a 10 rad/s step
  const auto v = checker.Push(q);
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->sample, 1u);
  EXPECT_EQ(v->joint, 3);
  EXPECT_EQ(v->kind, LimitKind::kVelocity);
  EXPECT_NEAR(v->value, 10.0, 1e-9);
}

}  // namespace
}  // namespace brickkit
