// One suite of interface tests, run against the fake backend and the MuJoCo backend: what the
// controller relies on must hold for both.
#include <gtest/gtest.h>

#include <functional>

#include "backend_test_util.hpp"
#include "brickkit/backend.hpp"
#include "brickkit/errors.hpp"
#include "brickkit/fake_backend.hpp"
#include "brickkit/pick_motion.hpp"
#include "brickkit/trajectory.hpp"

namespace brickkit {
namespace {

struct Harness {
  Backend backend;
  std::function<void()> put_object_in_fingers;  // a 15.8 mm wide object for the next grasp
};

Harness MakeFake() {
  struct Parts {
    FakeArm arm{testing::PandaChain(), JointVector(panda::kHomeQ.data())};
    FakeGripper gripper;
    FakeCamera camera{CameraModel::FromFovy(640, 480, 42, Eigen::Isometry3d::Identity())};
  };
  auto parts = std::make_shared<Parts>();
  parts->camera.Push(cv::Mat(480, 640, CV_8UC3, cv::Scalar(200, 200, 200)));
  Harness h;
  h.backend = {&parts->arm, &parts->gripper, &parts->camera, nullptr, parts};
  h.put_object_in_fingers = [p = parts.get()] { p->gripper.set_object_width(0.0158); };
  return h;
}

Harness MakeSim() {
  std::shared_ptr<SimCell> cell = testing::HomeCell(1);
  Harness h;
  h.backend = {&cell->arm(), &cell->gripper(), &cell->camera(), &cell->truth(), cell};
  h.put_object_in_fingers = [c = cell.get()] {
    // Reach down around the brick on the table, as a pick would (once: after an opening the
    // brick is still between the fingers).
    const SimWorld::BrickState b = c->world().brick(0);
    const Eigen::Vector3d grasp = b.pose.translation() + Eigen::Vector3d(0, 0, 0.0058);
    if ((c->TcpPosition() - grasp).norm() < 0.003) return;
    const Eigen::Matrix3d R = b.pose.linear();
    const PickPlan plan =
        PlanPicks(c->chain(), c->arm().state().q, {{grasp, std::atan2(R(1, 0), R(0, 0))}});
    ASSERT_TRUE(plan.ok()) << plan.failure;
    for (const TrajectorySegment& s : plan.segments) {
      ASSERT_TRUE(c->arm().Execute(s.trajectory).ok());
      if (s.phase == "descend") break;
    }
  };
  return h;
}

class BackendInterface : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { h_ = GetParam() == "fake" ? MakeFake() : MakeSim(); }
  Harness h_;
};

TEST_P(BackendInterface, ExecutesAJointMoveToItsEnd) {
  Arm& arm = *h_.backend.arm;
  const ArmState s0 = arm.state();
  JointVector goal = s0.q;
  goal[0] += 0.3;
  goal[3] += 0.2;
  const Chain chain = testing::PandaChain();
  const JointTrajectory t = PlanJointMove(chain, s0.q, goal);
  const ExecutionResult r = arm.Execute(t);
  EXPECT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.samples_commanded, t.positions.size());
  EXPECT_LT((arm.state().q - goal).cwiseAbs().maxCoeff(), 5e-3);
  EXPECT_GT(arm.state().time_s, s0.time_s + 0.9 * t.duration());
}

TEST_P(BackendInterface, RejectsAJumpWithoutMoving) {
  Arm& arm = *h_.backend.arm;
  const JointVector q = arm.state().q;
  JointTrajectory jump;
  jump.positions = {q, q + JointVector::Constant(0.05)};
  const ExecutionResult r = arm.Execute(jump);
  EXPECT_EQ(r.status, ExecutionResult::Status::kRejected);
  EXPECT_LT((arm.state().q - q).cwiseAbs().maxCoeff(), 1e-3);
}

TEST_P(BackendInterface, GripperSemantics) {
  Gripper& g = *h_.backend.gripper;
  EXPECT_FALSE(g.Grasp(0.0158, 0.1, 20, 0.005, 0.005)) << "a grasp on nothing must fail";
  EXPECT_FALSE(g.state().is_grasped);
  EXPECT_TRUE(g.Move(0.08, 0.1));
  EXPECT_NEAR(g.state().width, 0.08, 2e-3);
  h_.put_object_in_fingers();
  EXPECT_TRUE(g.Grasp(0.0158, 0.1, 20, 0.005, 0.005));
  EXPECT_TRUE(g.state().is_grasped);
  EXPECT_NEAR(g.state().width, 0.0158, 0.002);
  // A grasp expecting a much wider object fails even though something is held.
  EXPECT_TRUE(g.Move(0.08, 0.1));
  EXPECT_FALSE(g.state().is_grasped);
  h_.put_object_in_fingers();
  EXPECT_FALSE(g.Grasp(0.030, 0.1, 20, 0.005, 0.005));
  EXPECT_THROW(g.Move(0.2, 0.1), BackendError);
}

TEST_P(BackendInterface, CameraGivesFramesOfItsModelsSize) {
  Camera& c = *h_.backend.camera;
  const Frame a = c.Capture();
  const Frame b = c.Capture();
  EXPECT_EQ(a.bgr.cols, c.model().width);
  EXPECT_EQ(a.bgr.rows, c.model().height);
  EXPECT_EQ(a.bgr.type(), CV_8UC3);
  EXPECT_GE(b.timestamp_s, a.timestamp_s);
}

INSTANTIATE_TEST_SUITE_P(FakeAndSim, BackendInterface, ::testing::Values("fake", "sim"));

}  // namespace
}  // namespace brickkit
