// brickkit calibrate end to end: the calibration scene's board rendered by MuJoCo (OSMesa) at
// twelve poses under a camera knocked off its nominal mounting, detected by OpenCV's aruco, and
// the camera estimated from it compared with the simulator's truth.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include <opencv2/core.hpp>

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
    // Intrinsics: the focal lengths within 0.5 %, the principal point within 1.5 pixels
    // (MuJoCo's is at the image centre; see the report's remark on the half pixel).
    EXPECT_LT(std::abs(e.fx) / truth.fx, 0.005);
    EXPECT_LT(std::abs(e.fy) / truth.fy, 0.005);
    EXPECT_LT(std::abs(e.cx), 1.5);
    EXPECT_LT(std::abs(e.cy), 1.5);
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

TEST(Calibrate, FlatViewsWithCalibratedIntrinsicsGiveThePose) {
  // The way of a real cell: intrinsics calibrated once (all twelve views), then the camera's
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
}

TEST(Calibrate, TheBoardHeldByTheGripperAloneGivesTheCamera) {
  // Six views with the board on a bracket in the gripper: its poses from the joints through
  // the URDF's kinematics (the simulator posed the arm by the MJCF).
  const auto dir = RenderViews(4);
  const auto all = LoadCalibrationViews((dir / "views" / "views.yaml").string(),
                                        LoadBoardSpec(kBoard), &Panda());
  ASSERT_EQ(all.size(), 18u);
  const std::vector<CalibrationView> held(all.begin() + 12, all.end());
  const CalibrationResult r = Calibrate(LoadBoardSpec(kBoard), held);
  const CameraModel truth = LoadCameraModel((dir / "truth.yaml").string());
  const Errors e = Compare(r.camera, truth);
  std::printf(
      "calibrate 6 held views: %d corners, rms %.3f px; translation %.3f mm, rotation %.4f deg; "
      "fx %+.3f fy %+.3f cx %+.3f cy %+.3f px\n",
      r.corners, r.rms_px, e.translation_mm, e.rotation_deg, e.fx, e.fy, e.cx, e.cy);
  EXPECT_LT(r.rms_px, 0.5);
  EXPECT_LT(e.translation_mm, 2.0);
  EXPECT_LT(e.rotation_deg, 0.2);
}

TEST(Calibrate, BadInputExitsTwoNamingItAndWritesNothing) {
  const auto dir = RenderViews(5);
  const std::string views = (dir / "views" / "views.yaml").string();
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
  const auto dir = RenderViews(5);
  // The first image of the scene without the board's view: an empty table.
  cv::Mat table(480, 640, CV_8UC3, cv::Scalar(235, 235, 235));
  const auto views = LoadCalibrationViews((dir / "views" / "views.yaml").string(),
                                          LoadBoardSpec(kBoard), &Panda());
  std::vector<CalibrationView> bad = views;
  bad[2].image = table;
  bad[2].name = "empty_table.png";
  try {
    Calibrate(LoadBoardSpec(kBoard), bad);
    ADD_FAILURE() << "calibrated without a board in a view";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("empty_table.png: the board"), std::string::npos)
        << e.what();
  }
}

TEST(Calibrate, AWrongBoardPoseIsRefusedWithExitOne) {
  const auto dir = RenderViews(4);
  // The views file with the third board 3 cm off where it really was.
  const std::string views = (dir / "views" / "views.yaml").string();
  const auto loaded = LoadCalibrationViews(views, LoadBoardSpec(kBoard), &Panda());
  std::vector<ViewRecord> records;
  for (const CalibrationView& v : loaded) {
    ViewRecord record;
    record.image = std::filesystem::path(v.name).filename().string();
    record.X_BW = v.X_BW;
    records.push_back(record);
  }
  records[2].X_BW.translation().x() += 0.03;
  const std::string wrong = (dir / "views" / "wrong.yaml").string();
  SaveCalibrationViews(wrong, records);
  const std::string out = (dir / "wrong_camera.yaml").string();
  const auto r = RunBrickkit("calibrate --board " + kBoard + " --views " + wrong + " --out " + out);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("NOT written"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace brickkit
