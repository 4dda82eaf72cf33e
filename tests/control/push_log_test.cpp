// The probing pushes' rules (src/control/push_log.cpp) on hand-made detections: which blobs are
// pushed again and which way, how a push is judged from the next look, and when a brick that
// came apart is known to be two. The kit tests reach these branches only where a seed happens
// to lead there, and perception changes move seeds' paths (the third push, across, lost its
// regression case, 19114, in session 18).
#include <gtest/gtest.h>

#include "brickkit/brick_family.hpp"
#include "brickkit/push_log.hpp"

namespace brickkit {
namespace {

Brick Seen(const std::string& colour, const std::string& size, double x, double y, double yaw = 0) {
  const BrickSize& s = BrickSizeByName(size);
  Brick b;
  b.colour = colour;
  b.size = size;
  b.has_pose = true;
  b.centre_B = Eigen::Vector3d(x, y, kBrickHeight + kStudHeight);
  b.yaw = yaw;
  b.length = s.length;
  b.width = s.width;
  return b;
}

TEST(PushLog, ABlobIsPushedTwiceAndAThirdTimeOnlyTheOtherWay) {
  const Eigen::Vector2d at(0.45, 0.05);
  PushLog log;
  EXPECT_TRUE(log.MayPushBlob(at, true));
  // Side by side: pushed along; it moved whole 2 cm, and is followed there.
  log.Add(at, at + Eigen::Vector2d(0.02, 0), "", "red", true);
  const Eigen::Vector2d moved = at + Eigen::Vector2d(0.02, 0);
  EXPECT_EQ(log.TimesPushed(moved), 1);
  EXPECT_TRUE(log.MayPushBlob(moved, true));
  log.Add(moved, moved + Eigen::Vector2d(0.02, 0), "", "red", true);
  const Eigen::Vector2d again = moved + Eigen::Vector2d(0.02, 0);
  EXPECT_EQ(log.TimesPushed(again), 2);
  // Twice along: not a third time along ...
  EXPECT_FALSE(log.MayPushBlob(again, true));
  // ... but the pair now lies end to end: once across.
  EXPECT_TRUE(log.PushedOnlyTheOtherWay(again, false));
  EXPECT_TRUE(log.MayPushBlob(again, false));
  log.Add(again, again + Eigen::Vector2d(0, 0.02), "", "red", false);
  const Eigen::Vector2d last = again + Eigen::Vector2d(0, 0.02);
  EXPECT_EQ(log.TimesPushed(last), 3);
  EXPECT_FALSE(log.MayPushBlob(last, false));
  EXPECT_FALSE(log.MayPushBlob(last, true));
  // A blob elsewhere has its own count.
  EXPECT_EQ(log.TimesPushed(Eigen::Vector2d(0.30, -0.10)), 0);
  EXPECT_EQ(log.Probed().size(), 6u);
}

TEST(PushLog, ABlobPushedTwiceTheSameWayIsNotPushedAcross) {
  const Eigen::Vector2d at(0.45, 0.05);
  PushLog log;
  log.Add(at, at, "", "blue", false);
  log.Add(at, at, "", "blue", false);
  EXPECT_FALSE(log.MayPushBlob(at, false));
  // Pushed across only: along is the other way, so once more along is allowed.
  EXPECT_TRUE(log.MayPushBlob(at, true));
}

TEST(PushLog, APushIsJudgedHeldCameApartOrNotYet) {
  const Eigen::Vector2d at(0.45, 0.05), to(0.47, 0.05);
  PushLog log;
  log.Add(at, to, "2x3", "red", true);
  log.Add(Eigen::Vector2d(0.30, -0.10), Eigen::Vector2d(0.30, -0.08), "2x4", "blue", false);
  log.Add(Eigen::Vector2d(0.55, 0.15), Eigen::Vector2d(0.55, 0.17), "2x6", "red", false);

  DetectionResult seen;
  // The red 2x3 is seen again where it went: it held together.
  seen.bricks.push_back(Seen("red", "2x3", 0.47, 0.051));
  // Where the blue "2x4" was: a 1x4 and another 1x4 5 mm apart: it came apart.
  seen.bricks.push_back(Seen("blue", "1x4", 0.30, -0.1045));
  seen.bricks.push_back(Seen("blue", "1x4", 0.30, -0.0918));
  // Where the red 2x6 went: a 2x4 and a 2x2 still touching (0.4 mm): not judged yet.
  seen.bricks.push_back(Seen("red", "2x4", 0.55, 0.17, M_PI / 2));
  seen.bricks.push_back(
      Seen("red", "2x2", 0.55, 0.17 + 0.5 * (0.0318 + 0.0158) + 0.0004, M_PI / 2));
  log.Judge(seen);
  ASSERT_EQ(log.pushes().size(), 3u);
  EXPECT_EQ(log.pushes()[0].held, 1);
  EXPECT_EQ(log.pushes()[1].held, 0);
  EXPECT_EQ(log.pushes()[2].held, -1);

  // A judged push is not judged again: the 2x3 seen in two pieces later stays held.
  DetectionResult later;
  later.bricks.push_back(Seen("red", "2x2", 0.462, 0.05));
  later.bricks.push_back(Seen("red", "1x2", 0.482, 0.05));
  log.Judge(later);
  EXPECT_EQ(log.pushes()[0].held, 1);
}

TEST(PushLog, ABrickThatHeldTogetherIsNotProbedAgainAsThatSize) {
  const std::vector<std::string> stock = {"1x2", "2x2", "2x3", "2x4"};
  const Brick b = Seen("red", "2x3", 0.45, 0.05);
  PushLog log;
  double yaw = 0;
  bool known_pair = true;
  // A 2x3 can be a 2x2 and a 1x2 end to end: push one end across.
  EXPECT_EQ(log.PairProbe(b, stock, &yaw, &known_pair), std::optional<bool>(false));
  EXPECT_FALSE(known_pair);
  log.Add({0.45, 0.05}, {0.45, 0.06}, "2x3", "red", false);
  // Not judged yet (the arm hid it): a push that showed nothing vouches for nothing, so a 2x3
  // seen there is probed again.
  EXPECT_EQ(log.PairProbe(b, stock, &yaw, &known_pair), std::optional<bool>(false));
  EXPECT_FALSE(known_pair);
  DetectionResult seen;
  seen.bricks.push_back(Seen("red", "2x3", 0.45, 0.06));
  log.Judge(seen);
  EXPECT_EQ(log.PairProbe(Seen("red", "2x3", 0.45, 0.06), stock, &yaw, &known_pair), std::nullopt);
  EXPECT_FALSE(known_pair);
  // Seen as another size there since (pushed against a neighbour): probed again.
  EXPECT_EQ(log.PairProbe(Seen("red", "2x4", 0.45, 0.06), {"1x4", "2x4"}, &yaw, &known_pair),
            std::optional<bool>(true));
}

TEST(PushLog, APushThatShowedOneBrickNoLongerVouchesOnceThatBrickIsTaken) {
  const std::vector<std::string> stock = {"1x4", "2x4"};
  PushLog log;
  double yaw = 0;
  bool known_pair = false;
  // A 2x4 pushed one half along held together: one brick, not probed again there.
  log.Add({0.42, 0.21}, {0.39, 0.22}, "2x4", "red", true);
  DetectionResult seen;
  seen.bricks.push_back(Seen("red", "2x4", 0.39, 0.22));
  log.Judge(seen);
  const Brick later = Seen("red", "2x4", 0.40, 0.22);
  EXPECT_EQ(log.PairProbe(later, stock, &yaw, &known_pair), std::nullopt);
  // Another brick's leaving the table, of another size or colour, changes nothing.
  log.Taken({0.39, 0.22}, "1x4", "red");
  log.Taken({0.39, 0.22}, "2x4", "blue");
  log.Taken({0.30, 0.10}, "2x4", "red");
  EXPECT_EQ(log.PairProbe(later, stock, &yaw, &known_pair), std::nullopt);
  // That one taken, a 2x4 seen there since is another blob: probed.
  log.Taken({0.39, 0.22}, "2x4", "red");
  EXPECT_EQ(log.PairProbe(later, stock, &yaw, &known_pair), std::optional<bool>(true));
  EXPECT_FALSE(known_pair);
}

TEST(PushLog, ABrickThatCameApartAndLooksWholeAgainIsAKnownPair) {
  const std::vector<std::string> stock = {"1x2", "2x2", "2x3"};
  PushLog log;
  double yaw = 0;
  bool known_pair = false;
  log.Add({0.45, 0.05}, {0.45, 0.07}, "2x3", "blue", false);
  DetectionResult apart;
  apart.bricks.push_back(Seen("blue", "2x2", 0.45, 0.065));
  apart.bricks.push_back(Seen("blue", "1x2", 0.45, 0.086, M_PI / 2));  // 5 mm apart
  log.Judge(apart);
  ASSERT_EQ(log.pushes()[0].held, 0);
  // Shoved back together, it looks like a 2x3 once more: probed a second time.
  const Brick whole = Seen("blue", "2x3", 0.45, 0.07);
  EXPECT_EQ(log.PairProbe(whole, stock, &yaw, &known_pair), std::optional<bool>(false));
  EXPECT_FALSE(known_pair);
  log.Add({0.45, 0.07}, {0.45, 0.08}, "2x3", "blue", false);
  log.Judge(apart);  // the second push is seen to come apart as well
  // Twice pushed, and it came apart: two bricks, never picked as one.
  EXPECT_EQ(log.PairProbe(Seen("blue", "2x3", 0.45, 0.08), stock, &yaw, &known_pair), std::nullopt);
  EXPECT_TRUE(known_pair);
}

// Regression 27024: two blue 2x2 end to end, read as a 2x4, pushed one half along. They came
// apart, but the far one slid on, 4.3 cm from where the push should have left it. The 2x2 left
// behind was probed in turn, and its push shoved it back against the other: a "2x4" again,
// 3.5 cm from the first push's end, which was kitted as one brick (3 blue in a kit of 2).
// Whether the partner is seen after the first push (it came apart) or not (hidden, or out of
// the look: that push is never judged), the 2x4 is not picked as one.
TEST(PushLog, APairWhosePiecesSlidApartAndWereShovedTogetherAgainIsNotPickedAsOne) {
  const std::vector<std::string> stock = {"1x2", "2x2", "1x4", "2x4"};
  for (const bool partner_seen : {true, false}) {
    PushLog log;
    double yaw = 0;
    bool known_pair = false;
    log.Add({0.485, 0.190}, {0.459, 0.190}, "2x4", "blue", true);
    DetectionResult after;
    after.bricks.push_back(Seen("blue", "2x2", 0.459, 0.190));
    if (partner_seen) after.bricks.push_back(Seen("blue", "2x2", 0.416, 0.188));
    log.Judge(after);
    EXPECT_EQ(log.pushes()[0].held, partner_seen ? 0 : -1);
    // Pushed once only, a 2x4 seen there would be probed again.
    EXPECT_EQ(log.PairProbe(Seen("blue", "2x4", 0.46, 0.19), stock, &yaw, &known_pair),
              std::optional<bool>(true));
    // The 2x2 left there may be two 1x2 side by side: probed; it moved whole, against the
    // other.
    ASSERT_EQ(log.PairProbe(after.bricks[0], stock, &yaw, &known_pair), std::optional<bool>(true));
    log.Add({0.459, 0.190}, {0.441, 0.188}, "2x2", "blue", true);
    DetectionResult together;
    together.bricks.push_back(Seen("blue", "2x4", 0.424, 0.187));
    log.Judge(together);
    EXPECT_EQ(log.PairProbe(together.bricks[0], stock, &yaw, &known_pair), std::nullopt);
    EXPECT_TRUE(known_pair) << (partner_seen ? "partner seen" : "partner not seen");
  }
}

TEST(PushLog, ASquareBlobIsProbedAlongOneAxisThenTheOther) {
  // Two 1x2 side by side look like a 2x2, either way round.
  const std::vector<std::string> stock = {"1x2", "2x2"};
  const Brick b = Seen("red", "2x2", 0.45, 0.05, 0.3);
  PushLog log;
  double yaw = 0;
  bool known_pair = false;
  ASSERT_EQ(log.PairProbe(b, stock, &yaw, &known_pair), std::optional<bool>(true));
  EXPECT_DOUBLE_EQ(yaw, 0.3);
  log.Add({0.45, 0.05}, {0.45, 0.05}, "2x2", "red", true);
  ASSERT_EQ(log.PairProbe(b, stock, &yaw, &known_pair), std::optional<bool>(true));
  EXPECT_DOUBLE_EQ(yaw, 0.3 + 0.5 * M_PI);
  log.Add({0.45, 0.05}, {0.45, 0.05}, "2x2", "red", true);
  EXPECT_EQ(log.PairProbe(b, stock, &yaw, &known_pair), std::nullopt);
}

}  // namespace
}  // namespace brickkit
