// brickkit calibrate end to end: the calibration scene's board rendered by MuJoCo (OSMesa) at
// twelve poses under a camera knocked off its nominal mounting, detected by OpenCV's aruco, and
// the camera estimated from it compared with the simulator's truth.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "brickkit/calibration.hpp"
#include "brickkit/errors.hpp"
#include "brickkit/kinematics.hpp"
#include "test_util.hpp"

namespace brickkit {
namespace {

using testing::RunBrickkit;
using testing::SourcePath;

const std::string kBoard = SourcePath("config/charuco_board.yaml");

const Chain& Panda() {
  static const Chain chain = Chain::FromUrdfFile(SourcePath("models/panda/panda.urdf"));
  return chain;
}

// Renders the calibration views of a seed into dir/views; the true camera into dir/truth.yaml.
void Render(const std::filesystem::path& dir, int seed) {
  const auto r = RunBrickkit(
      "render --scene " + SourcePath("scenes/calibration.yaml") + " --seed " +
      std::to_string(seed) + " --out " + (dir / "first.png").string() + " --camera-out " +
      (dir / "truth.yaml").string() + " --board-views " + (dir / "views").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(std::filesystem::exists(dir / "views" / "views.yaml"));
  ASSERT_TRUE(std::filesystem::exists(dir / "views" / "view_17.png"));
}

// The views of a seed, rendered once for all the tests of this file.
std::filesystem::path RenderViews(int seed) {
  static std::map<int, std::filesystem::path> rendered;
  if (!rendered.count(seed)) {
    const auto dir = testing::TempDir("calibrate_" + std::to_string(seed));
    Render(dir, seed);
    rendered[seed] = dir;
  }
  return rendered[seed];
}

struct Errors {
  double translation_mm, rotation_deg, fx, fy, cx, cy;
};

Errors Compare(const CameraModel& est, const CameraModel& truth) {
  return {1000 * TranslationError(est.X_BC, truth.X_BC),
          RotationErrorDeg(est.X_BC, truth.X_BC),
          est.fx - truth.fx,
          est.fy - truth.fy,
          est.cx - truth.cx,
          est.cy - truth.cy};
}

TEST(Calibrate, EighteenViewsGiveThePoseWithin2MmAndAFifthOfADegree) {
  for (int seed : {4, 5}) {
    const auto dir = RenderViews(seed);
    const std::string out = (dir / "camera.yaml").string();
    const auto r = RunBrickkit("calibrate --board " + kBoard + " --views " +
                               (dir / "views" / "views.yaml").string() + " --out " + out +
                               " --report " + (dir / "report.json").string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const CameraModel est = LoadCameraModel(out);
    const CameraModel truth = LoadCameraModel((dir / "truth.yaml").string());
    const Errors e = Compare(est, truth);
    std::printf(
        "calibrate seed %d: translation %.3f mm, rotation %.4f deg; fx %+.3f fy %+.3f cx %+.3f "
        "cy %+.3f px (truth fx %.3f cx %.1f cy %.1f)\n",
        seed, e.translation_mm, e.rotation_deg, e.fx, e.fy, e.cx, e.cy, truth.fx, truth.cx,
        truth.cy);
    EXPECT_LT(e.translation_mm, 2.0);
    EXPECT_LT(e.rotation_deg, 0.2);
    // Intrinsics: the focal lengths within 0.5 %, the principal point within half a pixel
    // (MuJoCo's is at the image centre, ((W - 1)/2, (H - 1)/2) in pixel-centre terms;
    // measured -0.02..+0.24 px).
    EXPECT_LT(std::abs(e.fx) / truth.fx, 0.005);
    EXPECT_LT(std::abs(e.fy) / truth.fy, 0.005);
    EXPECT_LT(std::abs(e.cx), 0.5);
    EXPECT_LT(std::abs(e.cy), 0.5);
    EXPECT_EQ(est.width, 640);
    EXPECT_EQ(est.height, 480);
    std::ifstream in(dir / "report.json");
    const nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_TRUE(j["intrinsics_estimated"].get<bool>());
    EXPECT_EQ(j["views"].size(), 18u);
    EXPECT_LT(j["rms_px"].get<double>(), 0.5);
    // Of 48 corners: most on the table and fixtures; the arm hides part of a held board.
    for (size_t i = 0; i < j["views"].size(); ++i)
      EXPECT_GE(j["views"][i]["corners"].get<int>(), i < 12 ? 40 : 12) << j["views"][i]["image"];
  }
}

TEST(Calibrate, FlatOrHeldViewsAloneGiveThePoseAndAWrongPoseIsRefused) {
  // The way of a real cell: intrinsics calibrated once (all the views), then the camera's
  // pose from the board lying flat, on the table and on a 15 cm block.
  const auto dir = RenderViews(4);
  const auto views = LoadCalibrationViews((dir / "views" / "views.yaml").string(),
                                          LoadBoardSpec(kBoard), &Panda());
  const CameraModel truth = LoadCameraModel((dir / "truth.yaml").string());
  CalibrationOptions options;
  options.intrinsics = Calibrate(LoadBoardSpec(kBoard), views).camera;
  const CalibrationResult r = Calibrate(LoadBoardSpec(kBoard), {views[0], views[1]}, options);
  EXPECT_FALSE(r.intrinsics_estimated);
  const Errors e = Compare(r.camera, truth);
  std::printf(
      "calibrate 2 flat views, calibrated intrinsics: translation %.3f mm, rotation %.4f deg\n",
      e.translation_mm, e.rotation_deg);
  EXPECT_LT(e.translation_mm, 2.0);
  EXPECT_LT(e.rotation_deg, 0.2);
  EXPECT_DOUBLE_EQ(r.camera.fx, options.intrinsics->fx);

  // Six views with the board on a bracket in the gripper: its poses from the joints through
  // the URDF's kinematics (the simulator posed the arm by the MJCF).
  ASSERT_EQ(views.size(), 18u);
  const std::vector<CalibrationView> held(views.begin() + 12, views.end());
  const CalibrationResult h = Calibrate(LoadBoardSpec(kBoard), held);
  const Errors eh = Compare(h.camera, truth);
  std::printf(
      "calibrate 6 held views: %d corners, rms %.3f px; translation %.3f mm, rotation %.4f deg; "
      "fx %+.3f fy %+.3f cx %+.3f cy %+.3f px\n",
      h.corners, h.rms_px, eh.translation_mm, eh.rotation_deg, eh.fx, eh.fy, eh.cx, eh.cy);
  EXPECT_LT(h.rms_px, 0.5);
  EXPECT_LT(eh.translation_mm, 2.0);
  EXPECT_LT(eh.rotation_deg, 0.2);

  // A views file with the third board 3 cm off where it really was: refused, nothing written.
  std::vector<ViewRecord> records;
  for (const CalibrationView& v : views) {
    ViewRecord record;
    record.image = std::filesystem::path(v.name).filename().string();
    record.X_BW = v.X_BW;
    records.push_back(record);
  }
  records[2].X_BW.translation().x() += 0.03;
  const std::string wrong = (dir / "views" / "wrong.yaml").string();
  SaveCalibrationViews(wrong, records);
  const std::string out = (dir / "wrong_camera.yaml").string();
  const auto w = RunBrickkit("calibrate --board " + kBoard + " --views " + wrong + " --out " + out);
  EXPECT_EQ(w.exit_code, 1) << w.output;
  EXPECT_NE(w.output.find("NOT written"), std::string::npos) << w.output;
  EXPECT_FALSE(std::filesystem::exists(out));
}

// Two images of the printed board (as the camera would see it face on, on a white sheet) and
// a views file for them, in dir/views: input for the checks that need no rendering.
cv::Mat PrintedSheet() {
  cv::Mat sheet(480, 640, CV_8UC1, cv::Scalar(255));
  DrawBoard(LoadBoardSpec(kBoard), 1000).copyTo(sheet(cv::Rect(100, 80, 405, 315)));
  cv::Mat bgr;
  cv::cvtColor(sheet, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

std::string PrintedViews(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir / "views");
  for (const char* name : {"view_00.png", "view_01.png"})
    cv::imwrite((dir / "views" / name).string(), PrintedSheet());
  const std::string views = (dir / "views" / "views.yaml").string();
  std::ofstream(views) << "views:\n  - image: view_00.png\n    face: {xyz: [0.45, 0, 0.004]}\n"
                       << "  - image: view_01.png\n    face: {xyz: [0.45, 0, 0.1], "
                       << "rpy_deg: [30, 0, 0]}\n";
  return views;
}

TEST(Calibrate, BadInputExitsTwoNamingItAndWritesNothing) {
  const auto dir = testing::TempDir("calibrate_bad");
  const std::string views = PrintedViews(dir);
  const std::string out = (dir / "bad_camera.yaml").string();
  auto write = [&](const std::string& name, const std::string& text) {
    const std::string path = (dir / "views" / name).string();
    std::ofstream(path) << text;
    return path;
  };
  const std::string flat = "\n    face: {xyz: [0.45, 0, 0.004]}\n";
  std::ofstream(dir / "views" / "blank.png").close();
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"--board /nonexistent.yaml --views " + views, "/nonexistent.yaml"},
      {"--board " + kBoard + " --views /nonexistent.yaml", "/nonexistent.yaml"},
      {"--board " + kBoard + " --views " +
           write("missing.yaml", "views:\n  - image: nope.png" + flat),
       "nope.png not found"},
      {"--board " + kBoard + " --views " + write("nopose.yaml", "views:\n  - image: view_00.png\n"),
       "X_BW, face or arm"},
      {"--board " + kBoard + " --views " +
           write("flat.yaml", "views:\n  - image: view_00.png" + flat + "  - image: view_01.png" +
                                  flat + "  - image: view_00.png" + flat),
       "one orientation"},
      {"--board " + kBoard + " --views " +
           write("unreadable.yaml", "views:\n  - image: blank.png" + flat),
       "not a readable image"},
      {"--board " + kBoard + " --views " + views + " --intrinsics /nonexistent.yaml",
       "/nonexistent.yaml"},
  };
  for (const Case& c : cases) {
    const auto r = RunBrickkit("calibrate " + c.args + " --out " + out);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.args;
  }
}

TEST(Calibrate, ABoardNotInTheImageIsNamed) {
  // The third image is of an empty table.
  const cv::Mat table(480, 640, CV_8UC3, cv::Scalar(235, 235, 235));
  std::vector<CalibrationView> bad(3);
  bad[0] = {"sheet_0.png", PrintedSheet(), PoseFromXyzRpy({0.45, 0, 0.004}, {0, 0, 0})};
  bad[1] = {"sheet_1.png", PrintedSheet(), PoseFromXyzRpy({0.45, 0, 0.1}, {30, 0, 0})};
  bad[2] = {"empty_table.png", table, PoseFromXyzRpy({0.45, 0, 0.004}, {0, 0, 0})};
  try {
    Calibrate(LoadBoardSpec(kBoard), bad);
    ADD_FAILURE() << "calibrated without a board in a view";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("empty_table.png: the board"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace brickkit
