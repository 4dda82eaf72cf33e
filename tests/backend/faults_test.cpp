// Each fault wrapper does what it says, in the real MuJoCo world.
#include <gtest/gtest.h>

#include "backend_test_util.hpp"
#include "brickkit/errors.hpp"
#include "brickkit/faults.hpp"
#include "brickkit/pick_motion.hpp"

namespace brickkit {
namespace {

using testing::HomeCell;

TEST(FaultSpecs, ParseKindsAndArguments) {
  EXPECT_EQ(ParseFault("slip").kind, FaultKind::kSlip);
  EXPECT_EQ(ParseFault("blackout:2").trigger, 2);
  EXPECT_DOUBLE_EQ(ParseFault("latency:0.5").seconds, 0.5);
  const auto list = ParseFaultList("slip,drop,blackout,freeze,add,remove,disconnect");
  ASSERT_EQ(list.size(), 7u);
  EXPECT_EQ(list[6].kind, FaultKind::kDisconnect);
  for (const char* bad : {"slipp", "blackout:x", "blackout:-1", "blackout:1.5", ""}) {
    try {
      ParseFaultList(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("--faults"), std::string::npos) << e.what();
    }
  }
}

// Picks brick 0 through the injector's seams; stops after `last_phase`.
void Pick(SimCell& cell, FaultInjector& f, const std::string& last_phase, bool* grasped) {
  const SimWorld::BrickState b = cell.world().brick(0);
  const Eigen::Matrix3d R = b.pose.linear();
  PickMotionOptions o;
  o.bin_B = Eigen::Vector3d(cell.world().world().scene.bin.centre.x(),
                            cell.world().world().scene.bin.centre.y(), 0);
  const PickPlan plan = PlanPicks(
      cell.chain(), f.arm().state().q,
      {{b.pose.translation() + Eigen::Vector3d(0, 0, 0.0058), std::atan2(R(1, 0), R(0, 0))}}, o);
  ASSERT_TRUE(plan.ok()) << plan.failure;
  for (const TrajectorySegment& s : plan.segments) {
    ASSERT_TRUE(f.arm().Execute(s.trajectory).ok()) << s.phase;
    if (s.phase == "descend") *grasped = f.gripper().Grasp(0.0158, 0.1, 20, 0.005, 0.005);
    if (s.phase == last_phase) return;
  }
}

TEST(Faults, SlipLosesTheBrickAsTheArmLifts) {
  auto cell = HomeCell();
  FaultInjector f(*cell, ParseFault("slip"));
  bool grasped = false;
  Pick(*cell, f, "lift", &grasped);
  EXPECT_TRUE(grasped) << "the grasp itself looks fine";
  EXPECT_TRUE(f.record().injected);
  EXPECT_FALSE(f.gripper().state().is_grasped);
  EXPECT_LT(f.gripper().state().width, 0.01);
  EXPECT_LT(cell->world().brick(0).pose.translation().z(), 0.02);  // left behind
}

TEST(Faults, DropReleasesTheBrickDuringTheTransfer) {
  auto cell = HomeCell();
  FaultInjector f(*cell, ParseFault("drop"));
  bool grasped = false;
  Pick(*cell, f, "lift", &grasped);
  EXPECT_TRUE(grasped);
  EXPECT_TRUE(f.gripper().state().is_grasped) << "still held after the lift";
  EXPECT_GT(cell->world().brick(0).pose.translation().z(), 0.15);
  EXPECT_FALSE(f.record().injected);
  cell = HomeCell();
  FaultInjector g(*cell, ParseFault("drop"));
  Pick(*cell, g, "transfer", &grasped);
  EXPECT_TRUE(g.record().injected);
  EXPECT_FALSE(g.gripper().state().is_grasped);
  cell->Wait(1.0);
  EXPECT_LT(cell->world().brick(0).pose.translation().z(), 0.07);
  EXPECT_EQ(cell->truth().BinContents()["red"], 0);
}

TEST(Faults, BlackoutFreezeNoiseLatency) {
  {
    auto cell = HomeCell();
    FaultInjector f(*cell, ParseFault("blackout"));
    for (int i = 0; i < 3; ++i) EXPECT_EQ(cv::norm(f.camera().Capture().bgr, cv::NORM_INF), 0);
    EXPECT_GT(cv::mean(f.camera().Capture().bgr)[0], 50);
    EXPECT_TRUE(f.record().injected);
  }
  {
    auto cell = HomeCell();
    FaultInjector f(*cell, ParseFault("freeze:2"));
    const Frame first = f.camera().Capture();
    cell->Wait(0.2);
    for (int i = 0; i < 3; ++i) {
      const Frame again = f.camera().Capture();
      EXPECT_EQ(cv::norm(again.bgr, first.bgr, cv::NORM_INF), 0);
      EXPECT_EQ(again.timestamp_s, first.timestamp_s);
    }
    EXPECT_GT(f.camera().Capture().timestamp_s, first.timestamp_s);
    EXPECT_TRUE(f.record().injected);
  }
  {
    // The default trigger (the first capture): nothing to repeat yet, so the second capture
    // repeats the first, and that is when the fault is recorded.
    auto cell = HomeCell();
    FaultInjector f(*cell, ParseFault("freeze"));
    const Frame first = f.camera().Capture();
    EXPECT_FALSE(f.record().injected);
    cell->Wait(0.2);
    EXPECT_EQ(f.camera().Capture().timestamp_s, first.timestamp_s);
    EXPECT_TRUE(f.record().injected);
  }
  {
    auto cell = HomeCell();
    FaultInjector f(*cell, ParseFault("noise"));
    cell->Wait(1.0);  // at rest: two clean frames a frame period apart are then alike
    const cv::Mat noisy = f.camera().Capture().bgr;
    for (int i = 0; i < 2; ++i) f.camera().Capture();
    const cv::Mat clean1 = f.camera().Capture().bgr, clean2 = f.camera().Capture().bgr;
    auto spread = [](const cv::Mat& a, const cv::Mat& b) {
      cv::Mat d;
      cv::subtract(a, b, d, cv::noArray(), CV_32F);
      cv::Scalar mean, sd;
      cv::meanStdDev(d.reshape(1), mean, sd);
      return sd[0];
    };
    EXPECT_GT(spread(noisy, clean1), 20);
    EXPECT_LT(spread(clean1, clean2), 1);
    EXPECT_TRUE(f.record().injected);
  }
  {
    auto cell = HomeCell();
    FaultInjector f(*cell, ParseFault("latency:0.4"));
    const double t0 = cell->world().time();
    const Frame a = f.camera().Capture();
    EXPECT_NEAR(a.timestamp_s, t0, 1e-9);
    EXPECT_NEAR(cell->world().time(), t0 + 0.4, 0.003);
  }
}

// take: nothing while the bin is empty; the first capture that finds a brick in it takes that
// brick off the table (the frame still shows it; the next does not).
TEST(Faults, TakeRemovesAKittedBrickFromTheBin) {
  auto cell = HomeCell(3);
  FaultInjector f(*cell, ParseFault("take"));
  f.camera().Capture();
  EXPECT_FALSE(f.record().injected);  // nothing in the bin yet
  const BrickTruth first = cell->truth().Bricks().front();
  const Eigen::Vector2d bin = cell->world().world().scene.bin.centre;
  cell->world().MoveBrick(first.id, {bin.x(), bin.y(), 0.03}, 0);
  cell->Wait(0.5);
  int in_bin = 0;
  for (const BrickTruth& t : cell->truth().Bricks()) in_bin += t.in_bin;
  ASSERT_EQ(in_bin, 1);
  f.camera().Capture();
  ASSERT_TRUE(f.record().injected);
  EXPECT_EQ(f.record().colour, first.colour);
  in_bin = 0;
  for (const BrickTruth& t : cell->truth().Bricks()) in_bin += t.in_bin;
  EXPECT_EQ(in_bin, 0);
}

TEST(Faults, RemoveAndAddChangeTheTable) {
  {
    auto cell = HomeCell(3);
    FaultInjector f(*cell, ParseFault("remove"));
    const size_t before = cell->truth().Bricks().size();
    f.camera().Capture();
    EXPECT_EQ(cell->truth().Bricks().size(), before);
    f.camera().Capture();
    EXPECT_TRUE(f.record().injected);
    int on_table = 0;
    for (const BrickTruth& t : cell->truth().Bricks())
      on_table += std::abs(t.centre.x() - 0.45) < 0.5 && std::abs(t.centre.y()) < 0.6;
    EXPECT_EQ(on_table, static_cast<int>(before) - 1);
  }
  {
    SceneSpec spec = LoadSceneSpec(testing::SourcePath("scenes/demo1_simple.yaml"));
    const FaultSpec add = ParseFault("add:1.0");
    FaultInjector::PrepareScene(add, {"blue"}, 5, &spec);
    ASSERT_EQ(spec.events.size(), 1u);
    SimCell cell(GenerateWorld(spec, 5), testing::PandaChain());
    FaultInjector f(cell, add);
    const size_t before = cell.truth().Bricks().size();
    f.camera().Capture();
    EXPECT_FALSE(f.record().injected);
    cell.Wait(1.5);
    f.camera().Capture();
    EXPECT_TRUE(f.record().injected);
    EXPECT_EQ(cell.truth().Bricks().size(), before + 1);
  }
}

TEST(Faults, DisconnectLosesTheLinkUntilReconnected) {
  auto cell = HomeCell();
  FaultInjector f(*cell, ParseFault("disconnect"));
  JointVector goal = f.arm().state().q;
  goal[0] += 0.4;
  const JointTrajectory t = PlanJointMove(cell->chain(), f.arm().state().q, goal);
  EXPECT_THROW(f.arm().Execute(t), ConnectionLost);
  EXPECT_TRUE(f.record().injected);
  EXPECT_THROW(f.arm().state(), ConnectionLost) << "no link until reconnected";
  EXPECT_THROW(f.arm().Execute(t), ConnectionLost);
  const double t_lost = cell->world().time();
  ASSERT_TRUE(f.arm().Reconnect());
  EXPECT_NEAR(cell->world().time() - t_lost, FaultInjector::kReconnectSeconds, 0.01);
  EXPECT_LT(f.arm().state().dq.norm(), 1e-2) << "the arm was brought to rest";
  // Only the trigger-th move failed: the arm moves on from where it stopped.
  const JointTrajectory back = PlanJointMove(cell->chain(), f.arm().state().q, goal);
  EXPECT_TRUE(f.arm().Execute(back).ok());
}

}  // namespace
}  // namespace brickkit
