// A flat brick's top in depth is its studs' tops, whichever way it is turned: the grasp height
// is set from it. Rendered (MuJoCo, OSMesa), one brick of demo1 turned through a quarter turn.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "brickkit/brick_family.hpp"
#include "one_brick.hpp"

namespace brickkit {
namespace {

// Demo2 seed 26: a 2x3 turned 26 deg by its probing push read 9.6 mm tall (its body's top,
// studs not counted) where it had read 11.3 mm before; grasped 1.7 mm lower than other
// bricks, it was missed and thrown off the table.
TEST(TopHeight, AFlatBricksTopIsItsStudsAtEveryYaw) {
  const double studs_top = 0.0096 + 0.0017;
  int checked = 0;
  for (const char* size : {"2x2", "2x3", "2x4", "1x4"}) {
    for (int step = 0; step < 9; ++step) {
      const double yaw = step * M_PI / 18.0;  // 0 to 80 deg, 10 deg apart
      const double z = 0.5 * BrickSizeByName(size).height + 0.001;
      const testing::OneBrick b = testing::DetectOneBrick(size, z, yaw, 0.0);
      ASSERT_TRUE(b.seen) << size << " yaw " << yaw;
      EXPECT_EQ(b.seen->size, size) << "yaw " << yaw;
      EXPECT_NEAR(b.seen->centre_B.z(), studs_top, 0.0004) << size << " yaw " << yaw;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 36);
}

}  // namespace
}  // namespace brickkit
