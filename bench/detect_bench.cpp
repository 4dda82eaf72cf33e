// Perception::Detect on a 640 x 480 frame drawn with OpenCV (white table with seeded noise and
// shading, 8 red and blue bricks, distractors): pixel mode and with a camera; and the same with
// the light changing every frame, so that the colour table is rebuilt each time. Then on frames
// rendered by the simulator (MuJoCo, OSMesa) from the scene families, as `run` sees them; and
// on every frame of a simulated kit, in the order the controller took them.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

#include "brickkit/cell_config.hpp"
#include "brickkit/colour.hpp"
#include "brickkit/decision_log.hpp"
#include "brickkit/kinematics.hpp"
#include "brickkit/offscreen_renderer.hpp"
#include "brickkit/paths.hpp"
#include "brickkit/perception.hpp"
#include "brickkit/scene.hpp"
#include "brickkit/sim_world.hpp"
#include "brickkit/trial.hpp"
#include "perception/colour_lut.hpp"

namespace {

using brickkit::CameraModel;

cv::Scalar Bgr(const std::string& name) {
  const Eigen::Vector3d c = brickkit::ColourByName(name).rgb * 255.0;
  return {c.z(), c.y(), c.x()};
}

CameraModel DownCamera() {
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
  X_BC.translation() = Eigen::Vector3d(0.45, 0.0, 0.95);
  X_BC.linear() << 0, -1, 0, -1, 0, 0, 0, 0, -1;
  return CameraModel::FromFovy(640, 480, 42, X_BC);
}

// brick_px: a 2x4's long side in pixels; 21 is the overhead camera's scale (~0.66 px/mm).
cv::Mat Frame(uint32_t seed, float brick_px = 21) {
  cv::Mat img(480, 640, CV_8UC3);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 2.5);
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      for (int c = 0; c < 3; ++c) {
        img.at<cv::Vec3b>(y, x)[c] =
            cv::saturate_cast<uint8_t>(225 * (0.8 + 0.2 * x / img.cols) + noise(rng));
      }
    }
  }
  // Bricks of brick_px x brick_px / 2.
  std::uniform_real_distribution<float> ux(60, 580), uy(60, 420), ua(0, 180);
  const char* colours[] = {"red", "blue", "red",    "blue", "red",    "blue",
                           "red", "blue", "orange", "cyan", "yellow", "magenta"};
  for (const char* name : colours) {
    cv::Point2f p[4];
    cv::RotatedRect({ux(rng), uy(rng)}, {brick_px, 0.5f * brick_px}, ua(rng)).points(p);
    std::vector<cv::Point> poly;
    for (auto& q : p) poly.emplace_back(cvRound(q.x * 16), cvRound(q.y * 16));
    cv::fillConvexPoly(img, poly, Bgr(name), cv::LINE_AA, 4);
  }
  return img;
}

// Pixel mode keeps blobs of at least 0.15% of the image (460 px here): the bricks of a close
// view (a photograph), 2x4 of 44 x 22 px, not the overhead camera's 21 x 10.
void BM_DetectPixelMode(benchmark::State& state) {
  const cv::Mat img = Frame(42, 44);
  brickkit::Perception perception;
  size_t n = 0;
  for (auto _ : state) {
    const auto r = perception.Detect(img);
    n = r.bricks.size();
    benchmark::DoNotOptimize(n);
  }
  state.counters["bricks"] = double(n);
  if (n < 8) state.SkipWithError("fewer bricks found than the 8 red and blue drawn");
}
BENCHMARK(BM_DetectPixelMode)->Unit(benchmark::kMillisecond)->MinTime(1.0);

void BM_DetectWithCamera(benchmark::State& state) {
  const cv::Mat img = Frame(42);
  const CameraModel camera = DownCamera();
  brickkit::Perception perception;
  size_t n = 0;
  for (auto _ : state) {
    const auto r = perception.Detect(img, &camera);
    n = r.bricks.size();
    benchmark::DoNotOptimize(n);
  }
  state.counters["bricks"] = double(n);
  if (n < 8) state.SkipWithError("fewer bricks found than the 8 red and blue drawn");
}
BENCHMARK(BM_DetectWithCamera)->Unit(benchmark::kMillisecond)->MinTime(1.0);

// The worst case: the table's colour changes every frame, so the LUT is rebuilt every call.
void BM_DetectLightChangesEveryFrame(benchmark::State& state) {
  const cv::Mat a = Frame(42);
  const cv::Mat b = a * 0.8;
  const CameraModel camera = DownCamera();
  brickkit::Perception perception;
  bool flip = false;
  for (auto _ : state) {
    const auto r = perception.Detect(flip ? a : b, &camera);
    flip = !flip;
    benchmark::DoNotOptimize(r.bricks.data());
  }
}
BENCHMARK(BM_DetectLightChangesEveryFrame)->Unit(benchmark::kMillisecond)->MinTime(1.0);

// One build of the colour table for the default classes: 64 seeded white-balance gains in turn,
// more than the tables kept, so that every call is a build (what a frame under a new light
// pays on top of a steady one).
void BM_ColourLutBuild(benchmark::State& state) {
  const std::vector<brickkit::ColourClass> classes = brickkit::DefaultPerceptionConfig().colours;
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> step(32, 128);  // gains 1 to 4, in the table's 1/32 steps
  std::vector<std::array<float, 3>> gains(64);
  for (auto& g : gains) g = {step(rng) / 32.0f, step(rng) / 32.0f, step(rng) / 32.0f};
  brickkit::perception::ColourLut lut;
  size_t i = 0;
  for (auto _ : state) {
    lut.Build(classes, gains[i++ % gains.size()]);
    benchmark::DoNotOptimize(lut.data());
  }
  state.counters["builds"] = lut.builds();
}
BENCHMARK(BM_ColourLutBuild)->Unit(benchmark::kMicrosecond)->MinTime(1.0);

// Rendered frames of one scene, seeds 5000-5007 (the accuracy test's seeds), with their
// cameras; Detect runs on each in turn, with depth when the benchmark's argument is 1.
struct RenderedFrames {
  std::vector<cv::Mat> bgr, depth;
  std::vector<CameraModel> cameras;
  brickkit::PerceptionConfig config;  // the family narrowed to the scene's sizes, as in a run
};

const RenderedFrames& Rendered(const std::string& scene) {
  static std::map<std::string, RenderedFrames> cache;
  auto [it, fresh] = cache.try_emplace(scene);
  if (!fresh) return it->second;
  const brickkit::SceneSpec spec =
      brickkit::LoadSceneSpec(brickkit::ProjectPath("scenes/" + scene + ".yaml"));
  it->second.config = brickkit::DefaultPerceptionConfig();
  brickkit::KeepStockedFamily(brickkit::SceneBrickSizes(spec), spec.file, &it->second.config);
  for (uint64_t seed = 5000; seed < 5008; ++seed) {
    brickkit::SimWorld sim(brickkit::GenerateWorld(spec, seed));
    sim.Settle();
    brickkit::OffscreenRenderer renderer(sim.model(), spec.camera.width, spec.camera.height,
                                         spec.camera.supersample);
    cv::Mat bgr, depth;
    renderer.Render(sim.model(), sim.data(), sim.camera_id(), &bgr, &depth);
    brickkit::AddImageNoise(bgr, sim.world().noise_sigma, seed ^ 0x9e3779b97f4a7c15ULL);
    it->second.bgr.push_back(bgr);
    it->second.depth.push_back(depth);
    it->second.cameras.push_back(sim.camera());
  }
  return it->second;
}

// Arguments: depth (0: colour only, 1: with depth); light (0: the frame's colour table is
// already built, as in a run, where the cell's light holds from frame to frame; 1: each frame
// is another scene's, under another light, so the table is rebuilt every time).
// Besides the mean time per frame (the benchmark's own), the counter frame_median_ms is the
// median over the eight frames of each frame's mean time: issue 3's target is a median frame.
void DetectRendered(benchmark::State& state, const std::string& scene) {
  const RenderedFrames& frames = Rendered(scene);
  const bool with_depth = state.range(0) != 0, light_changes = state.range(1) != 0;
  brickkit::Perception perception(frames.config);
  size_t i = 0, bricks = 0;
  std::vector<double> frame_seconds(frames.bgr.size(), 0.0);
  std::vector<int> frame_runs(frames.bgr.size(), 0);
  for (auto _ : state) {
    const size_t k = i++ % frames.bgr.size();
    const cv::Mat depth = with_depth ? frames.depth[k] : cv::Mat();
    if (!light_changes) {
      state.PauseTiming();
      perception.Detect(frames.bgr[k], &frames.cameras[k], depth);
      state.ResumeTiming();
    }
    const auto start = std::chrono::steady_clock::now();
    const auto r = perception.Detect(frames.bgr[k], &frames.cameras[k], depth);
    frame_seconds[k] +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ++frame_runs[k];
    bricks += r.bricks.size();
    benchmark::DoNotOptimize(r.bricks.data());
  }
  std::vector<double> means;
  for (size_t k = 0; k < frames.bgr.size(); ++k)
    if (frame_runs[k] > 0) means.push_back(frame_seconds[k] / frame_runs[k]);
  if (!means.empty()) {
    std::sort(means.begin(), means.end());
    const size_t n = means.size();
    const double median = n % 2 ? means[n / 2] : 0.5 * (means[n / 2 - 1] + means[n / 2]);
    state.counters["frame_median_ms"] = 1e3 * median;
    state.counters["frame_max_ms"] = 1e3 * means.back();
  }
  state.SetLabel(std::string(with_depth ? "rgb+depth" : "rgb") +
                 (light_changes ? ", light changes" : ", steady light") + ", seeds 5000-5007");
  state.counters["bricks_per_frame"] = double(bricks) / double(std::max<size_t>(1, i));
}
BENCHMARK_CAPTURE(DetectRendered, demo1_simple, std::string("demo1_simple"))
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);
BENCHMARK_CAPTURE(DetectRendered, lighting, std::string("lighting"))
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);
BENCHMARK_CAPTURE(DetectRendered, demo3_clutter, std::string("demo3_clutter"))
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);

// Every frame the controller took in one simulated kit (red 2, blue 2, seed 5000), with its
// camera and depth, in the order taken: the arm comes and goes in the view, and the light is the
// cell's. Detect runs over them in that order with the controller's configuration, and with a
// new Perception at the start of each pass, so that each pass builds colour tables where the
// run built them.
struct RunFrames : public brickkit::DecisionObserver {
  std::vector<brickkit::Frame> frames;
  brickkit::PerceptionConfig config;
  void OnFrame(const std::string& tag, const brickkit::Frame& frame, const brickkit::JointVector&,
               const brickkit::DetectionResult* detections) override {
    if (detections == nullptr || tag == "hazard") return;  // not detected on: a hazard check
    brickkit::Frame copy = frame;
    copy.bgr = frame.bgr.clone();
    copy.depth = frame.depth.clone();
    frames.push_back(copy);
  }
  void OnHazard(bool) override {}
  void OnChoice(const brickkit::ChoiceInputs&, const brickkit::TargetChoice&) override {}
  void OnPlan(const brickkit::JointVector&, const brickkit::PickTarget&, int,
              const brickkit::PickMotionOptions&, const brickkit::PickPlan&) override {}
  void OnGrasp(bool, double, bool) override {}
  void OnBinCount(bool, const brickkit::Order&) override {}
};

const RunFrames& KitFrames(const std::string& scene) {
  static std::map<std::string, RunFrames> cache;
  auto [it, fresh] = cache.try_emplace(scene);
  if (!fresh) return it->second;
  static const brickkit::Chain chain =
      brickkit::Chain::FromUrdfFile(brickkit::ProjectPath("models/panda/panda.urdf"));
  brickkit::TrialSpec spec;
  spec.scene = brickkit::LoadSceneSpec(brickkit::ProjectPath("scenes/" + scene + ".yaml"));
  spec.cell = brickkit::LoadCellConfig(brickkit::ProjectPath("config/cell.yaml"));
  brickkit::ApplyLayout(spec.scene, &spec.cell);
  spec.perception = brickkit::DefaultPerceptionConfig();
  spec.chain = &chain;
  spec.order = {{"red", 2}, {"blue", 2}};
  spec.seed = 5000;
  spec.observer = &it->second;
  brickkit::RunSimTrial(spec);
  it->second.config = brickkit::SimPerceptionConfig(spec.perception, spec.cell);
  return it->second;
}

void DetectKit(benchmark::State& state, const std::string& scene) {
  const RunFrames& kit = KitFrames(scene);
  const std::vector<brickkit::Frame>& frames = kit.frames;
  if (frames.empty()) {
    state.SkipWithError("the kit took no frames");
    return;
  }
  const bool with_depth = state.range(0) != 0;
  brickkit::Perception perception(kit.config);
  std::vector<double> frame_seconds(frames.size(), 0.0);
  std::vector<int> frame_runs(frames.size(), 0);
  size_t i = 0;
  for (auto _ : state) {
    const size_t k = i++ % frames.size();
    if (k == 0) {
      state.PauseTiming();
      perception = brickkit::Perception(kit.config);
      state.ResumeTiming();
    }
    const brickkit::Frame& f = frames[k];
    const auto start = std::chrono::steady_clock::now();
    const auto r = perception.Detect(f.bgr, &f.camera, with_depth ? f.depth : cv::Mat());
    frame_seconds[k] +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ++frame_runs[k];
    benchmark::DoNotOptimize(r.bricks.data());
  }
  std::vector<double> means;
  for (size_t k = 0; k < frames.size(); ++k)
    if (frame_runs[k] > 0) means.push_back(frame_seconds[k] / frame_runs[k]);
  std::sort(means.begin(), means.end());
  const size_t n = means.size();
  state.counters["frame_median_ms"] =
      1e3 * (n % 2 ? means[n / 2] : 0.5 * (means[n / 2 - 1] + means[n / 2]));
  state.counters["frame_max_ms"] = 1e3 * means.back();
  state.counters["frames"] = double(frames.size());
  state.SetLabel(std::string(with_depth ? "rgb+depth" : "rgb") + ", a kit's frames in order");
}
BENCHMARK_CAPTURE(DetectKit, lighting, std::string("lighting"))
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);
BENCHMARK_CAPTURE(DetectKit, demo3_clutter, std::string("demo3_clutter"))
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);
BENCHMARK_CAPTURE(DetectKit, regression, std::string("regression"))
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);

}  // namespace
