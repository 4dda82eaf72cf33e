// A narrow brick lying on its side, rendered: the overhead camera sees its side face (the
// brick's height wide) with its top at the brick's width above the table. Perception reads
// it as that brick on its side, graspable, whichever way it lies.
#include <gtest/gtest.h>

#include <cmath>

#include "brickkit/brick_family.hpp"
#include "brickkit/offscreen_renderer.hpp"
#include "brickkit/perception.hpp"
#include "brickkit/scene.hpp"
#include "brickkit/sim_world.hpp"
#include "test_util.hpp"

namespace brickkit {
namespace {

using testing::SourcePath;

TEST(BrickOnItsSide, ANarrowBrickOnItsSideIsReadOnItsSideAndGraspable) {
  const SceneSpec spec = LoadSceneSpec(SourcePath("scenes/demo1_simple.yaml"));
  for (const char* size : {"1x2", "1x4"}) {
    for (const double yaw : {0.3, 1.9}) {
      World w = GenerateWorld(spec, 1);
      ASSERT_FALSE(w.bricks.empty());
      w.bricks[0].size = BrickSizeByName(size);
      const std::string colour = w.bricks[0].colour;
      SimWorld sim(w);
      // Beside where it spawned: clear of the other bricks at demo1's spacing.
      const Eigen::Vector3d at = w.bricks[0].position;
      sim.MoveBrick(0, {at.x(), at.y(), 0.5 * w.bricks[0].size.width + 0.002}, yaw, 0.5 * M_PI);
      sim.Settle();
      const Eigen::Isometry3d pose = sim.brick(0).pose;
      // Settled on its side: its own z axis (up when flat) lies in the table's plane.
      ASSERT_LT(std::abs(pose.linear().col(2).z()), 0.1) << size << " yaw " << yaw;

      OffscreenRenderer renderer(sim.model(), sim.camera().width, sim.camera().height);
      cv::Mat bgr, depth;
      renderer.Render(sim.model(), sim.data(), sim.camera_id(), &bgr, &depth);
      const CameraModel camera = sim.camera();
      Perception perception;
      const DetectionResult r = perception.Detect(bgr, &camera, depth);
      const Brick* seen = nullptr;
      for (const Brick& b : r.bricks) {
        if (b.colour == colour && b.has_pose &&
            (b.centre_B - pose.translation()).head<2>().norm() < 0.01)
          seen = &b;
      }
      ASSERT_NE(seen, nullptr) << size << " yaw " << yaw;
      EXPECT_EQ(seen->size, size) << "yaw " << yaw;
      EXPECT_EQ(seen->note, "on its side") << size << " yaw " << yaw;
      EXPECT_TRUE(seen->graspable) << size << " yaw " << yaw;
      // Its top is the brick's width above the table, its seen width the brick's height.
      const BrickSize& s = BrickSizeByName(size);
      EXPECT_NEAR(seen->centre_B.z(), s.width, 0.002) << size << " yaw " << yaw;
      EXPECT_NEAR(seen->width, s.height, 0.002) << size << " yaw " << yaw;
    }
  }
}

}  // namespace
}  // namespace brickkit
