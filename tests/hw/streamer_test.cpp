// TrajectoryStreamer and HwArm against the simulated robot's 1 kHz callback contract.
#include <gtest/gtest.h>

#include "brickkit/limit_checker.hpp"
#include "brickkit/trajectory_streamer.hpp"
#include "hw/hw_fixture.hpp"

namespace brickkit {
namespace {

using testing::FullSpeedMove;
using testing::Home;
using testing::MakeSimArm;
using testing::PandaChain;

std::vector<JointVector> Commands(const testing::SimRobot& robot) {
  std::vector<JointVector> q;
  for (const auto& r : robot.received()) q.push_back(r.q);
  return q;
}

TEST(FrankaStreamer, FullTrajectoryStreamsToTheEndAtRest) {
  const JointTrajectory traj = FullSpeedMove();
  ASSERT_GT(traj.positions.size(), 300u);
  auto sim = MakeSimArm(traj.positions.front());
  const ExecutionResult r = sim->arm->Execute(traj);
  ASSERT_TRUE(r.ok()) << r.message;
  const auto& rx = sim->robot->received();
  // Every sample exactly, then two holds that bring velocity and acceleration to zero.
  ASSERT_EQ(rx.size(), traj.positions.size() + 2);
  EXPECT_EQ(r.samples_commanded, rx.size());
  for (std::size_t k = 0; k < traj.positions.size(); ++k) {
    ASSERT_EQ(rx[k].q, traj.positions[k]) << "sample " << k;
  }
  EXPECT_TRUE(rx.back().finished);
  EXPECT_EQ(rx.back().q, traj.positions.back());
  EXPECT_EQ(rx[rx.size() - 2].q, traj.positions.back());
  EXPECT_FALSE(sim->robot->guard().lost_cycles().protective_stop());
  EXPECT_GT(r.max_joint_error, 0.0);  // the simulated joints lag the commands
  EXPECT_LT(r.max_joint_error, 0.05);
}

// Streams `traj` with the periods a robot that drops `lost` cycles before cycle `at` produces;
// returns the streamer after it finished and checks every command with the LimitChecker.
TrajectoryStreamer StreamWithGap(const JointTrajectory& traj, long at, int lost,
                                 std::vector<JointVector>* commands) {
  TrajectoryStreamer s(traj, PandaChain().limits(), traj.positions.front());
  double period = 0;
  for (long cycle = 0; cycle < 100000; ++cycle) {
    if (cycle >= at && cycle < at + lost) {
      period += kControlPeriod;
      continue;
    }
    const JointCommand c = s.Step(cycle == 0 ? 0.0 : period + kControlPeriod);
    period = 0;
    commands->push_back(c.q);
    if (c.motion_finished) break;
  }
  return s;
}

TEST(FrankaStreamer, IndexesByElapsedTimeAndRateLimitsAfterLostCycles) {
  const JointTrajectory traj = FullSpeedMove();
  std::vector<JointVector> commands;
  const long at = static_cast<long>(traj.positions.size() / 2);  // near peak velocity
  const TrajectoryStreamer s = StreamWithGap(traj, at, 19, &commands);
  ASSERT_TRUE(s.finished());
  // Same timeline: the target is the trajectory at the elapsed time; the arm, which cannot
  // outrun a full-speed trajectory, rejoins it at rest at the end, within 0.5 s.
  EXPECT_LT(s.elapsed_s(), traj.duration() + 0.5);
  EXPECT_GT(s.filtered_commands(), 0u);  // the jump was not commanded
  EXPECT_GT(s.max_lag(), 0.0);
  // Commands 1 ms apart (the stricter view) stay within every limit, the stop included.
  const LimitChecker checker(PandaChain().limits());
  const auto v = checker.Check(commands);
  EXPECT_FALSE(v.has_value()) << v->Describe();
  EXPECT_EQ(commands.back(), traj.positions.back());
}

TEST(FrankaStreamer, NineteenLostCyclesInARowAreTolerated) {
  const JointTrajectory traj = FullSpeedMove();
  auto sim = MakeSimArm(traj.positions.front());
  const long at = static_cast<long>(traj.positions.size() / 2);
  sim->robot->drop = [at](long cycle) { return cycle >= at && cycle < at + 19; };
  const ExecutionResult r = sim->arm->Execute(traj);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(sim->robot->guard().lost_cycles().worst_in_a_row(), 19);
  EXPECT_FALSE(sim->robot->guard().lost_cycles().protective_stop());
  EXPECT_EQ(sim->robot->q_d(), traj.positions.back());
  EXPECT_EQ(sim->robot->recoveries(), 0);
  // Within limits on the robot's side too (its guard would have thrown), and caught up: the
  // last command before the holds is the last sample at the right time.
  const auto& rx = sim->robot->received();
  ASSERT_GE(rx.size(), 3u);
  EXPECT_LE(rx[rx.size() - 3].time_s, traj.duration() + 0.5);
  EXPECT_EQ(rx[rx.size() - 3].q, traj.positions.back());
}

TEST(FrankaStreamer, ManyScatteredLostCyclesStayWithinLimits) {
  const JointTrajectory traj = FullSpeedMove();
  FrankaConfig config = testing::TestConfig();
  config.timeout_margin_s = 2.0;
  auto sim = MakeSimArm(traj.positions.front(), config);
  // Bursts of 1..19 lost cycles every 40 ms (fixed pattern, no random state).
  sim->robot->drop = [](long cycle) { return cycle % 40 < 1 + (cycle / 40) % 19; };
  const ExecutionResult r = sim->arm->Execute(traj);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(sim->robot->q_d(), traj.positions.back());
  EXPECT_GT(sim->robot->guard().lost_cycles().total_lost(), 100);
  EXPECT_FALSE(LimitChecker(PandaChain().limits()).Check(Commands(*sim->robot)).has_value());
}

TEST(FrankaStreamer, SmallStartOffsetIsAbsorbedWithinLimits) {
  const JointTrajectory traj = FullSpeedMove();
  JointVector start = traj.positions.front();
  start[2] += 0.002;  // rad, within start_tolerance
  FrankaConfig config = testing::TestConfig();
  config.timeout_margin_s = 2.0;
  auto sim = MakeSimArm(start, config);
  const ExecutionResult r = sim->arm->Execute(traj);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(sim->robot->q_d(), traj.positions.back());
}

TEST(FrankaStreamer, MonitorStopBringsTheArmToRest) {
  const JointTrajectory traj = FullSpeedMove();
  auto sim = MakeSimArm(traj.positions.front());
  const ExecutionResult r =
      sim->arm->Execute(traj, [](const ArmState& s) { return s.time_s < 0.25; });
  EXPECT_EQ(r.status, ExecutionResult::Status::kStopped) << r.message;
  const auto& rx = sim->robot->received();
  ASSERT_GE(rx.size(), 3u);
  EXPECT_TRUE(rx.back().finished);
  EXPECT_EQ(rx.back().q, rx[rx.size() - 2].q);  // at rest
  EXPECT_EQ(rx[rx.size() - 2].q, rx[rx.size() - 3].q);
  EXPECT_GT((rx.back().q - traj.positions.back()).cwiseAbs().maxCoeff(), 0.05);  // short of goal
  EXPECT_FALSE(LimitChecker(PandaChain().limits()).Check(Commands(*sim->robot)).has_value());
}

TEST(HwTimeout, MotionThatCannotKeepUpFailsAfterDurationPlusMargin) {
  // 19 of every 20 cycles lost: never a protective stop, but the arm can only move 1 ms worth of
  // motion every 20 ms, so the trajectory cannot finish in time.
  const JointTrajectory traj = FullSpeedMove();
  auto sim = MakeSimArm(traj.positions.front());
  sim->robot->drop = [](long cycle) { return cycle % 20 != 0; };
  try {
    sim->arm->Execute(traj);
    FAIL() << "expected a timeout";
  } catch (const BackendError& e) {
    EXPECT_NE(std::string(e.what()).find("did not finish within its duration"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(sim->robot->guard().lost_cycles().worst_in_a_row(), 19);
  EXPECT_FALSE(sim->robot->guard().lost_cycles().protective_stop());
  const auto& rx = sim->robot->received();
  ASSERT_GE(rx.size(), 3u);
  EXPECT_TRUE(rx.back().finished);  // brought to rest, not dropped
  EXPECT_GT(rx.back().time_s, traj.duration() + 0.5 - 0.021);
  EXPECT_EQ(rx.back().q, rx[rx.size() - 3].q);
}

}  // namespace
}  // namespace brickkit
