// The recovery policy alone and through HwArm with errors injected by the simulated robot.
#include <gtest/gtest.h>

#include "brickkit/recovery_policy.hpp"
#include "hw/hw_fixture.hpp"

namespace brickkit {
namespace {

using testing::FullSpeedMove;
using testing::MakeSimArm;
using testing::PandaChain;
using testing::SimRobot;
using testing::TestConfig;

TEST(HwRecovery, PolicyRecoversOnceAfterANonCollisionError) {
  std::vector<std::string> log;
  RecoveryPolicy p(true, [&](const std::string& l) { log.push_back(l); });
  p.BeginCommand();
  EXPECT_EQ(p.OnError(RobotErrorKind::kReflex, "Execute", "x"), RecoveryAction::kRecoverAndRetry);
  EXPECT_EQ(p.OnError(RobotErrorKind::kCommunication, "Execute", "y"), RecoveryAction::kFail);
  p.BeginCommand();  // the next command may recover again
  EXPECT_EQ(p.OnError(RobotErrorKind::kOther, "Execute", "z"), RecoveryAction::kRecoverAndRetry);
  EXPECT_EQ(p.recoveries(), 2);
  ASSERT_EQ(log.size(), 3u);
  EXPECT_NE(log[1].find("already used once"), std::string::npos) << log[1];
}

TEST(HwRecovery, PolicyNeverRecoversACollision) {
  std::vector<std::string> log;
  RecoveryPolicy p(true, [&](const std::string& l) { log.push_back(l); });
  p.BeginCommand();
  EXPECT_EQ(p.OnError(RobotErrorKind::kCollision, "Execute", "joint_reflex"),
            RecoveryAction::kFail);
  EXPECT_EQ(p.recoveries(), 0);
  ASSERT_EQ(log.size(), 1u);
  EXPECT_NE(log[0].find("never recovered automatically"), std::string::npos) << log[0];
  // Disabled in the configuration: nothing recovers.
  RecoveryPolicy off(false, [&](const std::string& l) { log.push_back(l); });
  off.BeginCommand();
  EXPECT_EQ(off.OnError(RobotErrorKind::kReflex, "Execute", "x"), RecoveryAction::kFail);
}

TEST(HwRecovery, ErrorBeforeMotionIsRecoveredAndTheCommandRetried) {
  const JointTrajectory traj = FullSpeedMove();
  auto sim = MakeSimArm(traj.positions.front());
  sim->robot->errors.push_back({0, RobotErrorKind::kReflex, 1});
  const ExecutionResult r = sim->arm->Execute(traj);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(sim->robot->recoveries(), 1);
  EXPECT_EQ(sim->robot->motions(), 2);
  EXPECT_EQ(sim->robot->q_d(), traj.positions.back());
  ASSERT_EQ(sim->log.size(), 1u);
  EXPECT_NE(sim->log[0].find("running automatic error recovery"), std::string::npos);
}

TEST(HwRecovery, RepeatedErrorRecoversOnlyOncePerCommand) {
  const JointTrajectory traj = FullSpeedMove();
  auto sim = MakeSimArm(traj.positions.front());
  sim->robot->errors.push_back({0, RobotErrorKind::kOther, 5});
  EXPECT_THROW(sim->arm->Execute(traj), BackendError);
  EXPECT_EQ(sim->robot->recoveries(), 1);
  EXPECT_EQ(sim->robot->motions(), 2);
  // A new command gets its one recovery again.
  EXPECT_THROW(sim->arm->Execute(traj), BackendError);
  EXPECT_EQ(sim->robot->recoveries(), 2);
}

TEST(HwRecovery, CollisionIsNeverRecoveredAutomatically) {
  const JointTrajectory traj = FullSpeedMove();
  auto sim = MakeSimArm(traj.positions.front());
  sim->robot->errors.push_back({300, RobotErrorKind::kCollision, 1});
  try {
    sim->arm->Execute(traj);
    FAIL() << "expected a BackendError";
  } catch (const BackendError& e) {
    EXPECT_NE(std::string(e.what()).find("collision"), std::string::npos) << e.what();
  }
  EXPECT_EQ(sim->robot->recoveries(), 0);
  // The robot stays in reflex mode: the next command (holding where it stopped) fails too.
  JointTrajectory hold;
  hold.positions = {sim->robot->q_d()};
  EXPECT_THROW(sim->arm->Execute(hold), BackendError);
  EXPECT_EQ(sim->robot->recoveries(), 0);
}

TEST(HwRecovery, ErrorMidTrajectoryRecoversButAsksForARePlan) {
  const JointTrajectory traj = FullSpeedMove();
  auto sim = MakeSimArm(traj.positions.front());
  sim->robot->errors.push_back({300, RobotErrorKind::kReflex, 1});
  try {
    sim->arm->Execute(traj);
    FAIL() << "expected a BackendError";
  } catch (const BackendError& e) {
    EXPECT_NE(std::string(e.what()).find("re-plan from the current joints"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(sim->robot->recoveries(), 1);
  EXPECT_EQ(sim->robot->motions(), 1);
}

// A lost link is not a robot error to recover in place: Execute throws ConnectionLost, and
// Reconnect opens a new session (the factory), clears the communication reflex and reads once.
TEST(HwRecovery, LostLinkThrowsConnectionLostAndReconnectOpensANewSession) {
  const JointTrajectory traj = FullSpeedMove();
  std::vector<std::string> log;
  SimRobot* current = nullptr;
  int sessions = 0;
  auto first = std::make_unique<SimRobot>(PandaChain().limits(), traj.positions.front());
  first->lose_link_at = 200;
  current = first.get();
  HwArm arm(
      std::move(first), PandaChain().limits(), TestConfig(),
      [&](const std::string& line) { log.push_back(line); },
      [&]() {
        // The new session finds the robot where the old one left it.
        auto robot = std::make_unique<SimRobot>(PandaChain().limits(), current->q());
        current = robot.get();
        ++sessions;
        return robot;
      });
  EXPECT_THROW(arm.Execute(traj), ConnectionLost);
  EXPECT_THROW(arm.state(), ConnectionLost) << "no link until reconnected";
  const JointVector stopped_at = current->q();
  ASSERT_TRUE(arm.Reconnect());
  EXPECT_EQ(sessions, 1);
  EXPECT_EQ(current->recoveries(), 1) << "the communication reflex was cleared";
  EXPECT_LT((arm.state().q - stopped_at).norm(), 1e-12);
  // The arm moves again, from where it stopped.
  const JointTrajectory rest = PlanJointMove(PandaChain(), arm.state().q, traj.positions.back());
  EXPECT_TRUE(arm.Execute(rest).ok());
  EXPECT_NE(log.back().find("reconnected"), std::string::npos) << log.back();
}

TEST(HwRecovery, NoReconnectWithoutAFactoryOrWithRecoveryDisabled) {
  const JointTrajectory traj = FullSpeedMove();
  auto sim = MakeSimArm(traj.positions.front());
  sim->robot->lose_link_at = 100;
  EXPECT_THROW(sim->arm->Execute(traj), ConnectionLost);
  EXPECT_FALSE(sim->arm->Reconnect()) << "this arm has no way to open a new session";

  FrankaConfig off = TestConfig();
  off.automatic_error_recovery = false;
  std::vector<std::string> log;
  int sessions = 0;
  HwArm arm(
      std::make_unique<SimRobot>(PandaChain().limits(), traj.positions.front()),
      PandaChain().limits(), off, [&](const std::string& line) { log.push_back(line); },
      [&]() {
        ++sessions;
        return std::make_unique<SimRobot>(PandaChain().limits(), traj.positions.front());
      });
  EXPECT_FALSE(arm.Reconnect());
  EXPECT_EQ(sessions, 0);
  ASSERT_FALSE(log.empty());
  EXPECT_NE(log.back().find("disabled"), std::string::npos) << log.back();
}

}  // namespace
}  // namespace brickkit
