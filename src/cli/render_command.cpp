// brickkit render --scene FILE [--seed S] --out IMAGE.png [--depth FILE] [--truth FILE.json]
//                 [--camera-out CAMERA.yaml] [--board-views DIR]
#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "brickkit/calibration.hpp"
#include "brickkit/inverse_kinematics.hpp"
#include "brickkit/kinematics.hpp"
#include "brickkit/offscreen_renderer.hpp"
#include "brickkit/panda.hpp"
#include "brickkit/paths.hpp"
#include "brickkit/scene.hpp"
#include "brickkit/sim_world.hpp"
#include "brickkit/truth.hpp"
#include "cli/cli_util.hpp"
#include "cli/commands.hpp"
#include "core/atomic_file.hpp"

namespace brickkit::cli {

namespace {

std::string Extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(c));
  return e;
}

void RequireWritableDir(const std::string& path, const std::string& flag) {
  const std::filesystem::path parent = std::filesystem::absolute(path).parent_path();
  ThrowUnless(std::filesystem::is_directory(parent),
              flag + " " + path + ": folder " + parent.string() + " does not exist");
}

// Depth files: 16-bit PNG in units of 0.1 mm (0 = no return), or 32-bit float TIFF in metres.
void EncodeDepth(const cv::Mat& depth, const std::string& path, const std::string& temp) {
  const std::string ext = Extension(path);
  bool ok = false;
  if (ext == ".png") {
    cv::Mat tenth_mm;
    depth.convertTo(tenth_mm, CV_16UC1, 1e4);
    ok = cv::imwrite(temp, tenth_mm);
  } else {
    ok = cv::imwrite(temp, depth);
  }
  ThrowUnless(ok, "--depth " + path + ": cannot write the depth image");
}

}  // namespace

int RenderMain(int argc, char** argv) {
  CLI::App app{"Render a seeded scene from the overhead camera.", "render"};
  std::string scene_file, seed_text = "0", out, depth_out, truth_out, camera_out, views_dir;
  app.add_option("--scene", scene_file, "scene file (YAML)")->required();
  app.add_option("--seed", seed_text, "random seed (whole number)");
  app.add_option("--out", out, "colour image (.png)")->required();
  app.add_option("--depth", depth_out, "depth image: .png (uint16, 0.1 mm) or .tiff (float32, m)");
  app.add_option("--truth", truth_out, "ground truth (.json)");
  app.add_option("--camera-out", camera_out, "camera file for detect --camera (.yaml)");
  app.add_option("--board-views", views_dir,
                 "folder for one image per calibration board pose and views.yaml (a scene "
                 "with a calibration section)");

  return RunCommand(app, argc, argv, [&] {
    const uint64_t seed = ParseSeed(seed_text, "--seed");
    ThrowUnless(Extension(out) == ".png", "--out " + out + ": the image must be a .png file");
    RequireWritableDir(out, "--out");
    if (!depth_out.empty()) {
      const std::string e = Extension(depth_out);
      ThrowUnless(e == ".png" || e == ".tif" || e == ".tiff",
                  "--depth " + depth_out + ": must be .png or .tiff");
      RequireWritableDir(depth_out, "--depth");
    }
    if (!truth_out.empty()) RequireWritableDir(truth_out, "--truth");
    if (!camera_out.empty()) RequireWritableDir(camera_out, "--camera-out");

    const auto t0 = std::chrono::steady_clock::now();
    const SceneSpec spec = LoadSceneSpec(scene_file);
    if (!views_dir.empty()) {
      ThrowUnless(!spec.calibration.board.empty(),
                  "--board-views: " + scene_file + " has no calibration section (board, poses)");
      std::filesystem::create_directories(views_dir);
    }
    SimWorld sim(GenerateWorld(spec, seed));
    sim.Settle();
    OffscreenRenderer renderer(sim.model(), spec.camera.width, spec.camera.height,
                               spec.camera.supersample);
    cv::Mat bgr, depth;
    renderer.Render(sim.model(), sim.data(), sim.camera_id(), &bgr,
                    depth_out.empty() ? nullptr : &depth);
    AddImageNoise(bgr, sim.world().noise_sigma, seed ^ 0x9e3779b97f4a7c15ULL);

    // Every output is first written beside its target, then all are moved into place.
    std::vector<std::unique_ptr<PendingFile>> pending;
    pending.push_back(std::make_unique<PendingFile>(out));
    ThrowUnless(cv::imwrite(pending.back()->temp_path(), bgr), "--out " + out + ": cannot write");
    if (!depth_out.empty()) {
      pending.push_back(std::make_unique<PendingFile>(depth_out));
      EncodeDepth(depth, depth_out, pending.back()->temp_path());
    }
    if (!truth_out.empty()) {
      pending.push_back(std::make_unique<PendingFile>(truth_out));
      std::ofstream f(pending.back()->temp_path());
      f << TruthJson(sim).dump(2) << "\n";
      ThrowUnless(static_cast<bool>(f), "--truth " + truth_out + ": cannot write");
    }
    if (!camera_out.empty()) {
      pending.push_back(std::make_unique<PendingFile>(camera_out));
      SaveCameraModel(sim.camera(), pending.back()->temp_path());
    }
    if (!views_dir.empty()) {
      // One image per board pose, the camera and the lights as they are, each with its noise:
      // first the board on the table and its fixtures, then held by the gripper.
      std::vector<ViewRecord> records;
      const CalibrationSpec& cs = spec.calibration;
      const BoardSpec board = LoadBoardSpec(cs.board);
      const Chain chain = Chain::FromUrdfFile(ProjectPath("models/panda/panda.urdf"));
      const size_t n = cs.poses.size() + cs.held_poses.size();
      for (size_t k = 0; k < n; ++k) {
        ViewRecord record;
        char name[32];
        std::snprintf(name, sizeof(name), "view_%02zu.png", k);
        record.image = name;
        if (k < cs.poses.size()) {
          sim.SetBoardPose(cs.poses[k]);
          record.X_BW = BoardFrameFromFace(board, cs.poses[k]);
        } else {
          // The arm takes the board there (IK on the URDF, as the controller would); the board
          // goes where the model's TCP is, and the views file gets the joints.
          const Eigen::Isometry3d X_BF = cs.held_poses[k - cs.poses.size()];
          const IkResult ik =
              SolveIk(chain, X_BF * cs.mount.inverse(), JointVector(panda::kHomeQ.data()));
          ThrowUnless(ik.status == IkStatus::kSolved, scene_file + ": calibration.held pose " +
                                                          std::to_string(k - cs.poses.size() + 1) +
                                                          " is out of the arm's reach");
          std::array<double, 7> q;
          for (int i = 0; i < 7; ++i) q[i] = ik.q[i];
          sim.SetBoardPose(sim.PlaceArm(q) * cs.mount);
          record.arm_q = q;
          record.mount = cs.mount;
        }
        cv::Mat view;
        renderer.Render(sim.model(), sim.data(), sim.camera_id(), &view);
        AddImageNoise(view, sim.world().noise_sigma, (seed ^ 0xca1b0a4dULL) + k);
        const std::string file = views_dir + "/" + name;
        pending.push_back(std::make_unique<PendingFile>(file));
        ThrowUnless(cv::imwrite(pending.back()->temp_path(), view), file + ": cannot write");
        records.push_back(record);
      }
      pending.push_back(std::make_unique<PendingFile>(views_dir + "/views.yaml"));
      SaveCalibrationViews(pending.back()->temp_path(), records);
    }
    for (auto& p : pending) p->Commit();

    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cerr << "render: " << spec.name << " seed " << seed << ": " << sim.world().bricks.size()
              << " bricks, " << sim.world().distractors.size() << " distractors, "
              << sim.world().lights.size() << " lights -> " << out << " (" << s << " s)\n";
    return 0;
  });
}

}  // namespace brickkit::cli
