// A narrow brick lying on its side, rendered: the overhead camera sees its side face (the
// brick's height wide) with its top at the brick's width above the table. Perception reads
// it as that brick on its side, graspable, whichever way it lies.
#include <gtest/gtest.h>

#include <cmath>

#include "brickkit/brick_family.hpp"
#include "one_brick.hpp"

namespace brickkit {
namespace {

TEST(BrickOnItsSide, ANarrowBrickOnItsSideIsReadOnItsSideAndGraspable) {
  for (const char* size : {"1x2", "1x4"}) {
    const BrickSize& s = BrickSizeByName(size);
    for (const double yaw : {0.3, 1.9}) {
      // Beside where it spawned: clear of the other bricks at demo1's spacing.
      const testing::OneBrick b =
          testing::DetectOneBrick(size, 0.5 * s.width + 0.002, yaw, 0.5 * M_PI);
      // Settled on its side: its own z axis (up when flat) lies in the table's plane.
      ASSERT_LT(std::abs(b.pose.linear().col(2).z()), 0.1) << size << " yaw " << yaw;
      ASSERT_TRUE(b.seen) << size << " yaw " << yaw;
      EXPECT_EQ(b.seen->size, size) << "yaw " << yaw;
      EXPECT_EQ(b.seen->note, "on its side") << size << " yaw " << yaw;
      EXPECT_TRUE(b.seen->graspable) << size << " yaw " << yaw;
      // Its top is the brick's width above the table, its seen width the brick's height.
      EXPECT_NEAR(b.seen->centre_B.z(), s.width, 0.002) << size << " yaw " << yaw;
      EXPECT_NEAR(b.seen->width, s.height, 0.002) << size << " yaw " << yaw;
    }
  }
}

}  // namespace
}  // namespace brickkit
