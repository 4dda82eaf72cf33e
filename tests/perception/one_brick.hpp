// One brick of demo1 (seed 1), resized, moved and settled, then rendered (MuJoCo, OSMesa) with
// depth and detected: for tests of how perception reads a single brick's pose.
#pragma once

#include <optional>
#include <string>

#include "brickkit/brick_family.hpp"
#include "brickkit/offscreen_renderer.hpp"
#include "brickkit/perception.hpp"
#include "brickkit/scene.hpp"
#include "brickkit/sim_world.hpp"
#include "test_util.hpp"

namespace brickkit::testing {

struct OneBrick {
  Eigen::Isometry3d pose;     // as it settled
  std::optional<Brick> seen;  // the detection of its colour within 1 cm of it, if any
};

// The brick of `size` dropped at demo1's first brick's place, its centre at height z, turned by
// yaw about the vertical and by roll about its length (pi / 2: on its side).
inline OneBrick DetectOneBrick(const std::string& size, double z, double yaw, double roll) {
  const SceneSpec spec = LoadSceneSpec(SourcePath("scenes/demo1_simple.yaml"));
  World w = GenerateWorld(spec, 1);
  w.bricks.at(0).size = BrickSizeByName(size);
  const std::string colour = w.bricks[0].colour;
  SimWorld sim(w);
  const Eigen::Vector3d at = w.bricks[0].position;
  sim.MoveBrick(0, {at.x(), at.y(), z}, yaw, roll);
  sim.Settle();
  OneBrick out;
  out.pose = sim.brick(0).pose;
  OffscreenRenderer renderer(sim.model(), sim.camera().width, sim.camera().height);
  cv::Mat bgr, depth;
  renderer.Render(sim.model(), sim.data(), sim.camera_id(), &bgr, &depth);
  const CameraModel camera = sim.camera();
  Perception perception;
  for (const Brick& b : perception.Detect(bgr, &camera, depth).bricks) {
    if (b.colour == colour && b.has_pose &&
        (b.centre_B - out.pose.translation()).head<2>().norm() < 0.01)
      out.seen = b;
  }
  return out;
}

}  // namespace brickkit::testing
