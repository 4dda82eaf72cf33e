// The reflex model: lost-cycle counting and limit reflexes, alone and through HwArm.
#include <gtest/gtest.h>

#include "brickkit/reflex_guard.hpp"
#include "hw/hw_fixture.hpp"

namespace brickkit {
namespace {

using testing::FullSpeedMove;
using testing::Home;
using testing::MakeSimArm;
using testing::PandaChain;

TEST(HwReflex, LostCycleCounterReadsLibfrankaPeriods) {
  LostCycleCounter c;
  EXPECT_EQ(c.Observe(0.0), 0);    // first callback
  EXPECT_EQ(c.Observe(0.001), 0);  // regular
  EXPECT_EQ(c.Observe(0.020), 19);
  EXPECT_EQ(c.lost_in_a_row(), 19);
  EXPECT_FALSE(c.protective_stop());
  EXPECT_EQ(c.Observe(0.001), 0);
  EXPECT_EQ(c.lost_in_a_row(), 0);
  EXPECT_EQ(c.total_lost(), 19);
  EXPECT_EQ(c.Observe(0.021), 20);
  EXPECT_TRUE(c.protective_stop());
}

TEST(HwReflex, GuardTripsOnTheTwentiethLostCycleInARow) {
  ReflexGuard g(PandaChain().limits());
  g.Reset(Home());
  EXPECT_FALSE(g.OnReceived(Home()));
  for (int i = 0; i < 19; ++i) ASSERT_FALSE(g.OnLostCycle()) << i;
  EXPECT_FALSE(g.OnReceived(Home()));  // 19 tolerated; the streak ends
  for (int i = 0; i < 19; ++i) ASSERT_FALSE(g.OnLostCycle()) << i;
  const auto e = g.OnLostCycle();
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->reflex, Reflex::kCommunicationConstraintsViolation);
  EXPECT_EQ(e->lost_in_a_row, 20);
  EXPECT_NE(e->Describe().find("communication_constraints_violation"), std::string::npos);
}

TEST(HwReflex, TwentyLostCyclesInARowIsAProtectiveStop) {
  const JointTrajectory traj = FullSpeedMove();
  auto sim = MakeSimArm(traj.positions.front());
  sim->robot->drop = [](long cycle) { return cycle >= 200 && cycle < 220; };
  try {
    sim->arm->Execute(traj);
    FAIL() << "expected a protective stop";
  } catch (const BackendError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("communication_constraints_violation"), std::string::npos) << m;
    EXPECT_NE(m.find("20 control cycles lost in a row"), std::string::npos) << m;
    EXPECT_NE(m.find("re-plan"), std::string::npos) << m;  // recovered, but mid-trajectory
  }
  EXPECT_TRUE(sim->robot->guard().lost_cycles().protective_stop());
  EXPECT_EQ(sim->robot->recoveries(), 1);  // not a collision: recovered once
  EXPECT_LT(sim->robot->received().size(), traj.positions.size());
}

// A 1 kHz stream on joint 1 from `q0` following a double-S profile over `distance`.
JointTrajectory Profile(double q0, double distance, double v, double a, double j) {
  const DoubleSProfile p(distance, v, a, j);
  JointTrajectory t;
  const auto n = static_cast<std::size_t>(std::ceil(p.duration() / kControlPeriod)) + 1;
  for (std::size_t k = 0; k < n; ++k) {
    double s = 0;
    p.Evaluate(static_cast<double>(k) * kControlPeriod, &s);
    JointVector q = Home();
    q[0] = q0 + s;
    t.positions.push_back(q);
  }
  return t;
}

// Joint 1 accelerates at 10 rad/s^2 for 50 ms, then at once decelerates at 10 rad/s^2 to rest:
// the acceleration flips within one cycle (jerk 10000 rad/s^3 > 7500) while velocity and
// acceleration stay within their limits.
JointTrajectory AccelerationFlip() {
  JointTrajectory t;
  const double t1 = 0.05, v1 = 10 * t1;
  for (int k = 0; k <= 100; ++k) {
    const double time = k * kControlPeriod, u = time - t1;
    JointVector q = Home();
    q[0] = time <= t1 ? 5 * time * time : 5 * t1 * t1 + v1 * u - 5 * u * u;
    t.positions.push_back(q);
  }
  return t;
}

TEST(HwReflex, StreamBreakingEachLimitIsRejectedBeforeBeingCommanded) {
  struct Case {
    const char* name;
    JointTrajectory traj;
    LimitKind kind;
    const char* reflex;
  };
  const Case cases[] = {
      {"position", Profile(2.85, 0.1, 0.5, 2, 100), LimitKind::kPosition,
       "joint_motion_generator_position_limits_violation"},
      {"velocity", Profile(-1.4, 2.8, 2.5, 5, 200), LimitKind::kVelocity,
       "joint_motion_generator_velocity_limits_violation"},
      {"acceleration", Profile(0, 1.0, 1.0, 20, 5000), LimitKind::kAcceleration,
       "joint_motion_generator_velocity_discontinuity"},
      {"jerk", AccelerationFlip(), LimitKind::kJerk,
       "joint_motion_generator_acceleration_discontinuity"},
  };
  const LimitChecker checker(PandaChain().limits());
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const auto v = checker.Check(c.traj.positions);
    ASSERT_TRUE(v.has_value());
    ASSERT_EQ(v->kind, c.kind) << v->Describe();
    auto sim = MakeSimArm(c.traj.positions.front());
    const ExecutionResult r = sim->arm->Execute(c.traj);
    EXPECT_EQ(r.status, ExecutionResult::Status::kRejected);
    EXPECT_EQ(r.samples_commanded, 0u);
    EXPECT_NE(r.message.find("rejected before being commanded"), std::string::npos) << r.message;
    EXPECT_NE(r.message.find(c.reflex), std::string::npos) << r.message;
    EXPECT_EQ(sim->robot->motions(), 0);  // the control loop never started
  }
}

TEST(HwReflex, TrajectoryAwayFromTheRobotsJointsIsRejected) {
  const JointTrajectory traj = FullSpeedMove();
  JointVector elsewhere = traj.positions.front();
  elsewhere[1] += 0.05;
  auto sim = MakeSimArm(elsewhere);
  const ExecutionResult r = sim->arm->Execute(traj);
  EXPECT_EQ(r.status, ExecutionResult::Status::kRejected);
  EXPECT_NE(r.message.find("from the robot's joints"), std::string::npos) << r.message;
  EXPECT_EQ(sim->robot->motions(), 0);
}

TEST(HwReflex, RobotSideGuardCatchesAJump) {
  ReflexGuard g(PandaChain().limits());
  g.Reset(Home());
  JointVector jump = Home();
  jump[3] += 0.01;  // 10 rad/s in one cycle
  const auto e = g.OnCommand(0.001, jump);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->reflex, Reflex::kJointVelocityLimitsViolation);
  ASSERT_TRUE(e->violation.has_value());
  EXPECT_EQ(e->violation->joint, 3);
}

}  // namespace
}  // namespace brickkit
