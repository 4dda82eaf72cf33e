// The core value types: the camera model, the camera file, YAML reading, atomic files, Rng.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "brickkit/brick_family.hpp"
#include "brickkit/camera_model.hpp"
#include "brickkit/errors.hpp"
#include "brickkit/rng.hpp"
#include "core/atomic_file.hpp"
#include "core/yaml_reader.hpp"
#include "test_util.hpp"

namespace brickkit {
namespace {

CameraModel Overhead() {
  return CameraModel::FromFovy(
      640, 480, 42, OpticalLookAt({0.45, 0, 0.95}, {0.45, 0, 0}, Eigen::Vector3d::UnitX()));
}

TEST(CameraModel, IntrinsicsFromFovyAndTheOpticalConvention) {
  const CameraModel c = Overhead();
  EXPECT_NEAR(c.fy, 240 / std::tan(21 * M_PI / 180), 1e-9);
  EXPECT_DOUBLE_EQ(c.fx, c.fy);
  EXPECT_DOUBLE_EQ(c.cx, 319.5);  // pixel-centre convention: (W - 1) / 2
  EXPECT_DOUBLE_EQ(c.cy, 239.5);
  // Straight below the camera is the principal point; +x of B (away from the robot) is up in
  // the image, so a point further out has a smaller v.
  const auto centre = c.Project({0.45, 0, 0});
  ASSERT_TRUE(centre);
  EXPECT_NEAR(centre->x(), 319.5, 1e-9);
  EXPECT_NEAR(centre->y(), 239.5, 1e-9);
  EXPECT_LT(c.Project({0.55, 0, 0})->y(), 239.5);
  EXPECT_FALSE(c.Project({0.45, 0, 1.5}));  // behind the camera
}

TEST(CameraModel, BackProjectionInvertsProjection) {
  const CameraModel c = Overhead();
  Rng rng(3);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(rng.Uniform(0.2, 0.7), rng.Uniform(-0.3, 0.3), rng.Uniform(0, 0.05));
    const Eigen::Vector2d px = *c.Project(p);
    const Eigen::Vector3d back = *c.BackProjectToPlane(px.x(), px.y(), p.z());
    EXPECT_LT((back - p).norm(), 1e-9);
    // The same point from its pixel and its depth (z in the camera frame).
    const double depth = (c.X_BC.inverse() * p).z();
    EXPECT_LT((c.PointAtDepth_B(px.x(), px.y(), depth) - p).norm(), 1e-9);
  }
}

TEST(CameraFile, RoundTripsAndNamesBadFields) {
  const auto dir = testing::TempDir("camera_file");
  const std::string path = (dir / "cam.yaml").string();
  const CameraModel c = Overhead();
  SaveCameraModel(c, path);
  const CameraModel back = LoadCameraModel(path);
  EXPECT_DOUBLE_EQ(back.fx, c.fx);
  EXPECT_TRUE(back.X_BC.isApprox(c.X_BC, 1e-15));
  std::ofstream(dir / "bad.yaml") << "width: 640\nheight: 480\nfx: abc\nfy: 1\ncx: 1\ncy: 1\n";
  try {
    LoadCameraModel((dir / "bad.yaml").string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:3: field 'fx'"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "skew.yaml") << "width: 640\nheight: 480\nfx: 1\nfy: 1\ncx: 1\ncy: 1\n"
                                   << "X_BC: [1, 1, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n";
  EXPECT_THROW(LoadCameraModel((dir / "skew.yaml").string()), InputError);
}

TEST(YamlField, UnknownFieldsAndTypesAreErrorsWithLines) {
  const auto dir = testing::TempDir("yaml");
  std::ofstream(dir / "a.yaml") << "a: 1\nb:\n  c: two\n  dd: 3\n";
  const YamlField root = YamlField::LoadFile((dir / "a.yaml").string());
  EXPECT_EQ(root["a"].AsInt(), 1);
  try {
    root["b"]["c"].AsDouble();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("a.yaml:3: field 'b.c'"), std::string::npos) << e.what();
  }
  try {
    root["b"].ExpectMap({"c", "d"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("a.yaml:4: unknown field 'b.dd'"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(root["b"]["c"].AsRange(), InputError);
}

TEST(AtomicFile, WholeOrAbsent) {
  const auto dir = testing::TempDir("atomic");
  const std::string path = (dir / "out.txt").string();
  WriteFileAtomically(path, "hello");
  std::ifstream in(path);
  std::string text;
  in >> text;
  EXPECT_EQ(text, "hello");
  {
    PendingFile pending((dir / "never.txt").string());
    std::ofstream(pending.temp_path()) << "half";
  }  // not committed: nothing is left behind
  EXPECT_FALSE(std::filesystem::exists(dir / "never.txt"));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1);
  EXPECT_THROW(WriteFileAtomically("/nonexistent/dir/x.txt", "x"), InputError);
}

TEST(Rng, SeededAndUniform) {
  Rng a(7), b(7), c(8);
  for (int i = 0; i < 100; ++i) {
    const double x = a.Unit();
    EXPECT_EQ(x, b.Unit());
    EXPECT_GE(x, 0);
    EXPECT_LT(x, 1);
  }
  EXPECT_NE(a.Unit(), c.Unit());
  int counts[3] = {0, 0, 0};
  for (int i = 0; i < 30000; ++i) ++counts[a.UniformInt(0, 2)];
  for (int n : counts) EXPECT_NEAR(n, 10000, 400);
}

TEST(BrickFamily, LegoGeometry) {
  const BrickSize& b = BrickSizeByName("2x4");
  EXPECT_NEAR(b.length, 0.0318, 1e-12);
  EXPECT_NEAR(b.width, 0.0158, 1e-12);
  EXPECT_NEAR(b.mass, 0.0023, 1e-12);
  EXPECT_EQ(BrickFamily().size(), 6u);
  EXPECT_THROW(BrickSizeByName("3x3"), InputError);
}

}  // namespace
}  // namespace brickkit
