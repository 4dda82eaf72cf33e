// Room for the fingers, read from a real rendered depth image of the MuJoCo cell: the table
// under the pads of a lone brick's grasp, and a brick's top where a pad is put over a brick.
#include "control/grasp_clearance.hpp"

#include <gtest/gtest.h>

#include "backend/backend_test_util.hpp"
#include "brickkit/truth.hpp"

namespace brickkit {
namespace {

// demo1 with `n` red 2x4 bricks and the arm folded out of the camera's view.
std::unique_ptr<SimCell> RestCell(int n, uint64_t seed) {
  SceneSpec spec = LoadSceneSpec(testing::SourcePath("scenes/demo1_simple.yaml"));
  spec.bricks = {{"red", {static_cast<double>(n), static_cast<double>(n)}, {"2x4"}, 0}};
  return std::make_unique<SimCell>(GenerateWorld(spec, seed), testing::PandaChain());
}

TEST(GraspClearance, SeesTheTableBesideALoneBrickAndABrickUnderAPad) {
  constexpr double kStud = 0.0017;  // m, the studs stand on the top face
  auto cell = RestCell(3, 11);
  const Frame frame = cell->camera().Capture();
  ASSERT_FALSE(frame.depth.empty());
  int checked = 0;
  for (const BrickTruth& t : BrickTruths(cell->world())) {
    if (!t.visible) continue;
    const Eigen::Vector2d xy = t.centre.head<2>();
    const double width = t.dims.y();
    // The grasp the controller makes: nothing under the pads but the table (z = 0).
    const auto beside = HighestUnderPads(frame, xy, t.yaw, width + 0.024);
    ASSERT_TRUE(beside);
    EXPECT_NEAR(*beside, 0.0, 0.001) << "brick " << t.id;
    // Fingers opened narrower than the brick come down on its top face.
    const auto on_top = HighestUnderPads(frame, xy, t.yaw, width - 0.008);
    ASSERT_TRUE(on_top);
    EXPECT_NEAR(*on_top, t.dims.z() + kStud, 0.001) << "brick " << t.id;
    // A quarter turn puts the pads over the brick's ends (a 2x4 is 31.8 mm long).
    const auto ends = HighestUnderPads(frame, xy, t.yaw + M_PI / 2, width + 0.010);
    ASSERT_TRUE(ends);
    EXPECT_NEAR(*ends, t.dims.z() + kStud, 0.001) << "brick " << t.id;
    ++checked;
  }
  EXPECT_GE(checked, 2);
}

TEST(GraspClearance, AFrameWithoutDepthSaysNothing) {
  auto cell = RestCell(1, 12);
  Frame frame = cell->camera().Capture();
  frame.depth = cv::Mat();
  EXPECT_FALSE(HighestUnderPads(frame, Eigen::Vector2d(0.45, 0.0), 0.0, 0.04));
}

}  // namespace
}  // namespace brickkit
