// The calibration board in a scene: the scene file's calibration section and the board in the
// compiled MuJoCo model.
#include <gtest/gtest.h>

#include <fstream>

#include "brickkit/calibration.hpp"
#include "brickkit/errors.hpp"
#include "brickkit/scene.hpp"
#include "brickkit/sim_world.hpp"
#include "test_util.hpp"

namespace brickkit {
namespace {

using testing::SourcePath;

TEST(SceneBoard, TheCalibrationSceneCompilesWithoutWarningsAndMovesItsBoard) {
  const SceneSpec spec = LoadSceneSpec(SourcePath("scenes/calibration.yaml"));
  ASSERT_EQ(spec.calibration.poses.size(), 12u);
  SimWorld sim(GenerateWorld(spec, 1));
  EXPECT_TRUE(sim.compile_warnings().empty()) << sim.compile_warnings()[0];
  const int body = mj_name2id(sim.model(), mjOBJ_BODY, "calibration_board");
  ASSERT_GE(body, 0);
  const Eigen::Isometry3d X_BF = spec.calibration.poses[3];
  sim.SetBoardPose(X_BF);
  const Eigen::Vector3d p = Eigen::Map<const Eigen::Vector3d>(sim.data()->xpos + 3 * body);
  EXPECT_LT((p - X_BF.translation()).norm(), 1e-9);
  Eigen::Matrix3d R;
  for (int i = 0; i < 9; ++i) R(i / 3, i % 3) = sim.data()->xmat[9 * body + i];
  EXPECT_LT((R - X_BF.linear()).norm(), 1e-9);
}

TEST(SceneBoard, AWorldWithoutABoardRefusesToMoveOne) {
  SimWorld sim(GenerateWorld(LoadSceneSpec(SourcePath("scenes/demo1_simple.yaml")), 1));
  EXPECT_THROW(sim.SetBoardPose(Eigen::Isometry3d::Identity()), BackendError);
}

TEST(SceneBoard, BadCalibrationSectionsAreNamed) {
  const auto dir = testing::TempDir("scene_board");
  struct Case {
    std::string section, message;
  };
  const Case cases[] = {
      {"calibration:\n  poses: [{xyz: [0.45, 0, 0.004]}]\n", "board"},
      {"calibration:\n  board: /nonexistent.yaml\n  poses: [{xyz: [0.45, 0, 0.004]}]\n",
       "/nonexistent.yaml"},
      {"calibration:\n  board: config/charuco_board.yaml\n  poses: []\n", "at least one pose"},
      {"calibration:\n  board: config/charuco_board.yaml\n  poses: [{xyz: [0.45, 0]}]\n", "xyz"},
      {"calibration:\n  board: config/charuco_board.yaml\n  poses: [{xyz: [0.45, 0, 0], "
       "rpy: [0, 0, 0]}]\n",
       "rpy"},
  };
  for (const Case& c : cases) {
    const std::string path = (dir / "scene.yaml").string();
    std::ofstream(path) << "name: bad\n" << c.section;
    try {
      LoadSceneSpec(path);
      ADD_FAILURE() << "accepted:\n" << c.section;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace brickkit
