// The choice of the next brick (src/control/target_choice.cpp) on hand-made detections: which
// bricks may be two touching ones, and that those wait until no other brick of their colour is
// left.
#include <gtest/gtest.h>

#include "brickkit/brick_family.hpp"
#include "brickkit/cell_config.hpp"
#include "brickkit/kinematics.hpp"
#include "brickkit/scene.hpp"
#include "brickkit/target_choice.hpp"
#include "test_util.hpp"

namespace brickkit {
namespace {

Brick Flat(const std::string& colour, const std::string& size, double x, double y, double u) {
  const BrickSize& s = BrickSizeByName(size);
  Brick b;
  b.colour = colour;
  b.size = size;
  b.u = u;
  b.score = 0.9;
  b.has_pose = true;
  b.centre_B = Eigen::Vector3d(x, y, kBrickHeight + kStudHeight);
  b.length = s.length;
  b.width = s.width;
  return b;
}

TEST(MayBeAPair, DependsOnWhatTheCellStocks) {
  const Brick b2x4 = Flat("red", "2x4", 0.45, 0, 100);
  const Brick b2x6 = Flat("red", "2x6", 0.45, 0, 100);
  const Brick b2x3 = Flat("red", "2x3", 0.45, 0, 100);
  // Two 1x4 side by side look like a 2x4: push one half along.
  EXPECT_EQ(MayBeAPair(b2x4, {"1x4", "2x4"}), std::optional<bool>(true));
  // Two 2x2 end to end are equal halves: the grasp takes one, no push.
  EXPECT_EQ(MayBeAPair(b2x4, {"2x2", "2x4"}), std::nullopt);
  // A 2x4 and a 2x2 end to end look like a 2x6: push one end across.
  EXPECT_EQ(MayBeAPair(b2x6, {"2x2", "2x4", "2x6"}), std::optional<bool>(false));
  EXPECT_EQ(MayBeAPair(b2x6, {"2x6"}), std::nullopt);
  // A 2x2 and a 1x2 side by side look like a 2x3 (regression 11134 kitted both as one).
  EXPECT_EQ(MayBeAPair(b2x3, {"1x2", "2x2", "2x3", "2x4"}), std::optional<bool>(false));
  EXPECT_EQ(MayBeAPair(b2x3, {"1x4", "2x3", "2x4"}), std::nullopt);
}

TEST(ChooseTarget, ABrickThatMayBeTwoWaitsUntilNoOtherOfItsColourIsLeft) {
  CellConfig cell;
  cell.stock = {"1x4", "2x4", "2x3"};
  DetectionResult seen;
  // Left-most in the image: the 2x4 (maybe two 1x4); then a 2x3 that can only be itself.
  seen.bricks = {Flat("red", "2x4", 0.40, 0.10, 100), Flat("red", "2x3", 0.50, -0.10, 300)};
  const Frame frame;  // no depth: nothing seen under the pads
  ChoiceInputs in;
  in.need = {{"red", 2}};
  TargetChoice c = ChooseTarget(seen, frame, cell, in);
  ASSERT_NE(c.target(), nullptr);
  EXPECT_EQ(c.target()->brick.size, "2x3");
  EXPECT_EQ(c.candidates[0].probe, std::optional<bool>(true));

  // Alone, the 2x4 is chosen (and the controller probes it first).
  seen.bricks.pop_back();
  c = ChooseTarget(seen, frame, cell, in);
  ASSERT_NE(c.target(), nullptr);
  EXPECT_EQ(c.target()->brick.size, "2x4");

  // Pushed already (it moved whole): one brick, the left-most rule again.
  seen.bricks.push_back(Flat("red", "2x3", 0.50, -0.10, 300));
  in.probed = {Eigen::Vector2d(0.41, 0.10)};
  c = ChooseTarget(seen, frame, cell, in);
  ASSERT_NE(c.target(), nullptr);
  EXPECT_EQ(c.target()->brick.size, "2x4");
  EXPECT_FALSE(c.target()->probe.has_value());
}

// Regression 19124: a 1x4 end to end with a 2x4. A 1x4 may be two 1x2, so one half is taken,
// the pads overhanging its end by a few millimetres; at the 2x4's end the fingers close on the
// wider 2x4 and miss. The half at the free end is taken instead.
TEST(ChooseGrasp, NotTheHalfWhereAWiderBrickTouchesTheEnd) {
  const Brick b1x4 = Flat("red", "1x4", 0.45, 0.0, 100);
  const BrickSize& s1x4 = BrickSizeByName("1x4");
  const BrickSize& s2x4 = BrickSizeByName("2x4");
  const double touching = 0.45 + 0.5 * (s1x4.length + s2x4.length);
  const std::vector<Brick> seen = {b1x4, Flat("red", "2x4", touching, 0.0, 130)};
  const Frame frame;  // no depth: only the other detection can stand in the way
  const std::vector<std::string> stock = {"1x2", "1x4", "2x4"};
  const Target alone = ChooseGrasp(seen[0], frame, stock);
  ASSERT_TRUE(alone.clear);
  EXPECT_GT(alone.at.x(), 0.45);  // without the others: the +x half first, by the 2x4
  const Target t = ChooseGrasp(seen[0], frame, stock, &seen);
  EXPECT_TRUE(t.clear);
  EXPECT_LT(t.at.x(), 0.45);  // the half away from the 2x4
  EXPECT_TRUE(FingersMeetAnother(seen[0], alone.at, 0.0, s1x4.width, alone.opening, seen));
  EXPECT_FALSE(FingersMeetAnother(seen[0], t.at, 0.0, s1x4.width, t.opening, seen));
  // A neighbour no wider than the brick (another 1x4 end to end) is not met before it.
  const std::vector<Brick> pair = {b1x4, Flat("red", "1x4", 0.45 + s1x4.length, 0.0, 130)};
  EXPECT_FALSE(FingersMeetAnother(pair[0], alone.at, 0.0, s1x4.width, alone.opening, pair));
}

// Regression 27082, lighting 26022: a 2x6 (which two 2x3 end to end could be) is taken at one
// half, 13 mm off its centre, and reached 37 mm one way from the TCP: let go with the TCP over
// a slot 34 mm inside the bin's wall, it was not in the bin after. Its centre comes down over
// the slot instead, wherever the hand turns it between the grasp and the release.
TEST(PlanKitPickOverSlot, ABrickTakenOffItsCentreComesDownWithItsCentreOverTheSlot) {
  const Chain chain = Chain::FromUrdfFile(testing::SourcePath("models/panda/panda.urdf"));
  CellConfig cell = LoadCellConfig(testing::SourcePath("config/cell.yaml"));
  ApplyLayout(LoadSceneSpec(testing::SourcePath("scenes/regression.yaml")), &cell);
  const double half_2x6 = 0.5 * BrickSizeByName("2x6").length;
  for (const double yaw : {-1.2, 0.0, 0.7, 2.0}) {
    for (const int k : {0, 4, 1}) {  // slots near the bin's -x wall, its +x wall, the middle
      const Eigen::Vector2d slot = BinSlot(cell, k);
      const Eigen::Vector3d grasp(0.46, -0.04, 0.012);
      const Eigen::Vector3d along(std::cos(yaw), std::sin(yaw), 0);
      const Eigen::Vector3d centre = grasp + 0.013 * along;
      PickMotionOptions motion = KitPickMotion(cell, false);
      const PickTarget target{grasp, yaw};
      Eigen::Vector2d said;  // where the planner says the centre comes down
      const PickPlan plan =
          PlanKitPickOverSlot(chain, cell, motion.home, target, centre, slot, &motion, &said);
      ASSERT_TRUE(plan.ok()) << plan.failure;
      const Eigen::Vector2d lands =
          motion.bin_B.head<2>() + HeldOffsetAtRelease(chain, plan, target, centre);
      EXPECT_LT((said - lands).norm(), 1e-12);
      EXPECT_LT((lands - slot).norm(), 0.001) << "yaw " << yaw << " slot " << k;
      EXPECT_NEAR((motion.bin_B.head<2>() - slot).norm(), 0.013, 0.001);
      // Both ends inside the walls, by the 1 cm the slots leave a centred 2x6.
      EXPECT_LE(std::abs(lands.x() - cell.bin_centre.x()) + half_2x6,
                cell.bin_inner_half.x() - 0.009);
      // Taken at its centre, the TCP comes down over the slot.
      PickMotionOptions centred = KitPickMotion(cell, false);
      ASSERT_TRUE(
          PlanKitPickOverSlot(chain, cell, centred.home, target, grasp, slot, &centred, &said)
              .ok());
      EXPECT_LT((centred.bin_B.head<2>() - slot).norm(), 1e-12);
    }
  }
}

}  // namespace
}  // namespace brickkit
