// Perception accuracy on rendered scenes: `brickkit render` draws a seeded scene with its
// truth and camera file, Perception detects, detections are matched to the visible red and
// blue bricks. Re-measure with other scenes and seeds through the environment:
//   BRICKKIT_EVAL_SCENES="scenes/demo3_clutter.yaml scenes/lighting.yaml"
//   BRICKKIT_EVAL_SEEDS=5000-5039  ./perception_test --gtest_filter='SimAccuracy*'
// The defaults are seeds the thresholds were not tuned on (tuning used seeds < 1000).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "brickkit/perception.hpp"

namespace brickkit {
namespace {

namespace fs = std::filesystem;

struct Tally {
  int truth = 0, matched = 0, detections = 0, false_positives = 0;
  int connected_flagged = 0;  // L/T shapes reported whole and flagged not graspable
  std::vector<double> centre_err_m, yaw_err_rad;
  std::vector<std::string> misses;
  std::vector<double> detect_ms;  // wall time of each Detect call
};

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(std::ceil(p * v.size())) - 1)];
}

std::vector<std::string> Split(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

std::vector<int> Seeds(const std::string& spec) {  // "A-B" or "A B C"
  std::vector<int> seeds;
  if (const auto dash = spec.find('-'); dash != std::string::npos) {
    for (int s = std::stoi(spec.substr(0, dash)); s <= std::stoi(spec.substr(dash + 1)); ++s) {
      seeds.push_back(s);
    }
  } else {
    for (const std::string& w : Split(spec)) seeds.push_back(std::stoi(w));
  }
  return seeds;
}

// Greedy nearest matching of same-colour detections to truth bricks within 12 mm.
void Score(const nlohmann::json& truth, const DetectionResult& result, Tally& t,
           const std::string& tag) {
  const auto& bricks = truth["bricks"];
  std::vector<bool> used(result.bricks.size(), false);
  std::vector<bool> det_explained(result.bricks.size(), false);
  for (const auto& b : bricks) {
    const std::string colour = b["colour"];
    if (colour != "red" && colour != "blue") continue;
    const bool visible = b["visible"];
    const double x = b["x"], y = b["y"], yaw = b["yaw"];
    int best = -1;
    double best_d = 0.012;
    for (size_t i = 0; i < result.bricks.size(); ++i) {
      const Brick& d = result.bricks[i];
      if (used[i] || d.colour != colour) continue;
      const double dist = std::hypot(d.centre_B.x() - x, d.centre_B.y() - y);
      if (dist < best_d) best_d = dist, best = static_cast<int>(i);
    }
    if (best >= 0) det_explained[best] = true;
    if (!visible) continue;
    ++t.truth;
    if (best < 0) {
      char where[96];
      std::snprintf(where, sizeof where, " %s at %.0f,%.0f (visible %.2f)",
                    b.value("size_name", std::string("?")).c_str(), b["u"].get<double>(),
                    b["v"].get<double>(), b.value("visible_fraction", 1.0));
      t.misses.push_back(tag + " " + colour + " id " + std::to_string(b["id"].get<int>()) + where);
      continue;
    }
    used[best] = true;
    ++t.matched;
    t.centre_err_m.push_back(best_d);
    const auto& size = b["size"];
    if (size[0].get<double>() > 1.3 * size[1].get<double>()) {
      double e = std::fmod(std::abs(result.bricks[best].yaw - yaw), M_PI);
      t.yaw_err_rad.push_back(std::min(e, M_PI - e));
    }
  }
  // A connected L or T shape is one object that must be flagged not graspable: such a flagged
  // detection on it is right and not counted; a graspable one on it is a false positive.
  auto on_connected_shape = [&](const Brick& d) {
    if (!truth.contains("distractors")) return false;
    for (const auto& s : truth["distractors"]) {
      if (s["colour"] != d.colour || (s["kind"] != "L" && s["kind"] != "T")) continue;
      if (std::hypot(d.u - s["u"].get<double>(), d.v - s["v"].get<double>()) < 25) return true;
    }
    return false;
  };
  for (size_t i = 0; i < result.bricks.size(); ++i) {
    const Brick& d = result.bricks[i];
    if (d.colour != "red" && d.colour != "blue") continue;
    if (!det_explained[i] && !d.graspable && on_connected_shape(d)) {
      ++t.connected_flagged;
      continue;
    }
    ++t.detections;
    if (!det_explained[i]) {
      ++t.false_positives;
      char what[160];
      std::snprintf(what, sizeof what, " at %.0f,%.0f (%s%s%s)", d.u, d.v, d.size.c_str(),
                    d.note.empty() ? "" : ", ", d.note.c_str());
      t.misses.push_back(tag + " false " + d.colour + what);
    }
  }
}

// Regression floors per scene (measured on seeds 5000-5009, then a small margin); scenes
// without one are held to issue 3's targets.
struct Floor {
  double recall = 0.995, precision = 0.995, centre_p95_m = 0.002, yaw_p95_deg = 2.0;
};
Floor FloorFor(const std::string& scene) {
  // Measured (seeds 5000-5009, scenes with the 20 x 22 cm bin, truth camera with the principal
  // point at ((W-1)/2, (H-1)/2), coarse pass at half resolution, tools rejected, L/T shapes cut
  // at the inner corner recognised, unsplit clusters fitted as 2-3 bricks): clutter recall
  // 0.916 precision 0.946 centre p95 6.96 mm yaw p95 2.85 deg; lighting recall 0.984
  // precision 0.941 centre p95 1.11 mm yaw p95 3.00 deg (yaw: moments' and edges' axes
  // averaged).
  if (scene == "scenes/demo3_clutter.yaml") return {0.90, 0.93, 0.0075, 3.2};
  if (scene == "scenes/lighting.yaml") return {0.97, 0.92, 0.0014, 3.4};
  return {};
}

TEST(SimAccuracy, RecallPrecisionAndPoseOnUnseenSeeds) {
  const char* scenes_env = std::getenv("BRICKKIT_EVAL_SCENES");
  const char* seeds_env = std::getenv("BRICKKIT_EVAL_SEEDS");
  std::vector<std::string> scenes =
      Split(scenes_env ? scenes_env : "scenes/demo3_clutter.yaml scenes/lighting.yaml");
  const std::vector<int> seeds = Seeds(seeds_env ? seeds_env : "5000-5009");
  scenes.erase(std::remove_if(scenes.begin(), scenes.end(),
                              [](const std::string& s) {
                                return !fs::exists(fs::path(BRICKKIT_SOURCE_DIR) / s);
                              }),
               scenes.end());
  if (scenes.empty()) GTEST_SKIP() << "no evaluation scene files in this tree yet";
  // BRICKKIT_EVAL_KEEP=DIR keeps the rendered frames (DIR/<scene>_<seed>.png, .json, .yaml)
  // and reuses those already there.
  const char* keep_env = std::getenv("BRICKKIT_EVAL_KEEP");
  const fs::path dir =
      keep_env ? fs::path(keep_env)
               : fs::temp_directory_path() / ("brickkit_sim_eval_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  Perception perception;
  Tally all;
  for (const std::string& scene : scenes) {
    Tally t;
    for (int seed : seeds) {
      const std::string stem =
          (dir / (fs::path(scene).stem().string() + "_" + std::to_string(seed))).string();
      const std::string cmd = std::string(BRICKKIT_BINARY) + " render --scene " +
                              BRICKKIT_SOURCE_DIR + "/" + scene + " --seed " +
                              std::to_string(seed) + " --out " + stem + ".png --truth " + stem +
                              ".json --camera-out " + stem + ".yaml >/dev/null";
      // A kept frame is reused (delete DIR after changing the renderer or a scene).
      if (!keep_env || !fs::exists(stem + ".yaml")) {
        const int status = std::system(cmd.c_str());
        ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd;
      }
      const cv::Mat bgr = cv::imread(stem + ".png", cv::IMREAD_COLOR);
      const CameraModel camera = LoadCameraModel(stem + ".yaml");
      std::ifstream in(stem + ".json");
      const nlohmann::json truth = nlohmann::json::parse(in);
      const auto start = std::chrono::steady_clock::now();
      const DetectionResult r = perception.Detect(bgr, &camera);
      t.detect_ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count());
      Score(truth, r, t, scene + ":" + std::to_string(seed));
    }
    const double recall = t.truth ? double(t.matched) / t.truth : 1.0;
    const double precision =
        t.detections ? double(t.detections - t.false_positives) / t.detections : 1.0;
    std::printf(
        "%s seeds %d..%d: truth %d matched %d detections %d false %d | recall %.4f "
        "precision %.4f | L/T flagged %d | centre p95 %.2f mm | yaw p95 %.2f deg (%zu elongated)\n",
        scene.c_str(), seeds.front(), seeds.back(), t.truth, t.matched, t.detections,
        t.false_positives, recall, precision, t.connected_flagged,
        1000 * Percentile(t.centre_err_m, 0.95), 180 / M_PI * Percentile(t.yaw_err_rad, 0.95),
        t.yaw_err_rad.size());
    // BRICKKIT_EVAL_VERBOSE=1 lists every miss and false detection, not only the first 12.
    const size_t listed = std::getenv("BRICKKIT_EVAL_VERBOSE") ? t.misses.size() : 12;
    std::printf("  detect median %.2f ms, p95 %.2f ms per frame\n", Percentile(t.detect_ms, 0.5),
                Percentile(t.detect_ms, 0.95));
    for (size_t i = 0; i < std::min(t.misses.size(), listed); ++i) {
      std::printf("  %s\n", t.misses[i].c_str());
    }
    // Issue 3's targets: recall and precision >= 0.995, centre p95 <= 2 mm, yaw p95 <= 2 deg.
    // Not reached yet, so this asserts regression floors: the level measured on the default
    // seeds (5000-5009) with a small margin. Raise them as perception improves.
    const Floor floor = FloorFor(scene);
    EXPECT_GE(recall, floor.recall) << scene;
    EXPECT_GE(precision, floor.precision) << scene;
    EXPECT_LE(Percentile(t.centre_err_m, 0.95), floor.centre_p95_m) << scene;
    EXPECT_LE(Percentile(t.yaw_err_rad, 0.95), floor.yaw_p95_deg * M_PI / 180) << scene;
  }
  if (!keep_env) fs::remove_all(dir);
}

}  // namespace
}  // namespace brickkit
