// The MuJoCo backend behind the seams: tracking at full speed, the gripper's libfranka
// semantics, a brick held through a full-speed transfer, a camera that renders on capture.
#include <gtest/gtest.h>

#include "brickkit/errors.hpp"
#include "brickkit/panda.hpp"
#include "brickkit/paths.hpp"
#include "brickkit/pick_motion.hpp"
#include "brickkit/scene.hpp"
#include "brickkit/sim_backend.hpp"
#include "test_util.hpp"

namespace brickkit {
namespace {

using testing::SourcePath;

Chain PandaChain() { return Chain::FromUrdfFile(SourcePath("models/panda/panda.urdf")); }

// demo1 with the arm starting at home and one red 2x4 brick in front of it.
std::unique_ptr<SimCell> OneBrickCell(uint64_t seed = 3) {
  SceneSpec spec = LoadSceneSpec(SourcePath("scenes/demo1_simple.yaml"));
  spec.robot.q.assign(panda::kHomeQ.begin(), panda::kHomeQ.end());
  spec.bricks = {{"red", {1, 1}, {"2x4"}, 0}};
  return std::make_unique<SimCell>(GenerateWorld(spec, seed), PandaChain());
}

PickTarget TargetOf(const SimCell& cell, int id) {
  const SimWorld::BrickState s = const_cast<SimCell&>(cell).world().brick(id);
  const Eigen::Matrix3d R = s.pose.linear();
  // The TCP 1 mm above the top face: the 18 mm pads then reach to 1.6 mm above the table.
  return {s.pose.translation() + Eigen::Vector3d(0, 0, 0.0058), std::atan2(R(1, 0), R(0, 0))};
}

PickMotionOptions OptionsFor(SimCell& cell) {
  PickMotionOptions o;
  const BinSpec& bin = cell.world().world().scene.bin;
  o.bin_B = Eigen::Vector3d(bin.centre.x(), bin.centre.y(), 0);
  return o;
}

TEST(SimBackend, GraspSemanticsFollowLibfranka) {
  auto cell = OneBrickCell();
  Gripper& g = cell->gripper();
  EXPECT_NEAR(g.state().width, 0.08, 1e-3);
  // A grasp on nothing: the fingers close past the window.
  EXPECT_FALSE(g.Grasp(0.0158, 0.1, 20, 0.005, 0.005));
  EXPECT_FALSE(g.state().is_grasped);
  EXPECT_LT(g.state().width, 0.005);
  EXPECT_TRUE(g.Move(0.08, 0.1));
  EXPECT_NEAR(g.state().width, 0.08, 1e-3);
  EXPECT_THROW(g.Move(0.09, 0.1), BackendError);
  EXPECT_THROW(g.Grasp(0.02, 0.1, 25, 0.005, 0.005), BackendError);
}

TEST(SimBackend, CaptureRendersTheCurrentWorldWithoutPassingTime) {
  auto cell = OneBrickCell();
  const double t0 = cell->arm().state().time_s;
  const Frame a = cell->camera().Capture();
  EXPECT_EQ(a.bgr.cols, 640);
  EXPECT_EQ(a.depth.type(), CV_32FC1);
  EXPECT_DOUBLE_EQ(a.timestamp_s, t0);
  EXPECT_EQ(cell->frames_captured(), 1u);
  cell->Wait(0.1);
  const Frame b = cell->camera().Capture();
  EXPECT_NEAR(b.timestamp_s, t0 + 0.1, 1e-9);
  EXPECT_EQ(cell->frames_captured(), 2u);
}

// The whole course-project pick at full speed: the TCP tracks the plan to 2 mm, the grasp of
// a 2x4 brick (15.8 mm) succeeds, the brick stays in the fingers through the transfer and lands
// in the bin.
TEST(SimBackend, FullSpeedPickTracksHoldsAndDeliversTheBrick) {
  auto cell = OneBrickCell();
  const PickPlan plan =
      PlanPicks(cell->chain(), cell->arm().state().q, {TargetOf(*cell, 0)}, OptionsFor(*cell));
  ASSERT_TRUE(plan.ok()) << plan.failure;
  double max_tcp_error = 0;
  Eigen::Vector3d brick_in_hand_after_lift = Eigen::Vector3d::Zero();
  for (const TrajectorySegment& s : plan.segments) {
    const ExecutionResult r = cell->arm().Execute(s.trajectory);
    ASSERT_TRUE(r.ok()) << s.phase << ": " << r.message;
    max_tcp_error = std::max(max_tcp_error, r.max_tcp_error);
    const Eigen::Vector3d brick = cell->world().brick(0).pose.translation();
    if (s.phase == "descend") {
      EXPECT_TRUE(cell->gripper().Grasp(0.0158, 0.1, 20, 0.005, 0.005));
      EXPECT_TRUE(cell->gripper().state().is_grasped);
    } else if (s.phase == "lift") {
      brick_in_hand_after_lift = brick - cell->TcpPosition();
      EXPECT_GT(brick.z(), 0.1);
    } else if (s.phase == "transfer") {
      // Held through a full-speed transfer: the brick did not move in the fingers.
      EXPECT_TRUE(cell->gripper().state().is_grasped);
      EXPECT_LT(((brick - cell->TcpPosition()) - brick_in_hand_after_lift).norm(), 2e-3);
      EXPECT_TRUE(cell->gripper().Move(0.08, 0.1));
      cell->Wait(0.5);
    }
  }
  EXPECT_LT(max_tcp_error, 2e-3);
  EXPECT_EQ(cell->truth().BinContents()["red"], 1);
}

TEST(SimBackend, RejectsATrajectoryThatBreaksALimitOrStartsElsewhere) {
  auto cell = OneBrickCell();
  JointTrajectory jump;
  const JointVector q = cell->arm().state().q;
  jump.positions = {q, q + JointVector::Constant(0.01)};  // 10 rad/s in one millisecond
  const ExecutionResult r = cell->arm().Execute(jump);
  EXPECT_EQ(r.status, ExecutionResult::Status::kRejected);
  EXPECT_NE(r.message.find("velocity"), std::string::npos) << r.message;
  JointTrajectory far;
  far.positions = {q + JointVector::Constant(0.2)};
  EXPECT_EQ(cell->arm().Execute(far).status, ExecutionResult::Status::kRejected);
  EXPECT_LT((cell->arm().state().q - q).norm(), 1e-3);  // nothing moved
}

TEST(SimBackend, AMonitorStopsTheArmSmoothly) {
  auto cell = OneBrickCell();
  const PickPlan plan =
      PlanPicks(cell->chain(), cell->arm().state().q, {TargetOf(*cell, 0)}, OptionsFor(*cell));
  ASSERT_TRUE(plan.ok());
  const JointTrajectory& approach = plan.segments.front().trajectory;
  const double t0 = cell->arm().state().time_s;
  const ExecutionResult r = cell->arm().Execute(
      approach, [&](const ArmState& s) { return s.time_s - t0 < 0.3 * approach.duration(); });
  EXPECT_EQ(r.status, ExecutionResult::Status::kStopped);
  EXPECT_LT(cell->arm().state().dq.norm(), 1e-2);
  EXPECT_GT((cell->arm().state().q - approach.positions.back()).norm(), 0.05);
}

}  // namespace
}  // namespace brickkit
