// brickkit run --scene FILE [--red N] [--blue M] [--want COLOUR=N]... [--order FILE]
//              [--seed S] [--backend sim|franka] [--speed full|cobot] [--report FILE.json]
//              [--video FILE.mp4] [--frames DIR] [--faults SPEC] [--wait SECONDS]
//              [--strategy leftmost|nearest] [--cell FILE] [--view [--view-screenshot FILE.png]]
//              [--record DIR]
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include "brickkit/faults.hpp"
#include "brickkit/franka_backend.hpp"
#include "brickkit/kit_controller.hpp"
#include "brickkit/paths.hpp"
#include "brickkit/recording.hpp"
#include "brickkit/sim_backend.hpp"
#include "brickkit/trial.hpp"
#include "cli/cli_util.hpp"
#include "cli/commands.hpp"
#include "cli/video_recorder.hpp"
#include "cli/viewer.hpp"
#include "core/atomic_file.hpp"
#include "perception/output.hpp"

namespace brickkit::cli {

namespace {

std::vector<std::string> KnownColours(const PerceptionConfig& config) {
  std::vector<std::string> names;
  for (const ColourClass& c : config.colours) names.push_back(c.name);
  return names;
}

}  // namespace

int RunMain(int argc, char** argv) {
  CLI::App app{"Build a kit: pick the ordered bricks into the bin.", "run"};
  std::string scene_file, order_file, seed_text = "0", backend = "sim", speed = "full";
  std::string report_file, video_file, frames_dir, faults_text, wait_text, strategy;
  std::string cell_file = ProjectPath("config/cell.yaml");
  std::string red_text, blue_text, screenshot_file, record_dir;
  bool view = false;
  std::vector<std::string> wants;
  app.add_option("--scene", scene_file, "scene file: the cell's layout (and the sim world)")
      ->required();
  app.add_option("--red", red_text, "red bricks to pick");
  app.add_option("--blue", blue_text, "blue bricks to pick");
  app.add_option("--want", wants, "COLOUR=N, repeatable");
  app.add_option("--order", order_file, "order file (JSON or YAML: colour: count)");
  app.add_option("--seed", seed_text, "random seed of the simulated world");
  app.add_option("--backend", backend, "sim or franka");
  app.add_option("--speed", speed, "full or cobot (TCP at most 0.25 m/s)");
  app.add_option("--report", report_file, "run report (JSON)");
  app.add_option("--video", video_file, "video of the run (overhead and side views, .mp4)");
  app.add_option("--frames", frames_dir, "folder for annotated detection images");
  app.add_option("--faults", faults_text, "inject one fault (sim): slip, drop, blackout, ...");
  app.add_option("--wait", wait_text, "seconds to wait for a person to add bricks");
  app.add_option("--strategy", strategy, "leftmost (default) or nearest");
  app.add_option("--cell", cell_file, "cell limits and behaviour (YAML)");
  app.add_flag("--view", view, "watch the run in a window (MuJoCo view and the camera's image)");
  app.add_option("--view-screenshot", screenshot_file,
                 "save the window's last frame (.png) when the run ends (with --view)");
  app.add_option("--record", record_dir,
                 "record every frame, the joints and every decision into DIR (brickkit replay)");

  return RunCommand(app, argc, argv, [&]() -> int {
    // Everything is validated before anything moves.
    ThrowUnless(backend == "sim" || backend == "franka",
                "--backend: unknown backend '" + backend + "' (sim or franka)");
    ThrowUnless(speed == "full" || speed == "cobot",
                "--speed: unknown speed '" + speed + "' (full or cobot)");
    const uint64_t seed = ParseSeed(seed_text, "--seed");
    const SceneSpec scene_spec = LoadSceneSpec(scene_file);
    CellConfig cell = LoadCellConfig(cell_file);
    ApplyLayout(scene_spec, &cell);
    if (!strategy.empty()) {
      ThrowUnless(strategy == "leftmost" || strategy == "nearest",
                  "--strategy: unknown strategy '" + strategy + "' (leftmost or nearest)");
      cell.strategy = strategy;
    }
    if (!wait_text.empty()) {
      try {
        size_t used = 0;
        cell.wait_s = std::stod(wait_text, &used);
        ThrowUnless(used == wait_text.size() && cell.wait_s >= 0, "");
      } catch (...) {
        throw InputError("--wait: expected seconds >= 0, got '" + wait_text + "'");
      }
    }
    PerceptionConfig perception_config = DefaultPerceptionConfig();
    const std::vector<std::string> colours = KnownColours(perception_config);

    Order order;
    std::string source = "order";
    if (!order_file.empty()) {
      order = LoadOrderFile(order_file);
      source = order_file;
    }
    if (!red_text.empty()) order["red"] += ParseCount("--red", red_text);
    if (!blue_text.empty()) order["blue"] += ParseCount("--blue", blue_text);
    for (const std::string& w : wants) AddWant(w, &order);
    if (order_file.empty() && red_text.empty() && blue_text.empty() && wants.empty()) {
      ThrowUnless(::isatty(0) == 1,
                  "no order: give --red/--blue/--want or --order (or run in a terminal to be "
                  "asked)");
      order = PromptOrder(std::cin, std::cerr, colours);
      source = "prompt";
    }
    for (auto it = order.begin(); it != order.end();) it = it->second == 0 ? order.erase(it) : ++it;
    ValidateOrder(order, colours, cell.bin_capacity, source);
    std::vector<FaultSpec> faults;
    if (!faults_text.empty()) {
      ThrowUnless(backend == "sim", "--faults: faults are injected in simulation only");
      faults = ParseFaultList(faults_text);
    }
    for (const std::string* out : {&report_file, &video_file}) {
      if (out->empty()) continue;
      const auto parent = std::filesystem::absolute(*out).parent_path();
      ThrowUnless(std::filesystem::is_directory(parent),
                  *out + ": folder " + parent.string() + " does not exist");
    }
    if (!screenshot_file.empty()) {
      ThrowUnless(view, "--view-screenshot: needs --view");
      ThrowUnless(std::filesystem::path(screenshot_file).extension() == ".png",
                  "--view-screenshot " + screenshot_file + ": must be a .png file");
      const auto parent = std::filesystem::absolute(screenshot_file).parent_path();
      ThrowUnless(std::filesystem::is_directory(parent),
                  screenshot_file + ": folder " + parent.string() + " does not exist");
    }
    if (view) {
      ThrowUnless(backend == "sim", "--view: the viewer watches the simulated cell only");
      CheckViewerAvailable();
    }
    if (!frames_dir.empty()) std::filesystem::create_directories(frames_dir);
    // The recording is made in DIR.tmp and moved to DIR when the run has ended (any way).
    std::unique_ptr<Recorder> recorder;
    if (!record_dir.empty()) {
      nlohmann::json run = {{"scene", scene_file}, {"scene_name", scene_spec.name},
                            {"seed", seed},        {"order", order},
                            {"speed", speed},      {"faults", faults_text}};
      recorder = std::make_unique<Recorder>(record_dir, cell, speed == "cobot", backend, run);
    }
    auto finish_recording = [&](const Report& report, int code) {
      if (!recorder) return;
      recorder->Finish({{"exit_code", code},
                        {"fulfilled", report.fulfilled},
                        {"stop_reason", report.stop_reason},
                        {"delivered", report.delivered},
                        {"picks", report.picks.size()}});
      std::cerr << "  recording: " << record_dir << "/ (" << recorder->frames() << " frames)\n";
    };

    const Chain chain = Chain::FromUrdfFile(ProjectPath("models/panda/panda.urdf"));
    if (backend == "franka") {
      // The real cell: libfranka arm and hand, an OpenCV camera (config/franka.yaml).
      FrankaBackend hw = MakeFrankaBackend(ProjectPath("config/franka.yaml"));
      ThrowUnless(hw.camera != nullptr, "config/franka.yaml: no camera section");
      Backend b{hw.arm.get(), hw.gripper.get(), hw.camera.get(), nullptr, {}};
      // As RunSimTrial does: the family is the sizes the cell stocks.
      KeepStockedFamily(cell.stock, "the cell's stock (the scene's brick sizes)",
                        &perception_config);
      KitController controller(b, chain, cell, Perception(perception_config), [](double s) {
        std::this_thread::sleep_for(std::chrono::duration<double>(s));
      });
      KitRunOptions options;
      options.cobot = speed == "cobot";
      options.frames_dir = frames_dir;
      options.progress = &std::cerr;
      options.observer = recorder.get();
      Report report;
      try {
        report = controller.Run(order, options);
      } catch (const BackendError&) {  // keep what was seen up to the fault
        report.stop_reason = "backend fault";
        finish_recording(report, 3);
        throw;
      }
      if (!report_file.empty()) WriteFileAtomically(report_file, ToJson(report).dump(2) + "\n");
      finish_recording(report, report.fulfilled ? 0 : 1);
      return report.fulfilled ? 0 : 1;
    }

    // The simulated cell, with at most one fault (drawn from the list by the seed): the trial
    // that `brickkit campaign` runs too.
    TrialSpec trial;
    trial.scene = scene_spec;
    trial.cell = cell;
    trial.perception = perception_config;
    trial.chain = &chain;
    trial.order = order;
    trial.seed = seed;
    trial.faults = faults;
    trial.cobot = speed == "cobot";
    trial.frames_dir = frames_dir;
    trial.progress = &std::cerr;
    trial.observer = recorder.get();
    std::unique_ptr<VideoRecorder> video;
    std::unique_ptr<Viewer> viewer;
    if (view)
      trial.on_detection = [&](const Frame& frame, const DetectionResult& detections) {
        cv::Mat drawn = frame.bgr.clone();
        perception::Annotate(drawn, detections);
        if (viewer) viewer->ShowImage(drawn);
      };
    trial.on_start = [&](SimCell& cell_sim) {
      if (!video_file.empty()) video = std::make_unique<VideoRecorder>(cell_sim, video_file);
      if (view) viewer = std::make_unique<Viewer>(cell_sim, Viewer::Options{20, screenshot_file});
      std::cerr << "run: " << Describe(order) << " from " << scene_spec.name << " seed " << seed
                << " (" << speed << " speed, " << cell.strategy << ")\n";
    };
    trial.on_finish = [&] {
      // Done while the simulated cell still exists: the recorder watches its steps. The
      // viewer came after the recorder, so it goes first.
      if (viewer) viewer->Finish();
      viewer.reset();
      if (video) video->Finish();
      video.reset();
    };
    const TrialResult result = RunSimTrial(trial);
    const Report& report = result.report;
    const int code = result.exit_code;
    if (!report_file.empty()) WriteFileAtomically(report_file, ToJson(report).dump(2) + "\n");

    std::cerr << "run: " << (report.fulfilled ? "fulfilled" : "NOT fulfilled") << " ("
              << report.stop_reason << "): delivered " << Describe(report.delivered)
              << "; bin truth " << Describe(*report.bin_truth) << "; " << report.picks.size()
              << " picks, mean cycle " << report.mean_cycle_s << " s, sim " << report.sim_time_s
              << " s, wall " << report.wall_time_s << " s\n";
    for (const std::string& e : report.errors) std::cerr << "  error: " << e << "\n";
    for (const std::string& w : report.warnings) std::cerr << "  warning: " << w << "\n";
    if (!report_file.empty()) std::cerr << "  report: " << report_file << "\n";
    if (!video_file.empty()) std::cerr << "  video: " << video_file << "\n";
    if (!frames_dir.empty()) std::cerr << "  frames: " << frames_dir << "/\n";
    if (!screenshot_file.empty()) std::cerr << "  screenshot: " << screenshot_file << "\n";
    finish_recording(report, code);
    return code;
  });
}

}  // namespace brickkit::cli
