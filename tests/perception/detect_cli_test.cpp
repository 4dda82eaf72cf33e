// `brickkit detect` as a program: JSON on stdout, exit 2 with a message naming the file on
// bad input, the annotated image whole or absent.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "brickkit/camera_model.hpp"

namespace brickkit {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int code = -1;
  std::string out, err;
};

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class DetectCliTest : public testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        fs::temp_directory_path() / ("brickkit_detect_cli_" + std::to_string(::getpid()) + "_" +
                                     testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    cv::Mat img(480, 640, CV_8UC3, cv::Scalar(225, 225, 225));
    cv::rectangle(img, {300, 200, 60, 30}, cv::Scalar(0, 0, 180), cv::FILLED);
    image_ = (dir_ / "table.png").string();
    cv::imwrite(image_, img);
  }
  void TearDown() override { fs::remove_all(dir_); }

  CliRun Detect(const std::string& args) {
    const fs::path out = dir_ / "stdout", err = dir_ / "stderr";
    const std::string cmd = std::string(BRICKKIT_BINARY) + " detect " + args + " >" + out.string() +
                            " 2>" + err.string();
    const int status = std::system(cmd.c_str());
    CliRun r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = Slurp(out), r.err = Slurp(err);
    return r;
  }
  // A camera file for an overhead camera 0.95 m above the table, w x h pixels.
  std::string WriteCamera(const std::string& name, int w, int h) {
    Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
    X_BC.translation() = Eigen::Vector3d(0.45, 0, 0.95);
    X_BC.linear() << 0, -1, 0, -1, 0, 0, 0, 0, -1;
    const std::string p = (dir_ / name).string();
    SaveCameraModel(CameraModel::FromFovy(w, h, 42, X_BC), p);
    return p;
  }
  std::string Write(const std::string& name, const std::string& text) {
    const std::string p = (dir_ / name).string();
    std::ofstream(p) << text;
    return p;
  }

  fs::path dir_;
  std::string image_;
};

TEST_F(DetectCliTest, PixelModeJson) {
  const CliRun r = Detect(image_);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["width"], 640);
  EXPECT_EQ(j["height"], 480);
  EXPECT_TRUE(j["elapsed_ms"].is_number());
  ASSERT_EQ(j["detections"].size(), 1u);
  const auto& d = j["detections"][0];
  EXPECT_EQ(d["colour"], "red");
  EXPECT_NEAR(d["u"].get<double>(), 329.5, 0.6);
  EXPECT_NEAR(d["v"].get<double>(), 214.5, 0.6);
  EXPECT_NEAR(d["length_px"].get<double>(), 60, 1.5);
  EXPECT_NEAR(d["width_px"].get<double>(), 30, 1.5);
  for (const char* k : {"angle_deg", "score"}) EXPECT_TRUE(d.contains(k)) << k;
  for (const char* k : {"x", "y", "yaw", "length", "width"}) EXPECT_FALSE(d.contains(k)) << k;
}

TEST_F(DetectCliTest, HelpAndBadArguments) {
  EXPECT_EQ(Detect("--help").code, 0);
  EXPECT_EQ(Detect("").code, 2);
  EXPECT_EQ(Detect(image_ + " --no-such-flag").code, 2);
}

TEST_F(DetectCliTest, UnreadableAndUndecodableImages) {
  CliRun r = Detect((dir_ / "missing.png").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("missing.png"), std::string::npos) << r.err;
  const std::string garbage = Write("garbage.png", "this is not a PNG");
  r = Detect(garbage);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("garbage.png"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("decode"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST_F(DetectCliTest, CameraFileProblems) {
  const std::string small = WriteCamera("small.yaml", 320, 240);
  CliRun r = Detect(image_ + " --camera " + small);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("320x240"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("small.yaml"), std::string::npos) << r.err;

  const std::string bad = Write("bad_camera.yaml", "width: 640\nheight: [\n");
  r = Detect(image_ + " --camera " + bad);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bad_camera.yaml"), std::string::npos) << r.err;

  // With the camera, the image's 91 x 46 mm block is larger than any brick, and its top shows
  // no stud: no bricks. A 2x4's top there (32 x 16 mm, 21 x 10 px) is one.
  const std::string good = WriteCamera("camera.yaml", 640, 480);
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(225, 225, 225));
  cv::rectangle(img, {300, 200, 21, 10}, cv::Scalar(0, 0, 180), cv::FILLED);
  const std::string brick = (dir_ / "brick.png").string();
  cv::imwrite(brick, img);
  r = Detect(brick + " --camera " + good);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["detections"].size(), 1u);
  for (const char* k : {"x", "y", "yaw", "length", "width"}) {
    EXPECT_TRUE(j["detections"][0].contains(k)) << k;
  }
}

TEST_F(DetectCliTest, DepthFileProblems) {
  const std::string camera = WriteCamera("camera.yaml", 640, 480);
  const std::string depth = (dir_ / "depth.tiff").string();
  cv::imwrite(depth, cv::Mat(480, 640, CV_32F, cv::Scalar(0.95f)));

  CliRun r = Detect(image_ + " --depth " + depth);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("needs --camera"), std::string::npos) << r.err;
  r = Detect(image_ + " --camera " + camera + " --depth " + (dir_ / "none.tiff").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("none.tiff"), std::string::npos) << r.err;
  const std::string small = (dir_ / "small.tiff").string();
  cv::imwrite(small, cv::Mat(240, 320, CV_32F, cv::Scalar(0.95f)));
  r = Detect(image_ + " --camera " + camera + " --depth " + small);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("small.tiff: depth is 320x240"), std::string::npos) << r.err;
  const std::string colour = (dir_ / "colour.png").string();
  cv::imwrite(colour, cv::Mat(480, 640, CV_8UC3, cv::Scalar(1, 2, 3)));
  r = Detect(image_ + " --camera " + camera + " --depth " + colour);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("one channel"), std::string::npos) << r.err;

  // A table 0.95 m below the camera everywhere: depth says nothing stands on it, so the
  // drawn brick is a patch of colour on the table (a tinted shadow, say), rejected so.
  r = Detect(image_ + " --camera " + camera + " --depth " + depth);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json flat = nlohmann::json::parse(r.out);
  EXPECT_EQ(flat["detections"].size(), 0u);
  ASSERT_EQ(flat["rejected"].size(), 1u);
  EXPECT_EQ(flat["rejected"][0]["reason"].get<std::string>().rfind("flat on the table", 0), 0u);
}

TEST_F(DetectCliTest, ConfigFileProblems) {
  CliRun r = Detect(image_ + " --config " + Write("c1.yaml", "colours: [\n"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("c1.yaml"), std::string::npos) << r.err;
  r = Detect(image_ + " --config " +
             Write("c2.yaml", "colours:\n  - name: red\n    rgb: [1, 0]\n"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("c2.yaml:3"), std::string::npos) << r.err;
  r = Detect(image_ + " --config " + Write("c3.yaml", "min_fil: 0.5\n"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("min_fil"), std::string::npos) << r.err;
  // A valid config with only green: the red rectangle is not reported.
  r = Detect(image_ + " --config " +
             Write("c4.yaml", "colours:\n  - name: green\n    rgb: [0, 0.52, 0.17]\n"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["detections"].size(), 0u);
}

TEST_F(DetectCliTest, AnnotatedImageWholeOrAbsent) {
  const fs::path out = dir_ / "annotated.png";
  CliRun r = Detect(image_ + " --annotate " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const cv::Mat a = cv::imread(out.string());
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a.size(), cv::Size(640, 480));
  // A folder that does not exist: exit 2, nothing left behind.
  const fs::path nowhere = dir_ / "no_such_dir" / "a.png";
  r = Detect(image_ + " --annotate " + nowhere.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(fs::exists(nowhere));
  // A bad image never produces an annotated file.
  const fs::path out2 = dir_ / "annotated2.png";
  r = Detect(Write("g.png", "nope") + " --annotate " + out2.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(fs::exists(out2));
}

}  // namespace
}  // namespace brickkit
