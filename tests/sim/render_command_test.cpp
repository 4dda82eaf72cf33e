// brickkit render, through the real binary: outputs, exit codes, whole-or-absent files, and
// the errors a person gets for a bad scene file.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <regex>

#include "brickkit/camera_model.hpp"
#include "test_util.hpp"

namespace brickkit {
namespace {

using testing::RunBrickkit;
using testing::SourcePath;
using testing::TempDir;

std::string ReadAll(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(RenderCommand, WritesImageDepthTruthAndCamera) {
  const auto dir = TempDir("render_outputs");
  const auto r =
      RunBrickkit("render --scene " + SourcePath("scenes/demo2_shapes.yaml") + " --seed 3 --out " +
                  (dir / "a.png").string() + " --depth " + (dir / "d.png").string() + " --truth " +
                  (dir / "t.json").string() + " --camera-out " + (dir / "cam.yaml").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const cv::Mat image = cv::imread((dir / "a.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(image.cols, 640);
  EXPECT_EQ(image.rows, 480);
  const cv::Mat depth = cv::imread((dir / "d.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(depth.type(), CV_16UC1);
  // The table under the camera is about 0.95 m away: 9500 tenths of a millimetre.
  EXPECT_NEAR(depth.at<uint16_t>(240, 320), 9500, 60);

  const nlohmann::json truth = nlohmann::json::parse(ReadAll(dir / "t.json"));
  for (const char* k : {"width", "height", "fx", "fy", "cx", "cy", "X_BC"})
    EXPECT_TRUE(truth["camera"].contains(k)) << k;
  EXPECT_EQ(truth["camera"]["X_BC"].size(), 16u);
  ASSERT_GE(truth["bricks"].size(), 6u);
  for (const auto& b : truth["bricks"])
    for (const char* k : {"id", "colour", "size", "x", "y", "z", "yaw", "u", "v", "visible"})
      EXPECT_TRUE(b.contains(k)) << k;

  // The camera file is the truth's camera, readable by the loader detect --camera uses.
  const CameraModel cam = LoadCameraModel((dir / "cam.yaml").string());
  EXPECT_DOUBLE_EQ(cam.fx, truth["camera"]["fx"].get<double>());
  for (int i = 0; i < 16; ++i)
    EXPECT_NEAR(cam.X_BC.matrix()(i / 4, i % 4), truth["camera"]["X_BC"][i].get<double>(), 1e-12);
}

TEST(RenderCommand, SameSeedGivesTheSameBytesAcrossRuns) {
  const auto dir = TempDir("render_bytes");
  auto run = [&](const std::string& out, int seed) {
    return RunBrickkit("render --scene " + SourcePath("scenes/lighting.yaml") + " --seed " +
                       std::to_string(seed) + " --out " + (dir / out).string());
  };
  ASSERT_EQ(run("a.png", 8).exit_code, 0);
  ASSERT_EQ(run("b.png", 8).exit_code, 0);
  ASSERT_EQ(run("c.png", 9).exit_code, 0);
  EXPECT_EQ(ReadAll(dir / "a.png"), ReadAll(dir / "b.png"));
  EXPECT_NE(ReadAll(dir / "a.png"), ReadAll(dir / "c.png"));
}

// Writes a scene file with one line replaced and expects exit 2 with "file:line" in the message.
void ExpectSceneError(const std::string& name, const std::string& find, const std::string& replace,
                      int line, const std::string& message) {
  const auto dir = TempDir("scene_" + name);
  std::string text = ReadAll(SourcePath("scenes/demo1_simple.yaml"));
  const size_t at = text.find(find);
  ASSERT_NE(at, std::string::npos) << find;
  text.replace(at, find.size(), replace);
  const std::string file = (dir / "bad.yaml").string();
  std::ofstream(file) << text;
  const auto r = RunBrickkit("render --scene " + file + " --out " + (dir / "x.png").string() +
                             " --truth " + (dir / "x.json").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(file + ":" + std::to_string(line)), std::string::npos)
      << "expected " << file << ":" << line << " in: " << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex(message))) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.png"));
  EXPECT_FALSE(std::filesystem::exists(dir / "x.json"));
}

TEST(RenderCommand, BadSceneFilesNameTheFileAndLine) {
  ExpectSceneError("syntax", "  fovy_deg: 42", "  fovy_deg: [42", 15, "syntax");
  ExpectSceneError("unknown", "  fovy_deg: 42", "  fov_deg: 42", 14,
                   "unknown field 'camera.fov_deg'");
  ExpectSceneError("outside", "region: {x: [0.32, 0.62]", "region: {x: [0.32, 1.4]", 27,
                   "outside the table");
  ExpectSceneError("count", "count: [2, 4], sizes: [2x4]}\n    - {colour: blue",
                   "count: [2, 400], sizes: [2x4]}\n    - {colour: blue", 27, "impossible");
  ExpectSceneError("negative", "count: [2, 4], sizes: [2x4]}\n    - {colour: blue",
                   "count: [-2, 4], sizes: [2x4]}\n    - {colour: blue", 30, "whole numbers");
  ExpectSceneError("colour", "colour: blue, count", "colour: teal, count", 31,
                   "unknown colour 'teal'");
  ExpectSceneError("samples", "  width: 640", "  supersample: 0\n  width: 640", 15,
                   "supersample.*1..8");
  ExpectSceneError("samples_large", "  width: 640", "  supersample: 8\n  width: 1600", 15,
                   "supersample.*8192");
}

TEST(RenderCommand, BadArgumentsExitTwo) {
  const auto dir = TempDir("render_args");
  EXPECT_EQ(RunBrickkit("render --out " + (dir / "a.png").string()).exit_code, 2);
  EXPECT_EQ(
      RunBrickkit("render --scene /nonexistent.yaml --out " + (dir / "a.png").string()).exit_code,
      2);
  const auto r = RunBrickkit("render --scene " + SourcePath("scenes/demo1_simple.yaml") +
                             " --seed -4 --out " + (dir / "a.png").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--seed"), std::string::npos) << r.output;
  const auto m = RunBrickkit("render --scene " + SourcePath("scenes/demo1_simple.yaml") +
                             " --out /nonexistent/dir/a.png");
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_NE(m.output.find("/nonexistent/dir"), std::string::npos) << m.output;
  EXPECT_EQ(RunBrickkit("frobnicate").exit_code, 2);
}

}  // namespace
}  // namespace brickkit
