// The grasp epsilon rule and HwGripper over a simulated hand.
#include <gtest/gtest.h>

#include "brickkit/errors.hpp"
#include "brickkit/hw_gripper.hpp"
#include "hw/hw_fixture.hpp"

namespace brickkit {
namespace {

constexpr double kBrick2x4Width = 0.0158;  // m

TEST(FrankaGrasp, EpsilonTableFor2x4Brick) {
  const GraspRequest req{kBrick2x4Width, 0.1, 20, 0.005, 0.005};
  struct Row {
    double opening, force;
    bool success;
  };
  const Row rows[] = {
      {0.0159, 20, true},   // the brick
      {0.0158, 5, true},    // exactly the width, less force
      {0.0108, 20, true},   // width - eps_inner (edge, included)
      {0.0208, 20, true},   // width + eps_outer (edge, included)
      {0.0107, 20, false},  // just inside the inner edge
      {0.0209, 20, false},  // just beyond the outer edge
      {0.0, 20, false},     // nothing between the fingers
      {0.021, 20, false},   // a larger object
      {0.0159, 25, false},  // more force than requested
  };
  for (const Row& r : rows) {
    const GraspOutcome o = EvaluateGrasp(req, r.opening, r.force);
    EXPECT_EQ(o.success, r.success) << r.opening << " m, " << r.force << " N: " << o.reason;
    EXPECT_EQ(o.reason.empty(), r.success);
  }
}

struct HandRig {
  testing::SimHand* hand = nullptr;
  std::unique_ptr<HwGripper> gripper;
  std::vector<std::string> log;
};

std::unique_ptr<HandRig> MakeHand() {
  auto rig = std::make_unique<HandRig>();
  auto hand = std::make_unique<testing::SimHand>();
  rig->hand = hand.get();
  HandRig* raw = rig.get();
  rig->gripper =
      std::make_unique<HwGripper>(std::move(hand), testing::TestConfig(),
                                  [raw](const std::string& l) { raw->log.push_back(l); });
  return rig;
}

TEST(FrankaGrasp, GripperSemanticsOverSimulatedHand) {
  auto rig = MakeHand();
  rig->hand->object_width = 0.0159;
  EXPECT_TRUE(rig->gripper->Grasp(kBrick2x4Width, 0.1, 20, 0.005, 0.005));
  EXPECT_TRUE(rig->gripper->state().is_grasped);
  EXPECT_NEAR(rig->gripper->state().width, 0.0159, 1e-12);
  rig->hand->object_width.reset();
  EXPECT_FALSE(rig->gripper->Grasp(kBrick2x4Width, 0.1, 20, 0.005, 0.005));
  EXPECT_FALSE(rig->gripper->state().is_grasped);
  rig->hand->object_width = 0.021;
  EXPECT_FALSE(rig->gripper->GraspWithDefaults(kBrick2x4Width));
  EXPECT_EQ(rig->gripper->disagreements(), 0);
  EXPECT_TRUE(rig->log.empty());
  rig->hand->object_width.reset();
  EXPECT_TRUE(rig->gripper->Move(0.08, 0.1));
  EXPECT_NEAR(rig->gripper->state().width, 0.08, 1e-12);
}

// A new session with the hand (after its link dropped) replaces the port; a hand that cannot
// open one says so.
TEST(FrankaGrasp, ReconnectOpensANewSessionWithTheHand) {
  auto rig = MakeHand();
  EXPECT_FALSE(rig->gripper->Reconnect()) << "no factory: no way to reconnect";
  std::vector<std::string> log;
  testing::SimHand* current = nullptr;
  bool factory_fails = false;
  HwGripper gripper(
      std::make_unique<testing::SimHand>(), testing::TestConfig(),
      [&](const std::string& l) { log.push_back(l); },
      [&]() -> std::unique_ptr<GripperPort> {
        if (factory_fails) throw BackendError("franka gripper: network: no route to host");
        auto hand = std::make_unique<testing::SimHand>();
        hand->object_width = 0.0159;  // it still holds the brick
        current = hand.get();
        return hand;
      });
  ASSERT_TRUE(gripper.Reconnect());
  ASSERT_NE(current, nullptr);
  EXPECT_TRUE(gripper.Grasp(kBrick2x4Width, 0.1, 20, 0.005, 0.005)) << "the new session is used";
  EXPECT_NE(log.back().find("reconnected"), std::string::npos) << log.back();
  factory_fails = true;
  EXPECT_FALSE(gripper.Reconnect());
  EXPECT_NE(log.back().find("no route to host"), std::string::npos) << log.back();
}

TEST(FrankaGrasp, HandVerdictThatDisagreesWithTheRuleIsLogged) {
  auto rig = MakeHand();
  rig->hand->object_width = 0.0159;
  rig->hand->lie = true;
  EXPECT_FALSE(rig->gripper->Grasp(kBrick2x4Width, 0.1, 20));  // the hand's verdict wins
  EXPECT_EQ(rig->gripper->disagreements(), 1);
  ASSERT_EQ(rig->log.size(), 1u);
  EXPECT_NE(rig->log[0].find("epsilon rule says true"), std::string::npos) << rig->log[0];
}

TEST(FrankaGrasp, BadArgumentsAreRefusedBeforeTheHandMoves) {
  auto rig = MakeHand();
  EXPECT_THROW(rig->gripper->Grasp(0.09, 0.1, 20), InputError);     // wider than the hand
  EXPECT_THROW(rig->gripper->Grasp(0.0158, 0.5, 20), InputError);   // too fast
  EXPECT_THROW(rig->gripper->Grasp(0.0158, 0.1, 200), InputError);  // beyond max_grasp_force
  EXPECT_THROW(rig->gripper->Grasp(0.0158, 0.1, 20, -0.001), InputError);
  EXPECT_THROW(rig->gripper->Move(-0.01, 0.1), InputError);
  EXPECT_NEAR(rig->gripper->state().width, 0.08, 1e-12);  // untouched
}

}  // namespace
}  // namespace brickkit
