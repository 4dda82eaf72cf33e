// brickkit calibrate --board BOARD.yaml --views VIEWS.yaml --out CAMERA.yaml
//                    [--intrinsics CAMERA.yaml] [--max-rms PX] [--report FILE.json]
//                    [--annotate DIR]
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "brickkit/calibration.hpp"
#include "brickkit/kinematics.hpp"
#include "brickkit/paths.hpp"
#include "cli/cli_util.hpp"
#include "cli/commands.hpp"
#include "core/atomic_file.hpp"

namespace brickkit::cli {

namespace {

nlohmann::json PoseJson(const Eigen::Isometry3d& X) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < 16; ++i) a.push_back(X.matrix()(i / 4, i % 4));
  return a;
}

nlohmann::json ResultJson(const CalibrationResult& r) {
  const CameraModel& c = r.camera;
  nlohmann::json j = {{"width", c.width},
                      {"height", c.height},
                      {"fx", c.fx},
                      {"fy", c.fy},
                      {"cx", c.cx},
                      {"cy", c.cy},
                      {"X_BC", PoseJson(c.X_BC)},
                      {"intrinsics_estimated", r.intrinsics_estimated},
                      {"rms_px", r.rms_px},
                      {"corners", r.corners},
                      {"view_spread_mm", 1000 * r.view_spread_m},
                      {"view_spread_deg", r.view_spread_deg},
                      {"intrinsics_std_px", r.intrinsics_std},
                      {"X_CB_std", r.pose_std}};
  j["views"] = nlohmann::json::array();
  for (const ViewFit& v : r.views)
    j["views"].push_back({{"image", v.name},
                          {"corners", v.corners},
                          {"rms_px", v.rms_px},
                          {"X_BC", PoseJson(v.X_BC)}});
  return j;
}

void RequireFolderOf(const std::string& path, const std::string& flag) {
  const auto parent = std::filesystem::absolute(path).parent_path();
  ThrowUnless(std::filesystem::is_directory(parent),
              flag + " " + path + ": folder " + parent.string() + " does not exist");
}

}  // namespace

int CalibrateMain(int argc, char** argv) {
  CLI::App app{"Estimate the camera's intrinsics and pose X_BC from images of a ChArUco board.",
               "calibrate"};
  std::string board_file, views_file, out, intrinsics_file, report_file, annotate_dir;
  double max_rms = 1.0;
  app.add_option("--board", board_file, "board file (YAML: squares, lengths, dictionary)")
      ->required();
  app.add_option("--views", views_file, "views file (YAML: each image and the board's pose in B)")
      ->required();
  app.add_option("--out", out, "camera file to write (what detect --camera reads)")->required();
  app.add_option("--intrinsics", intrinsics_file,
                 "camera file whose fx, fy, cx, cy are kept: only X_BC is estimated");
  app.add_option("--max-rms", max_rms, "largest reprojection RMS accepted, pixels (default 1)");
  app.add_option("--report", report_file, "the fit (JSON): camera, residuals, each view");
  app.add_option("--annotate", annotate_dir, "folder for the images with the corners found");

  return RunCommand(app, argc, argv, [&]() -> int {
    ThrowUnless(max_rms > 0, "--max-rms: must be positive");
    RequireFolderOf(out, "--out");
    if (!report_file.empty()) RequireFolderOf(report_file, "--report");
    const BoardSpec board = LoadBoardSpec(board_file);
    CalibrationOptions options;
    if (!intrinsics_file.empty()) options.intrinsics = LoadCameraModel(intrinsics_file);
    // Views of the board held by the gripper give its pose through the arm's kinematics.
    const Chain chain = Chain::FromUrdfFile(ProjectPath("models/panda/panda.urdf"));
    const std::vector<CalibrationView> views = LoadCalibrationViews(views_file, board, &chain);
    const CalibrationResult result = Calibrate(board, views, options);
    const nlohmann::json j = ResultJson(result);
    std::cout << j.dump(2) << "\n";

    if (!annotate_dir.empty()) {
      std::filesystem::create_directories(annotate_dir);
      for (size_t i = 0; i < views.size(); ++i) {
        cv::Mat drawn = views[i].image.clone();
        DrawBoardDetection(drawn, result.views[i].detection);
        const std::string file =
            annotate_dir + "/" + std::filesystem::path(views[i].name).filename().string();
        PendingFile f(file);
        if (cv::imwrite(f.temp_path(), drawn)) f.Commit();
      }
    }
    const CameraModel& c = result.camera;
    const Eigen::Vector3d p = c.X_BC.translation();
    std::cerr << "calibrate: " << views.size() << " views, " << result.corners << " corners, rms "
              << result.rms_px << " px; fx " << c.fx << " fy " << c.fy << " cx " << c.cx << " cy "
              << c.cy << "; camera at (" << p.x() << ", " << p.y() << ", " << p.z()
              << ") m; single views within " << 1000 * result.view_spread_m << " mm, "
              << result.view_spread_deg << " deg\n";
    if (!(result.rms_px <= max_rms)) {
      std::cerr << "calibrate: NOT written: reprojection RMS " << result.rms_px
                << " px is above --max-rms " << max_rms
                << " (a board pose in the views file may be wrong)\n";
      return 1;
    }
    if (!report_file.empty()) WriteFileAtomically(report_file, j.dump(2) + "\n");
    SaveCameraModel(c, out);
    std::cerr << "  camera: " << out << "\n";
    return 0;
  });
}

}  // namespace brickkit::cli
