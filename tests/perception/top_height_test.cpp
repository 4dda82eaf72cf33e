// A flat brick's top in depth is its studs' tops, whichever way it is turned: the grasp height
// is set from it. Rendered (MuJoCo, OSMesa), one brick of demo1 turned through a quarter turn.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "brickkit/brick_family.hpp"
#include "brickkit/offscreen_renderer.hpp"
#include "brickkit/perception.hpp"
#include "brickkit/scene.hpp"
#include "brickkit/sim_world.hpp"
#include "test_util.hpp"

namespace brickkit {
namespace {

using testing::SourcePath;

// Demo2 seed 26: a 2x3 turned 26 deg by its probing push read 9.6 mm tall (its body's top,
// studs not counted) where it had read 11.3 mm before; grasped 1.7 mm lower than other
// bricks, it was missed and thrown off the table.
TEST(TopHeight, AFlatBricksTopIsItsStudsAtEveryYaw) {
  const SceneSpec spec = LoadSceneSpec(SourcePath("scenes/demo1_simple.yaml"));
  const double studs_top = 0.0096 + 0.0017;
  int checked = 0;
  for (const char* size : {"2x2", "2x3", "2x4", "1x4"}) {
    for (int step = 0; step < 9; ++step) {
      const double yaw = step * M_PI / 18.0;  // 0 to 80 deg, 10 deg apart
      World w = GenerateWorld(spec, 1);
      ASSERT_FALSE(w.bricks.empty());
      w.bricks[0].size = BrickSizeByName(size);
      const std::string colour = w.bricks[0].colour;
      SimWorld sim(w);
      const Eigen::Vector3d at = w.bricks[0].position;
      sim.MoveBrick(0, {at.x(), at.y(), 0.5 * w.bricks[0].size.height + 0.001}, yaw, 0.0);
      sim.Settle();
      const Eigen::Vector3d centre = sim.brick(0).pose.translation();
      OffscreenRenderer renderer(sim.model(), sim.camera().width, sim.camera().height);
      cv::Mat bgr, depth;
      renderer.Render(sim.model(), sim.data(), sim.camera_id(), &bgr, &depth);
      const CameraModel camera = sim.camera();
      Perception perception;
      const DetectionResult r = perception.Detect(bgr, &camera, depth);
      const Brick* seen = nullptr;
      for (const Brick& b : r.bricks) {
        if (b.colour == colour && b.has_pose && (b.centre_B - centre).head<2>().norm() < 0.01)
          seen = &b;
      }
      ASSERT_NE(seen, nullptr) << size << " yaw " << yaw;
      EXPECT_EQ(seen->size, size) << "yaw " << yaw;
      EXPECT_NEAR(seen->centre_B.z(), studs_top, 0.0004) << size << " yaw " << yaw;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 36);
}

}  // namespace
}  // namespace brickkit
