// Perception accuracy on rendered scenes: `brickkit render` draws a seeded scene with its
// depth, truth and camera file, Perception detects from the colour image alone and with the
// depth, detections are matched to the visible red and blue bricks. Re-measure with other scenes
// and seeds through the environment:
//   BRICKKIT_EVAL_SCENES="scenes/demo3_clutter.yaml scenes/lighting.yaml"
//   BRICKKIT_EVAL_SEEDS=5000-5039  ./perception_test --gtest_filter='SimAccuracy*'
// The defaults are seeds the thresholds were not tuned on (tuning used seeds < 1000).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

#include "brickkit/perception.hpp"
#include "brickkit/scene.hpp"

namespace brickkit {
namespace {

namespace fs = std::filesystem;

struct Tally {
  int truth = 0, matched = 0, detections = 0, false_positives = 0;
  // Of those, the bricks clear of every other brick of their colour (kClearGap): the image
  // separates them; one touching another of its colour may not (the seam renders 0.26 px wide).
  int truth_clear = 0, matched_clear = 0;
  int false_on_touching = 0;  // false detections on bricks touching another of their colour
  std::vector<double> centre_err_clear_m, yaw_err_clear_rad;
  // Bricks of outline pairs (FindInLine): from one frame at most one of each pair can be
  // matched; how many of them were.
  int in_outline_pairs = 0, matched_in_outline_pairs = 0;
  // Bricks in line with another of their colour (InLine), and the centre errors of the others.
  int truth_in_line = 0, matched_in_line = 0;
  std::vector<double> centre_err_not_in_line_m;
  int connected_flagged = 0;  // L/T shapes reported whole and flagged not graspable
  int hidden_flagged = 0;     // pieces of partly hidden bricks flagged (kNoteMayContinueHidden)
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

// A brick's footprint on the table (truth x, y, yaw and the size's first two sides), corners.
std::array<Eigen::Vector2d, 4> Footprint(const nlohmann::json& b) {
  const Eigen::Vector2d c(b["x"].get<double>(), b["y"].get<double>());
  const double yaw = b["yaw"];
  const Eigen::Vector2d a =
      0.5 * b["size"][0].get<double>() * Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
  const Eigen::Vector2d n =
      0.5 * b["size"][1].get<double>() * Eigen::Vector2d(-std::sin(yaw), std::cos(yaw));
  return {c + a + n, c - a + n, c - a - n, c + a - n};
}

// How far a point in B lies from a truth brick's footprint along its length and across it,
// 0 inside: (|along| - length / 2, |across| - width / 2), each at least 0.
Eigen::Vector2d OutsideFootprint(const nlohmann::json& b, const Eigen::Vector2d& p) {
  const double yaw = b["yaw"];
  const Eigen::Vector2d d = p - Eigen::Vector2d(b["x"].get<double>(), b["y"].get<double>());
  const double along = std::abs(d.x() * std::cos(yaw) + d.y() * std::sin(yaw));
  const double across = std::abs(-d.x() * std::sin(yaw) + d.y() * std::cos(yaw));
  return {std::max(0.0, along - 0.5 * b["size"][0].get<double>()),
          std::max(0.0, across - 0.5 * b["size"][1].get<double>())};
}

// The distance between two footprints, 0 where they overlap: for convex outlines that do
// not cross, the nearest points include a corner of one of them.
double FootprintGap(const nlohmann::json& p, const nlohmann::json& q) {
  const auto fp = Footprint(p), fq = Footprint(q);
  auto corner_to = [](const Eigen::Vector2d& x, const nlohmann::json& b) {
    return OutsideFootprint(b, x).norm();
  };
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      const Eigen::Vector2d &a = fp[i], &b = fp[(i + 1) % 4], &c = fq[j], &d = fq[(j + 1) % 4];
      if (cross(a, b, c) * cross(a, b, d) < 0 && cross(c, d, a) * cross(c, d, b) < 0) return 0;
    }
  double gap = 1e9;
  for (const Eigen::Vector2d& x : fp) gap = std::min(gap, corner_to(x, q));
  for (const Eigen::Vector2d& x : fq) gap = std::min(gap, corner_to(x, p));
  return gap;
}

// Clear of its colour: at least this far from every other brick of its colour on the table
// (about 1.3 px here, a seam the image shows).
constexpr double kClearGap = 0.002;  // m
bool ClearOfItsColour(const nlohmann::json& bricks, const nlohmann::json& b) {
  for (const auto& o : bricks) {
    if (o["id"] == b["id"] || o["colour"] != b["colour"] || o.value("in_bin", false)) continue;
    if (FootprintGap(b, o) < kClearGap) return false;
  }
  return true;
}

// Two touching bricks of one colour in line: square to each other and sharing a whole side,
// so that their union is a rectangle but for the gap between them (under kInLine wide). The
// scene generator lays touching bricks of one width end to end in line (ClusterLayout in
// world.cpp), and side by side at random offsets. The 0.4 mm between them is a quarter of a
// pixel of the clutter camera: their seam is all the image has to tell how the union divides
// (a 2x3 and a 2x2 end to end make the same outline in either order). *l, *w: the union's
// sides.
constexpr double kInLine = 0.0005;  // m: a third of a pixel at 1.5 mm a pixel
bool InLine(const nlohmann::json& a, const nlohmann::json& b, double* l, double* w) {
  if (a["colour"] != b["colour"]) return false;
  // Square to each other: yaws equal modulo a quarter turn, within 0.3 deg.
  const double yaw = a["yaw"];
  if (std::abs(std::remainder(b["yaw"].get<double>() - yaw, M_PI / 2)) > 0.005) return false;
  // Both footprints' extents along a's length (u) and across it (v).
  const Eigen::Vector2d ca(a["x"].get<double>(), a["y"].get<double>());
  const Eigen::Vector2d u(std::cos(yaw), std::sin(yaw)), v(-std::sin(yaw), std::cos(yaw));
  double lo[2] = {1e9, 1e9}, hi[2] = {-1e9, -1e9};
  for (const auto* brick : {&a, &b}) {
    for (const Eigen::Vector2d& c : Footprint(*brick)) {
      const double along = (c - ca).dot(u), across = (c - ca).dot(v);
      lo[0] = std::min(lo[0], along), hi[0] = std::max(hi[0], along);
      lo[1] = std::min(lo[1], across), hi[1] = std::max(hi[1], across);
    }
  }
  *l = hi[0] - lo[0], *w = hi[1] - lo[1];
  const double area_a = a["size"][0].get<double>() * a["size"][1].get<double>();
  const double area_b = b["size"][0].get<double>() * b["size"][1].get<double>();
  const double gap = *l * *w - area_a - area_b;
  return gap > -kInLine * std::max(*l, *w) && gap <= kInLine * std::max(*l, *w);
}

// Per visible red or blue brick: whether it is in line with another (InLine), and whether it is
// of an outline pair: in line with another, their union within kInLine of one stocked brick's
// outline. Two 2x2 end to end, or two 1x4 side by side, have a 2x4's outline (15.8 + 0.4 +
// 15.8 mm long against 31.8), its studs and its height: the image barely tells the pair from
// the brick, and a reading of one as the other loses a brick. Each brick is of one outline
// pair at most (the first found, in the truth's order).
struct InLineBricks {
  std::vector<bool> in_line, outline_pair;
};
InLineBricks FindInLine(const nlohmann::json& bricks, const std::vector<FamilyMember>& stocked) {
  InLineBricks out{std::vector<bool>(bricks.size(), false),
                   std::vector<bool>(bricks.size(), false)};
  auto counted = [](const nlohmann::json& b) {
    return (b["colour"] == "red" || b["colour"] == "blue") && b["visible"].get<bool>() &&
           !b.value("in_bin", false);
  };
  for (size_t i = 0; i < bricks.size(); ++i) {
    if (!counted(bricks[i])) continue;
    for (size_t j = i + 1; j < bricks.size(); ++j) {
      double l = 0, w = 0;
      if (!counted(bricks[j]) || !InLine(bricks[i], bricks[j], &l, &w)) continue;
      out.in_line[i] = out.in_line[j] = true;
      if (out.outline_pair[i] || out.outline_pair[j]) continue;
      for (const FamilyMember& m : stocked) {
        const double dl = std::min(std::abs(l - m.length) + std::abs(w - m.width),
                                   std::abs(w - m.length) + std::abs(l - m.width));
        if (dl <= kInLine) out.outline_pair[i] = out.outline_pair[j] = true;
      }
    }
  }
  return out;
}

// Greedy nearest matching of same-colour detections to truth bricks within 12 mm.
void Score(const nlohmann::json& truth, const DetectionResult& result, Tally& t,
           const std::string& tag, const std::vector<FamilyMember>& stocked) {
  const auto& bricks = truth["bricks"];
  const InLineBricks in_line = FindInLine(bricks, stocked);
  const std::vector<bool>& outline_pair = in_line.outline_pair;
  std::vector<bool> used(result.bricks.size(), false);
  std::vector<bool> det_explained(result.bricks.size(), false);
  std::vector<bool> clear_of_colour;
  for (const auto& b : bricks) clear_of_colour.push_back(ClearOfItsColour(bricks, b));
  for (size_t k = 0; k < bricks.size(); ++k) {
    const auto& b = bricks[k];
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
    const bool clear = clear_of_colour[k];
    t.truth_clear += clear;
    t.in_outline_pairs += outline_pair[k];
    t.truth_in_line += in_line.in_line[k];
    if (best < 0) {
      char where[128];
      std::snprintf(where, sizeof where, " %s at %.0f,%.0f (visible %.2f)%s",
                    b.value("size_name", std::string("?")).c_str(), b["u"].get<double>(),
                    b["v"].get<double>(), b.value("visible_fraction", 1.0),
                    outline_pair[k]      ? ", of an outline pair"
                    : in_line.in_line[k] ? ", in line with another"
                                         : "");
      t.misses.push_back(tag + " " + colour + " id " + std::to_string(b["id"].get<int>()) + where);
      continue;
    }
    used[best] = true;
    ++t.matched;
    t.matched_clear += clear;
    t.matched_in_outline_pairs += outline_pair[k];
    t.matched_in_line += in_line.in_line[k];
    if (!in_line.in_line[k]) t.centre_err_not_in_line_m.push_back(best_d);
    t.centre_err_m.push_back(best_d);
    if (clear) t.centre_err_clear_m.push_back(best_d);
    const auto& size = b["size"];
    if (size[0].get<double>() > 1.3 * size[1].get<double>()) {
      double e = std::fmod(std::abs(result.bricks[best].yaw - yaw), M_PI);
      t.yaw_err_rad.push_back(std::min(e, M_PI - e));
      if (clear) t.yaw_err_clear_rad.push_back(std::min(e, M_PI - e));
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
  // The end of a brick that something taller (a hand) hides in part must be flagged: not
  // graspable, perhaps going on under it. Such a flagged detection on the footprint of a brick
  // of its colour is right and not counted (its centre is the visible piece's, not the brick's);
  // a graspable one there is a false positive.
  auto on_hidden_brick = [&](const Brick& d) {
    for (const auto& b : bricks) {
      if (b["colour"] == d.colour && OutsideFootprint(b, d.centre_B.head<2>()).isZero())
        return true;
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
    if (!det_explained[i] && !d.graspable && d.note == kNoteMayContinueHidden &&
        on_hidden_brick(d)) {
      ++t.hidden_flagged;
      continue;
    }
    ++t.detections;
    if (!det_explained[i]) {
      ++t.false_positives;
      // On a brick that touches another of its colour, or within half a stud of one: a tiling
      // of their silhouette.
      constexpr double kOnTouching = 0.004;  // m
      const int before = t.false_on_touching;
      for (size_t k = 0; k < bricks.size(); ++k) {
        const auto& b = bricks[k];
        if (b["colour"] != d.colour || b.value("in_bin", false) || clear_of_colour[k]) continue;
        if (OutsideFootprint(b, d.centre_B.head<2>()).maxCoeff() < kOnTouching) {
          ++t.false_on_touching;
          break;
        }
      }
      char what[160];
      std::snprintf(what, sizeof what, " at %.0f,%.0f (%s%s%s)", d.u, d.v, d.size.c_str(),
                    d.note.empty() ? "" : ", ", d.note.c_str());
      t.misses.push_back(tag + " false " + d.colour + what +
                         (t.false_on_touching > before ? " on bricks touching" : ""));
    }
  }
}

// Regression floors per scene and mode (measured on seeds 5000-5009, then a small margin);
// scenes without one are held to issue 3's targets.
struct Floor {
  double recall = 0.995, precision = 0.995, centre_p95_m = 0.002, yaw_p95_deg = 2.0;
};
Floor FloorFor(const std::string& scene, bool with_depth) {
  // Measured at the outline fit, the depth occlusion test and rows from 10% size error
  // (seeds 5000-5009): clutter recall 0.937, precision 0.957 (0.989 with depth), centre p95
  // 7.8 mm, yaw p95 2.01 deg; lighting recall 0.984, precision 0.955 (0.984 with depth),
  // centre p95 0.57 mm (0.47), yaw p95 2.21 deg. Clutter's centre is set by touching bricks
  // whose silhouette has several tilings (the issue 3 note has the ceiling). With bricks grown
  // in depth, lighting with depth finds all 63 (recall 1.000, precision 1.000), one of them
  // measured from its grown top face: centre p95 0.77 mm. With the dark holes of a blob's
  // deep core filled, lighting finds all 63 from colour alone too (precision 0.956), centre
  // p95 0.47 mm in both modes. With the family narrowed to the scene's stock (no 2x6 in
  // demo3_clutter, so a 2x6 outline is two bricks), clutter recall 0.958, precision 0.989
  // (1.000 with depth), centre p95 3.5 mm.
  // With the pixels the mask's opening took off counted in the outline fit, yaw p95 here went
  // 1.98 -> 0.76 deg (clutter) and 2.12 -> 0.77 (lighting), in both modes, and it meets the
  // issue's 2 deg on every set measured (clutter 0.94-1.94 deg on 16000-21039 and 24000-31079,
  // lighting 0.75-1.17): the target itself is held.
  if (scene == "scenes/demo3_clutter.yaml") return {0.94, with_depth ? 0.98 : 0.97, 0.005, 2.0};
  // With depth, pieces of hidden bricks flagged and shadows flat on the table rejected,
  // lighting reaches the recall and precision on 5000-5009 (1.000 / 1.000) and on
  // unseen 18000-21039 (recall >= 0.9967, precision >= 0.9967); its yaw p95 here is 2.21 deg
  // (50 elongated bricks: the third worst), 1.66-1.96 deg there.
  if (scene == "scenes/lighting.yaml")
    return {with_depth ? 0.995 : 0.99, with_depth ? 0.995 : 0.93, 0.0006, 2.0};
  return {};
}

// The perception config a run of the scene uses: the family narrowed to its sizes.
PerceptionConfig StockedConfig(const std::string& scene) {
  PerceptionConfig config = DefaultPerceptionConfig();
  KeepStockedFamily(
      SceneBrickSizes(LoadSceneSpec((fs::path(BRICKKIT_SOURCE_DIR) / scene).string())), scene,
      &config);
  return config;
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
  for (const std::string& scene : scenes) {
    // As a run configures it (RunSimTrial): the family is the sizes the scene stocks.
    const PerceptionConfig stocked = StockedConfig(scene);
    Perception perception(stocked);
    // Each frame is measured from its colour image alone and with its depth image too (as the
    // controller sees it).
    Tally rgb, rgbd;
    for (int seed : seeds) {
      const std::string stem =
          (dir / (fs::path(scene).stem().string() + "_" + std::to_string(seed))).string();
      const std::string cmd =
          std::string(BRICKKIT_BINARY) + " render --scene " + BRICKKIT_SOURCE_DIR + "/" + scene +
          " --seed " + std::to_string(seed) + " --out " + stem + ".png --depth " + stem +
          ".tiff --truth " + stem + ".json --camera-out " + stem + ".yaml >/dev/null";
      // A kept frame is reused (delete DIR after changing the renderer or a scene).
      if (!keep_env || !fs::exists(stem + ".yaml") || !fs::exists(stem + ".tiff")) {
        const int status = std::system(cmd.c_str());
        ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd;
      }
      const cv::Mat bgr = cv::imread(stem + ".png", cv::IMREAD_COLOR);
      const cv::Mat depth = cv::imread(stem + ".tiff", cv::IMREAD_UNCHANGED);
      ASSERT_EQ(depth.type(), CV_32F) << stem << ".tiff";
      const CameraModel camera = LoadCameraModel(stem + ".yaml");
      std::ifstream in(stem + ".json");
      const nlohmann::json truth = nlohmann::json::parse(in);
      for (Tally* t : {&rgb, &rgbd}) {
        const auto start = std::chrono::steady_clock::now();
        const DetectionResult r = perception.Detect(bgr, &camera, t == &rgbd ? depth : cv::Mat());
        t->detect_ms.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                .count());
        Score(truth, r, *t, scene + ":" + std::to_string(seed), stocked.family);
      }
    }
    for (const Tally* t : {&rgb, &rgbd}) {
      const char* mode = t == &rgb ? "colour" : "colour + depth";
      const double recall = t->truth ? double(t->matched) / t->truth : 1.0;
      const double precision =
          t->detections ? double(t->detections - t->false_positives) / t->detections : 1.0;
      // Also with the flagged pieces of hidden bricks counted as false detections.
      const int all = t->detections + t->hidden_flagged;
      const double strict = all ? double(t->detections - t->false_positives) / all : 1.0;
      std::printf(
          "%s seeds %d..%d, %s: truth %d matched %d detections %d false %d | recall %.4f "
          "precision %.4f | L/T flagged %d | hidden pieces flagged %d (precision %.4f with them "
          "false) | centre p95 %.2f mm | yaw p95 %.2f deg (%zu elongated)\n",
          scene.c_str(), seeds.front(), seeds.back(), mode, t->truth, t->matched, t->detections,
          t->false_positives, recall, precision, t->connected_flagged, t->hidden_flagged, strict,
          1000 * Percentile(t->centre_err_m, 0.95), 180 / M_PI * Percentile(t->yaw_err_rad, 0.95),
          t->yaw_err_rad.size());
      const int touching = t->truth - t->truth_clear;
      std::printf(
          "  clear of their colour (>= %.0f mm from another): truth %d matched %d | recall %.4f | "
          "centre p95 %.2f mm | yaw p95 %.2f deg (%zu elongated); touching one: truth %d "
          "matched %d | recall %.4f; false detections on bricks touching their colour %d, "
          "elsewhere %d\n",
          1000 * kClearGap, t->truth_clear, t->matched_clear,
          t->truth_clear ? double(t->matched_clear) / t->truth_clear : 1.0,
          1000 * Percentile(t->centre_err_clear_m, 0.95),
          180 / M_PI * Percentile(t->yaw_err_clear_rad, 0.95), t->yaw_err_clear_rad.size(),
          touching, t->matched - t->matched_clear,
          touching ? double(t->matched - t->matched_clear) / touching : 1.0, t->false_on_touching,
          t->false_positives - t->false_on_touching);
      // The recall were one brick of each outline pair lost, and the others' recall.
      const int pairs = t->in_outline_pairs / 2;
      std::printf(
          "  outline pairs (two in line with one stocked brick's outline, within %.1f mm): %d, "
          "%d of their %d bricks matched | recall with one of each pair lost %.4f; the other "
          "bricks' recall %.4f\n",
          1000 * kInLine, pairs, t->matched_in_outline_pairs, t->in_outline_pairs,
          t->truth ? double(t->truth - pairs) / t->truth : 1.0,
          t->truth > t->in_outline_pairs
              ? double(t->matched - t->matched_in_outline_pairs) / (t->truth - t->in_outline_pairs)
              : 1.0);
      // The centre's tail is the bricks in line: a reading of a row of two in the other order
      // puts each centre half their difference in length off (4 mm for a 2x3 and a 2x2).
      const int not_in_line = t->truth - t->truth_in_line;
      std::printf(
          "  in line with another of their colour (a whole side shared, within %.1f mm): truth %d "
          "matched %d | recall %.4f; the others: truth %d matched %d | recall %.4f | centre p95 "
          "%.2f mm\n",
          1000 * kInLine, t->truth_in_line, t->matched_in_line,
          t->truth_in_line ? double(t->matched_in_line) / t->truth_in_line : 1.0, not_in_line,
          t->matched - t->matched_in_line,
          not_in_line ? double(t->matched - t->matched_in_line) / not_in_line : 1.0,
          1000 * Percentile(t->centre_err_not_in_line_m, 0.95));
      // BRICKKIT_EVAL_VERBOSE=1 lists every miss and false detection, not only the first 12.
      const size_t listed = std::getenv("BRICKKIT_EVAL_VERBOSE") ? t->misses.size() : 12;
      std::printf("  detect median %.2f ms, p95 %.2f ms per frame\n", Percentile(t->detect_ms, 0.5),
                  Percentile(t->detect_ms, 0.95));
      for (size_t i = 0; i < std::min(t->misses.size(), listed); ++i) {
        std::printf("  %s\n", t->misses[i].c_str());
      }
      // Issue 3's targets: recall and precision >= 0.995, centre p95 <= 2 mm, yaw p95 <= 2
      // deg. Where they are not reached this asserts regression floors: the level measured on
      // the default seeds (5000-5009) with a small margin. Raise them as perception improves.
      const Floor floor = FloorFor(scene, t == &rgbd);
      EXPECT_GE(recall, floor.recall) << scene << ", " << mode;
      EXPECT_GE(precision, floor.precision) << scene << ", " << mode;
      EXPECT_LE(Percentile(t->centre_err_m, 0.95), floor.centre_p95_m) << scene << ", " << mode;
      EXPECT_LE(Percentile(t->yaw_err_rad, 0.95), floor.yaw_p95_deg * M_PI / 180)
          << scene << ", " << mode;
      // The bricks clear of their colour are held to the recall and centre targets
      // in clutter too: on the kept clutter frames 16000-21039 with depth every one of them was
      // found (1197 of 1197), centre p95 0.36-0.43 mm; every miss touched one of its colour.
      // (From colour alone, lighting's shadows and tints miss two in 281 on 16000-16039.)
      const bool lighting_colour = scene == "scenes/lighting.yaml" && t == &rgb;
      const double clear_recall = t->truth_clear ? double(t->matched_clear) / t->truth_clear : 1.0;
      EXPECT_GE(clear_recall, lighting_colour ? 0.99 : 0.995) << scene << ", " << mode;
      EXPECT_LE(Percentile(t->centre_err_clear_m, 0.95), 0.002) << scene << ", " << mode;
      // And the centre target holds on every brick but those in line with another: on the kept
      // clutter frames 16000-21039 and 24000-30079 the others' centre p95 was 0.49-0.68 mm in
      // both modes, against 0.56-4.09 mm for all.
      EXPECT_LE(Percentile(t->centre_err_not_in_line_m, 0.95), 0.002) << scene << ", " << mode;
    }
  }
  if (!keep_env) fs::remove_all(dir);
}

// The bricks in line in a truth list, and its outline pairs: two 2x2 end to end in line, and
// two 1x4 side by side, are a 2x4's outline; a 2x2 and a 2x3 end to end are in line, but a 2x5
// is not stocked; two 2x2 offset by 1.5 mm (a pixel) are not in line, nor two of two colours.
TEST(SimAccuracy, BricksInLineAndOutlinePairs) {
  const std::vector<FamilyMember> stocked = StockedConfig("scenes/demo3_clutter.yaml").family;
  auto brick = [](int id, const char* colour, double l, double w, double x, double y) {
    return nlohmann::json{
        {"id", id}, {"colour", colour}, {"visible", true}, {"size", {l, w, 0.0096}},
        {"x", x},   {"y", y},           {"yaw", 0.3}};
  };
  // Along and across the yaw of 0.3 rad.
  const Eigen::Vector2d u(std::cos(0.3), std::sin(0.3)), v(-std::sin(0.3), std::cos(0.3));
  auto at = [&](double along, double across) { return Eigen::Vector2d(along * u + across * v); };
  const double sq = 0.0158, bar_l = 0.0318, bar_w = 0.0078, three = 0.0238, gap = 0.0004;
  nlohmann::json bricks = nlohmann::json::array();
  auto add = [&](const char* colour, double l, double w, const Eigen::Vector2d& p) {
    bricks.push_back(brick(int(bricks.size()), colour, l, w, 0.4 + p.x(), p.y()));
  };
  add("red", sq, sq, at(0, 0));  // 0, 1: two 2x2 end to end
  add("red", sq, sq, at(sq + gap, 0));
  add("blue", bar_l, bar_w, at(0, 0.1));  // 2, 3: two 1x4 side by side
  add("blue", bar_l, bar_w, at(0, 0.1 + bar_w + gap));
  add("red", sq, sq, at(0, 0.2));  // 4, 5: two 2x2 a pixel out of line
  add("red", sq, sq, at(sq + gap, 0.2 + 0.0015));
  add("blue", sq, sq, at(0, -0.1));  // 6, 7: a 2x2 and a 2x3 end to end
  add("blue", three, sq, at(0.5 * (sq + three) + gap, -0.1));
  add("red", sq, sq, at(0, -0.2));  // 8, 9: two 2x2 of two colours
  add("blue", sq, sq, at(sq + gap, -0.2));
  const InLineBricks found = FindInLine(bricks, stocked);
  const std::vector<bool> outline = {true,  true,  true,  true,  false,
                                     false, false, false, false, false};
  EXPECT_EQ(found.outline_pair, outline);
  // The 2x2 and 2x3 are in line (a 2x5's outline); the pair out of line and the two colours
  // are not.
  const std::vector<bool> in_line = {true,  true, true, true,  false,
                                     false, true, true, false, false};
  EXPECT_EQ(found.in_line, in_line);
}

// One rendered frame with its depth (a fresh render in a temporary folder).
struct Rendered {
  cv::Mat bgr, depth;
  CameraModel camera;
  nlohmann::json truth;
};
Rendered Render(const std::string& scene, int seed) {
  const fs::path dir =
      fs::temp_directory_path() / ("brickkit_render_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string stem = (dir / ("frame_" + std::to_string(seed))).string();
  const std::string cmd = std::string(BRICKKIT_BINARY) + " render --scene " + BRICKKIT_SOURCE_DIR +
                          "/" + scene + " --seed " + std::to_string(seed) + " --out " + stem +
                          ".png --depth " + stem + ".tiff --truth " + stem + ".json --camera-out " +
                          stem + ".yaml >/dev/null";
  const int status = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd;
  Rendered r;
  r.bgr = cv::imread(stem + ".png", cv::IMREAD_COLOR);
  r.depth = cv::imread(stem + ".tiff", cv::IMREAD_UNCHANGED);
  r.camera = LoadCameraModel(stem + ".yaml");
  std::ifstream in(stem + ".json");
  r.truth = nlohmann::json::parse(in);
  fs::remove_all(dir);
  return r;
}

// The frame's first distractor of a kind ("tool", "L", ...) and colour, or nullptr.
const nlohmann::json* DistractorOf(const Rendered& f, const std::string& kind,
                                   const std::string& colour) {
  for (const auto& d : f.truth["distractors"])
    if (d["kind"] == kind && d["colour"] == colour) return &d;
  return nullptr;
}

// Whether a detection lies within tol (m) of its truth brick's centre in B, in x and in y.
void ExpectAtTruth(const Brick& b, const nlohmann::json& truth, double tol) {
  EXPECT_NEAR(b.centre_B.x(), double(truth["x"]), tol);
  EXPECT_NEAR(b.centre_B.y(), double(truth["y"]), tol);
}

// The detections whose image centre is within px of (u, v), of any colour.
long CountNear(const DetectionResult& r, double u, double v, double px) {
  return std::count_if(r.bricks.begin(), r.bricks.end(),
                       [&](const Brick& o) { return std::hypot(o.u - u, o.v - v) < px; });
}

// The truth brick of a colour whose image centre is within 3 px of (u, v), or null.
const nlohmann::json* TruthNear(const Rendered& f, const std::string& colour, double u, double v) {
  for (const auto& t : f.truth["bricks"])
    if (t["colour"] == colour && std::hypot(double(t["u"]) - u, double(t["v"]) - v) < 3) return &t;
  return nullptr;
}

const Brick* Near(const DetectionResult& r, const std::string& colour, double u, double v,
                  double px) {
  for (const Brick& b : r.bricks)
    if (b.colour == colour && std::hypot(b.u - u, b.v - v) < px) return &b;
  return nullptr;
}

// Lighting seed 10057: a forearm lies over a red 2x4 (78% of it seen) and most of a red 2x6
// (22% seen). From colour alone the 2x6's corner reads as a graspable 1x2 a hand's width from
// the brick's centre; in depth the arm is above both: the 2x6's corner is rejected as mostly
// hidden, the 2x4 is noted as partly under something taller (and still measured a 2x4); the
// arm is over one of its ends, where a 2x6 could go on, so it is not graspable.
TEST(SimFrames, ABrickUnderAnArmIsPartlyHiddenInDepth) {
  const Rendered f = Render("scenes/lighting.yaml", 10057);
  ASSERT_EQ(f.depth.type(), CV_32F);
  Perception perception;
  const DetectionResult colour_only = perception.Detect(f.bgr, &f.camera);
  const DetectionResult with_depth = perception.Detect(f.bgr, &f.camera, f.depth);
  const Brick* corner = Near(colour_only, "red", 174, 212, 8);
  ASSERT_NE(corner, nullptr);
  EXPECT_TRUE(corner->graspable);
  EXPECT_EQ(Near(with_depth, "red", 174, 212, 8), nullptr);
  bool rejected = false;
  for (const Rejection& j : with_depth.rejected)
    rejected = rejected ||
               (std::hypot(j.u - 174, j.v - 212) < 8 && j.reason.rfind("mostly hidden", 0) == 0);
  EXPECT_TRUE(rejected);
  const Brick* partly = Near(with_depth, "red", 326, 181, 8);
  ASSERT_NE(partly, nullptr);
  EXPECT_EQ(partly->note, kNoteMayContinueHidden);
  EXPECT_FALSE(partly->graspable);
  EXPECT_EQ(partly->size, "2x4");
  // The bricks in the open are as they were.
  const Brick* open = Near(with_depth, "red", 326, 272, 8);
  ASSERT_NE(open, nullptr);
  EXPECT_TRUE(open->graspable);
  EXPECT_EQ(open->size, "2x4");
}

// Clutter seed 10059: a red tool 12 cm long, its top 19 mm above the table. From colour alone
// its bar shape says tool; in depth it is measured at its own top, narrower, and read as a row
// of three bricks until a top above any flat brick's says it is none.
TEST(SimFrames, ATallRedToolIsNoRowOfBricksInDepth) {
  const Rendered f = Render("scenes/demo3_clutter.yaml", 10059);
  Perception perception;
  const DetectionResult r = perception.Detect(f.bgr, &f.camera, f.depth);
  const nlohmann::json* tool = DistractorOf(f, "tool", "red");
  ASSERT_NE(tool, nullptr);
  const double u = (*tool)["u"], v = (*tool)["v"];
  EXPECT_EQ(Near(r, "red", u, v, 45), nullptr);
  bool rejected = false;
  for (const Rejection& j : r.rejected)
    rejected = rejected || (std::hypot(j.u - u, j.v - v) < 10 &&
                            j.reason.find("no brick lying flat") != std::string::npos);
  EXPECT_TRUE(rejected);
}

// Clutter seed 16006: a red tool 16-26 mm wide, its top 13.9 mm above the table (within a
// flat brick's height and the slack for its studs), its bar the size of a row of three bricks.
// It was read as a 2x4, a 2x6 and a 2x3 in a row, graspable. Its top shows no stud: no bricks,
// from colour alone and with depth. So with the scene's stock (a bar too long for a row of
// three stocked bricks, or in depth too tall), and for seed 16005's blue tool, which from colour
// the cluster fit explained as three 2x4 in a row (the stud test was made on rows only), and for
// fresh seeds 28002, 28032 and 28063's tools, 16-20 mm wide and no row of stocked bricks long,
// which were touching bricks not split, not graspable (the test was made on rows and fits only).
TEST(SimFrames, ASmoothToolIsNoRowOfBricks) {
  struct Case {
    uint64_t seed;
    std::string colour;
    bool stocked;
  };
  for (const Case& c :
       {Case{16006, "red", false}, Case{16006, "red", true}, Case{16005, "blue", true},
        Case{28002, "red", true}, Case{28032, "red", true}, Case{28063, "blue", true}}) {
    const std::string what =
        "seed " + std::to_string(c.seed) + (c.stocked ? ", stocked" : ", whole family");
    const Rendered f = Render("scenes/demo3_clutter.yaml", c.seed);
    const nlohmann::json* tool = DistractorOf(f, "tool", c.colour);
    ASSERT_NE(tool, nullptr) << what << " no longer has the tool: it needs another seed";
    const double u = (*tool)["u"], v = (*tool)["v"];
    Perception perception(c.stocked ? StockedConfig("scenes/demo3_clutter.yaml")
                                    : DefaultPerceptionConfig());
    for (const cv::Mat& depth : {cv::Mat(), f.depth}) {
      const DetectionResult r = perception.Detect(f.bgr, &f.camera, depth);
      EXPECT_EQ(Near(r, c.colour, u, v, 40), nullptr) << what << (depth.empty() ? ", colour" : "");
      bool rejected = false;
      for (const Rejection& j : r.rejected)
        rejected = rejected || (std::hypot(j.u - u, j.v - v) < 10 &&
                                j.reason.find("(a tool?)") != std::string::npos);
      EXPECT_TRUE(rejected) << what << (depth.empty() ? ", colour" : ", depth");
    }
    // The bricks of its colour clear of others of it are each still found, studs and all.
    const DetectionResult r = perception.Detect(f.bgr, &f.camera, f.depth);
    int clear = 0;
    for (const auto& b : f.truth["bricks"]) {
      if (b["colour"] != c.colour || !b["visible"].get<bool>() ||
          !ClearOfItsColour(f.truth["bricks"], b))
        continue;
      ++clear;
      const Brick* found = Near(r, c.colour, b["u"], b["v"], 6);
      ASSERT_NE(found, nullptr) << what << ": " << b["size_name"] << " at " << b["u"] << ", "
                                << b["v"];
      EXPECT_TRUE(found->graspable);
    }
    EXPECT_GE(clear, 1) << what;
  }
}

// Clutter seed 19031: a blue L of two 2x4 (one across the other's end) is tiled exactly by a
// 2x6 and a 2x2, and was fitted as that cluster: two graspable bricks on a connected shape.
// Fitted bricks that make an L or T are one connected shape, as split parts that do are. So
// with the scene's stock (no 2x6), where the L is tiled by three bricks (a 2x4 or two 2x3
// along the bar, a 2x2 beside its end): seed 16013's blue L, and 19031's.
TEST(SimFrames, AnLFittedAsABarAndASquareIsOneConnectedShape) {
  struct Case {
    uint64_t seed;
    bool stocked;
  };
  for (const Case& c : {Case{19031, false}, Case{19031, true}, Case{16013, true}}) {
    const Rendered f = Render("scenes/demo3_clutter.yaml", c.seed);
    const nlohmann::json* shape = DistractorOf(f, "L", "blue");
    ASSERT_NE(shape, nullptr) << "seed " << c.seed << " no longer has the L: it needs another";
    const double u = (*shape)["u"], v = (*shape)["v"];
    Perception perception(c.stocked ? StockedConfig("scenes/demo3_clutter.yaml")
                                    : DefaultPerceptionConfig());
    for (const cv::Mat& depth : {cv::Mat(), f.depth}) {
      const std::string what = "seed " + std::to_string(c.seed) + (c.stocked ? ", stocked" : "") +
                               (depth.empty() ? ", colour" : ", depth");
      const DetectionResult r = perception.Detect(f.bgr, &f.camera, depth);
      int flagged = 0;
      for (const Brick& b : r.bricks) {
        if (b.colour != "blue" || std::hypot(b.u - u, b.v - v) > 25) continue;
        EXPECT_FALSE(b.graspable) << what << ": " << b.size << " " << b.note;
        flagged += b.note.rfind("connected shape", 0) == 0;
      }
      EXPECT_EQ(flagged, 1) << what;
    }
  }
}

// Clutter seed 20015, in shadow: a red 2x4 and a 2x3 end to end, a 2x2 beside the 2x3 short
// of its end. The outline is a bar with a square of its width beside its end, as an L's cut at
// its inner corner is; but no two family bricks at right angles make it (along the bar, less
// the square, is 2 x 5 studs), so it is bricks sharing a yaw: the 2x2 fitted at its place, the
// bar a row of a 2x4 and a 2x3 (at one sample a pixel its seam does not show which is where:
// it is read the other way round). It was one connected shape, not graspable.
TEST(SimFrames, ABarAndASquareNoTwoBricksMakeAreBricks) {
  const Rendered f = Render("scenes/demo3_clutter.yaml", 20015);
  std::map<std::string, const nlohmann::json*> truth;  // ids 0-2: the cluster
  for (const auto& t : f.truth["bricks"])
    if (t["colour"] == "red" && t["id"].get<int>() <= 2) truth[t["size_name"]] = &t;
  ASSERT_EQ(truth.size(), 3u)
      << "the scene no longer has the cluster: this test needs another seed";
  Perception perception(StockedConfig("scenes/demo3_clutter.yaml"));
  for (const cv::Mat& depth : {cv::Mat(), f.depth}) {
    const std::string what = depth.empty() ? "colour" : "depth";
    const DetectionResult r = perception.Detect(f.bgr, &f.camera, depth);
    const Brick* square = Near(r, "red", (*truth["2x2"])["u"], (*truth["2x2"])["v"], 4);
    ASSERT_NE(square, nullptr) << what;
    EXPECT_EQ(square->size, "2x2") << what;
    EXPECT_TRUE(square->graspable) << what;
    ExpectAtTruth(*square, *truth["2x2"], 0.002);
    std::multiset<std::string> bar;
    for (const Brick& b : r.bricks) {
      if (&b == square || b.colour != "red") continue;
      for (const char* size : {"2x4", "2x3"}) {
        if (std::hypot(b.u - double((*truth[size])["u"]), b.v - double((*truth[size])["v"])) < 4) {
          bar.insert(b.size);
          EXPECT_TRUE(b.graspable) << what << ": " << b.size << " " << b.note;
          break;
        }
      }
    }
    EXPECT_EQ(bar, (std::multiset<std::string>{"2x3", "2x4"})) << what;
  }
}

// Clutter seed 18021: a blue 2x3 end to end with two 1x4 side by side, fitted as that
// cluster. Measured alone, each brick's outline is only its share of the blob's (the seams
// are no edges there): the 2x3's yaw was 3.1 deg off, the 1x4s' 0.4. The bricks of a fitted
// cluster share their yaw, and now each is given the cluster's (ShareTheClustersYaw).
TEST(SimFrames, TheBricksOfAFittedClusterShareItsYaw) {
  const Rendered f = Render("scenes/demo3_clutter.yaml", 18021);
  Perception perception(StockedConfig("scenes/demo3_clutter.yaml"));
  for (const cv::Mat& depth : {cv::Mat(), f.depth}) {
    const std::string what = depth.empty() ? "colour" : "depth";
    const DetectionResult r = perception.Detect(f.bgr, &f.camera, depth);
    std::vector<const Brick*> fitted;
    for (const auto& t : f.truth["bricks"]) {
      const int id = t["id"];
      if (t["colour"] != "blue" || id < 4 || id > 6) continue;  // the cluster
      const Brick* b = Near(r, "blue", t["u"], t["v"], 6);
      ASSERT_NE(b, nullptr) << what << ": " << t["size_name"] << " id " << id;
      EXPECT_EQ(b->size, t["size_name"]) << what << ": id " << id;
      EXPECT_EQ(b->note, "fitted cluster") << what << ": id " << id;
      const double err = std::remainder(b->yaw - double(t["yaw"]), M_PI);
      EXPECT_LT(std::abs(err), 1.0 * M_PI / 180) << what << ": " << b->size << " id " << id;
      fitted.push_back(b);
    }
    ASSERT_EQ(fitted.size(), 3u) << "the scene no longer has the cluster: it needs another seed";
    for (const Brick* b : fitted)
      EXPECT_NEAR(std::remainder(b->yaw - fitted[0]->yaw, M_PI), 0.0, 1e-9) << what;
  }
}

// Each of a clutter frame's bricks `ids` of `colour` is found at its place (2 mm), of its
// size and graspable, from colour and with depth; with `note`, so noted.
void ExpectBricksFound(uint64_t seed, const std::string& colour, const std::vector<int>& ids,
                       const std::string& note = "") {
  const Rendered f = Render("scenes/demo3_clutter.yaml", seed);
  Perception perception(StockedConfig("scenes/demo3_clutter.yaml"));
  for (const cv::Mat& depth : {cv::Mat(), f.depth}) {
    const std::string what =
        std::to_string(seed) + (depth.empty() ? " colour" : " depth") + ": id ";
    const DetectionResult r = perception.Detect(f.bgr, &f.camera, depth);
    int found = 0;
    for (const auto& t : f.truth["bricks"]) {
      const int id = t["id"];
      if (t["colour"] != colour || std::find(ids.begin(), ids.end(), id) == ids.end()) continue;
      ++found;
      const Brick* b = Near(r, colour, t["u"], t["v"], 2);
      ASSERT_NE(b, nullptr) << what << id;
      EXPECT_EQ(b->size, t["size_name"]) << what << id;
      EXPECT_TRUE(b->graspable) << what << id;
      if (!note.empty()) {
        EXPECT_EQ(b->note, note) << what << id;
      }
      EXPECT_LT((b->centre_B.head<2>() - Eigen::Vector2d(t["x"], t["y"])).norm(), 0.002)
          << what << id;
    }
    ASSERT_EQ(found, int(ids.size()))
        << "the scene no longer has them: the test needs another seed";
  }
}

// Two bricks side by side, offset along their seam, read as one larger brick: clutter 25059's
// two blue 2x2 3.7 mm apart along it, read as one 2x4 turned 10 deg from them; 25011's two red
// 1x4 4.9 mm apart, and 25005's red 2x3 and 2x2, read as a 2x4; 17002's red and 19016's blue
// 2x2 pairs, 5.1 and 3.7 mm apart, whose fits leave 12.7% and 13.9% of them unexplained. Each
// is fitted as its two bricks, graspable, at its place.
TEST(SimFrames, TwoBricksOffsetAlongTheirSeamAreReadAsTwo) {
  ExpectBricksFound(25059, "blue", {6, 7});
  ExpectBricksFound(25011, "red", {2, 3});
  ExpectBricksFound(25005, "red", {0, 1});
  ExpectBricksFound(17002, "red", {3, 4});
  ExpectBricksFound(19016, "blue", {6, 7});
}

// Two equal bricks side by side, offset along their seam by a pixel or two, read as one 2x4:
// the whole-pixel cluster fit does not tell them from it, and their outline is fitted as the
// 2x4 and as the pair at sub-pixel offsets (FindOffsetPair). Clutter 20031's red 2x2, 2.0 mm
// apart along the seam (1.3 px); 28074's red 1x4, 3.8 mm; 30009's blue 1x4, 3.7 mm, beside a
// 2x2 (a fitted cluster of a 2x4 and the 2x2). Each is found, of its size and at its place.
TEST(SimFrames, TwoBricksOffsetByAPixelAlongTheirSeamAreReadAsTwo) {
  ExpectBricksFound(20031, "red", {0, 1});
  ExpectBricksFound(28074, "red", {1, 3});
  ExpectBricksFound(30009, "blue", {4, 5, 6});
}

// Clusters with a 1x4, whose image is a pixel or two wider than the 5 px it is searched as,
// fitted once more with the narrow bricks a pixel wider: clutter 21003's blue 2x3, 1x4 and
// 2x2 end to end, 25008's two blue 1x4 end to end beside a 2x4 (read as the 2x4 and a 60 x 8
// mm part that matched no brick), 17020's two red 1x4 side by side, offset along their seam,
// beside a 2x4; 26043's two red 1x4 side by side beside a 2x4, whose fit overlaps the two by
// a column (with depth the second was measured 5 mm wide while the first took the column).
// Each brick is found, graspable, at its place.
TEST(SimFrames, ClustersWithANarrowBrickAreFitted) {
  ExpectBricksFound(21003, "blue", {5, 6, 8});
  ExpectBricksFound(25008, "blue", {5, 6, 7});
  ExpectBricksFound(17020, "red", {0, 1, 2});
  ExpectBricksFound(26043, "red", {0, 1, 2});
}

// Two 1x4 end to end, turned near 45 deg from the pixel grid: their image is a staircase one
// pixel deep along its sides and ends, which the colour mask's opening takes off, and the
// outline fit measured the row 2.2 px (3.4 mm) short of its 64.4 mm, more than the rows' size
// tolerance allows with depth: clutter 26040's blue pair, 25066's beside a 2x2, were "no
// brick". Each brick is found, of its size and at its place, from colour and with depth.
TEST(SimFrames, ThinRowsTurnedFromThePixelGridAreMeasuredWhole) {
  ExpectBricksFound(26040, "blue", {5, 9});
  ExpectBricksFound(25066, "blue", {7, 8});
}

// Three 1x4 end to end (clutter 28016's blue three at 46 deg), 12.4 times as long as wide: a
// wider part that long is a tool, and this one was rejected as too elongated; allowed that,
// as no bricks, its eroded top a line along the studs' middles that shows no stud. Each brick
// is found, of its size and at its place, from colour and with depth.
TEST(SimFrames, ARowOfThreeBricksOneStudWideIsSplit) {
  ExpectBricksFound(28016, "blue", {5, 6, 7});
}

// Clutter seed 101: two blue 2x4 lie side by side, a 32 x 32 mm square that is two 2x4, four
// 2x2 or a 2x4 and two 2x2. Too ragged to be split by size and matching no brick, it was
// rejected as no brick, so the controller could not push it apart. It is reported as touching
// bricks, not graspable.
TEST(SimFrames, TwoBricksSideBySideAreTouchingBricksNotNoBrick) {
  const Rendered f = Render("scenes/demo3_clutter.yaml", 101);
  std::vector<const nlohmann::json*> pair;
  for (const auto& b : f.truth["bricks"])
    if (b["colour"] == "blue" && std::hypot(double(b["u"]) - 279, double(b["v"]) - 220) < 10)
      pair.push_back(&b);
  ASSERT_EQ(pair.size(), 2u) << "the scene no longer has the pair: this test needs another seed";
  Perception perception;
  const DetectionResult r = perception.Detect(f.bgr, &f.camera, f.depth);
  const Brick* blob = Near(r, "blue", 279, 220, 8);
  ASSERT_NE(blob, nullptr);
  EXPECT_FALSE(blob->graspable);
  EXPECT_EQ(blob->note.rfind("touching bricks not split", 0), 0u) << blob->note;
  for (const Rejection& j : r.rejected)
    EXPECT_FALSE(j.colour == "blue" && std::hypot(j.u - 279, j.v - 220) < 10) << j.reason;
}

// A brick whose colour holds only in its middle (a dim light on a real camera: lighting seed
// 13022's blue 2x2 did so until dark holes were filled, and no kept frame does now) is grown
// to its top in depth. Made here from lighting seed 14003's blue 2x2 in the open: its outer
// 3 px are painted the table's colour beside it, so that its colour matches no brick; its
// top face in depth is the whole 2x2's.
TEST(SimFrames, ABrickPaleAtItsEdgesIsGrownToItsTopInDepth) {
  Rendered f = Render("scenes/lighting.yaml", 14003);
  const nlohmann::json* truth = TruthNear(f, "blue", 244, 180);
  ASSERT_NE(truth, nullptr) << "the scene no longer has the brick: this test needs another seed";
  Perception perception;
  const DetectionResult before = perception.Detect(f.bgr, &f.camera, f.depth);
  const Brick* whole = Near(before, "blue", 244, 180, 6);
  ASSERT_NE(whole, nullptr);
  ASSERT_EQ(whole->size, "2x2");
  ASSERT_TRUE(whole->note.empty()) << whole->note;
  // The brick's outline in the image, and its rim: the outline less its 7 x 7 erosion.
  cv::Mat outline = cv::Mat::zeros(f.bgr.size(), CV_8U), inner;
  std::vector<cv::Point> corners;
  for (const Eigen::Vector2d& c : whole->corners_px)
    corners.emplace_back(int(std::lround(c.x())), int(std::lround(c.y())));
  cv::fillConvexPoly(outline, corners, 255);
  cv::dilate(outline, outline, cv::Mat());
  cv::erode(outline, inner, cv::Mat::ones(7, 7, CV_8U));
  const cv::Vec3b table = f.bgr.at<cv::Vec3b>(180, 274);
  f.bgr.setTo(cv::Scalar(table[0], table[1], table[2]), outline & ~inner);
  EXPECT_EQ(Near(perception.Detect(f.bgr, &f.camera, cv::Mat()), "blue", 244, 180, 6), nullptr)
      << "from its colour alone the pale-edged brick should match no brick";
  const DetectionResult r = perception.Detect(f.bgr, &f.camera, f.depth);
  const Brick* b = Near(r, "blue", 244, 180, 6);
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(b->note, "grown in depth");
  EXPECT_EQ(b->size, "2x2");
  EXPECT_TRUE(b->graspable);
  // Grown to its top face alone, without the side faces a colour blob holds and the
  // measurement takes off: up to 3 mm short (13.5 x 12.9 mm).
  EXPECT_NEAR(b->length, 0.0158, 0.003);
  EXPECT_NEAR(b->width, 0.0158, 0.003);
  ExpectAtTruth(*b, *truth, 0.001);
  EXPECT_EQ(CountNear(r, 244, 180, 15), 1);
}

// A brick mostly ringed by something taller in depth was rejected as mostly hidden, as a
// piece of a brick under an arm is. Where no longer brick of the family could go on under the
// taller thing past any side, it is whole, and kept, graspable, where it is:
// - lighting seed 14030: a red 2x6 (the family's largest) along a forearm, wholly seen, 38%
//   of its ring above it;
// - lighting seed 20033: a blue 2x3, 89% seen, a long side along a forearm's edge (no brick
//   has a 2x3's length across it).
TEST(SimFrames, ABrickMostlyRingedByAnArmIsKeptWhenNoLongerOneCouldGoOn) {
  struct Case {
    int seed;
    const char* colour;
    double u, v;
    const char* size;
  };
  for (const Case& c :
       {Case{14030, "red", 187, 320, "2x6"}, Case{20033, "blue", 289, 143, "2x3"}}) {
    SCOPED_TRACE("lighting seed " + std::to_string(c.seed));
    const Rendered f = Render("scenes/lighting.yaml", c.seed);
    const nlohmann::json* truth = TruthNear(f, c.colour, c.u, c.v);
    ASSERT_NE(truth, nullptr) << "the scene no longer has the brick: this test needs another seed";
    Perception perception;
    const DetectionResult r = perception.Detect(f.bgr, &f.camera, f.depth);
    const Brick* b = Near(r, c.colour, c.u, c.v, 6);
    ASSERT_NE(b, nullptr);
    EXPECT_EQ(b->size, c.size);
    EXPECT_TRUE(b->graspable);
    EXPECT_EQ(b->note.rfind("partly beside or under", 0), 0u) << b->note;
    ExpectAtTruth(*b, *truth, 0.002);
  }
}

// Lighting seed 16000: a hand lies over two thirds of a red 2x6. The third seen beside it
// measures as a 2x2, 15 mm from the 2x6's centre. From colour alone it is a graspable 2x2; in
// depth the hand is above one end of it, where a longer brick could go on: it is reported,
// not graspable, and noted so that the controller neither grasps nor pushes it.
TEST(SimFrames, TheVisibleEndOfABrickUnderAHandIsNotGraspable) {
  const Rendered f = Render("scenes/lighting.yaml", 16000);
  const nlohmann::json* hidden = TruthNear(f, "red", 133.7, 262.2);
  ASSERT_NE(hidden, nullptr) << "the scene no longer has the brick: this test needs another seed";
  ASSERT_EQ((*hidden)["size_name"], "2x6");
  ASSERT_LT(double((*hidden)["visible_fraction"]), 0.5);
  Perception perception;
  const DetectionResult colour_only = perception.Detect(f.bgr, &f.camera, cv::Mat());
  const Brick* seen = Near(colour_only, "red", 134, 272, 8);
  ASSERT_NE(seen, nullptr);
  EXPECT_TRUE(seen->graspable);
  const DetectionResult r = perception.Detect(f.bgr, &f.camera, f.depth);
  const Brick* piece = Near(r, "red", 134, 272, 8);
  ASSERT_NE(piece, nullptr);
  EXPECT_FALSE(piece->graspable);
  EXPECT_EQ(piece->note, kNoteMayContinueHidden);
  EXPECT_GT(std::hypot(piece->centre_B.x() - double((*hidden)["x"]),
                       piece->centre_B.y() - double((*hidden)["y"])),
            0.010);
  // The bricks in the open are graspable as before.
  for (const Brick& b : r.bricks) {
    if (&b == piece) continue;
    EXPECT_TRUE(b.graspable) << b.colour << " at " << b.u << "," << b.v;
  }
}

// Lighting seed 19027: under a warm light the table's white balance turns the pole's and the
// arm's crossed shadows blue enough to pass for bricks (no blue brick lies there). From colour
// alone they are detections; in depth their top is the table's, and they are rejected so.
TEST(SimFrames, AShadowTintedABricksColourIsFlatOnTheTableInDepth) {
  const Rendered f = Render("scenes/lighting.yaml", 19027);
  auto in_shadow = [](double u, double v) { return u > 240 && u < 320 && v < 100; };
  for (const auto& t : f.truth["bricks"])
    ASSERT_FALSE(t["colour"] == "blue" && in_shadow(t["u"], t["v"])) << "a blue brick lies there";
  Perception perception;
  const DetectionResult colour_only = perception.Detect(f.bgr, &f.camera);
  EXPECT_TRUE(
      std::any_of(colour_only.bricks.begin(), colour_only.bricks.end(),
                  [&](const Brick& b) { return b.colour == "blue" && in_shadow(b.u, b.v); }))
      << "the shadows no longer read blue: this test needs another seed";
  const DetectionResult r = perception.Detect(f.bgr, &f.camera, f.depth);
  for (const Brick& b : r.bricks)
    EXPECT_FALSE(b.colour == "blue" && in_shadow(b.u, b.v))
        << b.size << " at " << b.u << "," << b.v;
  EXPECT_TRUE(std::any_of(r.rejected.begin(), r.rejected.end(), [&](const Rejection& j) {
    return j.colour == "blue" && in_shadow(j.u, j.v) && j.reason.rfind("flat on the table", 0) == 0;
  }));
  // The bricks are all found as before.
  for (const auto& t : f.truth["bricks"]) {
    if (!t["visible"].get<bool>()) continue;
    EXPECT_NE(Near(r, t["colour"], t["u"], t["v"], 6), nullptr) << t["colour"] << " id " << t["id"];
  }
}

// Lighting seed 14009: a warm light, so the table's white balance turns the arm's grey
// shadow bands pale blue (chroma 11 deg, blue's floor is 10). A blue 2x4 half in one band and
// a blue 2x3 wholly in another were in the bands' blobs, rejected whole as tinted shadows;
// the saturated pixels of such a blob are measured as blobs of their own. From colour alone.
TEST(SimFrames, BlueBricksInsideATintedShadowAreFound) {
  const Rendered f = Render("scenes/lighting.yaml", 14009);
  Perception perception;
  const DetectionResult r = perception.Detect(f.bgr, &f.camera, cv::Mat());
  EXPECT_TRUE(std::any_of(r.rejected.begin(), r.rejected.end(), [](const Rejection& x) {
    return x.colour == "blue" && x.reason.rfind("too grey", 0) == 0;
  })) << "no tinted shadow is left in the frame: this test needs another seed";
  struct Expected {
    double u, v;
    const char* size;
  };
  for (const Expected& e : {Expected{280, 218, "2x4"}, Expected{233, 317, "2x3"}}) {
    const nlohmann::json* truth = TruthNear(f, "blue", e.u, e.v);
    ASSERT_NE(truth, nullptr) << "the scene no longer has the brick at " << e.u << "," << e.v;
    const Brick* b = Near(r, "blue", e.u, e.v, 6);
    ASSERT_NE(b, nullptr) << e.size << " at " << e.u << "," << e.v;
    EXPECT_EQ(b->size, e.size);
    EXPECT_TRUE(b->graspable);
    ExpectAtTruth(*b, *truth, 0.002);
  }
}

// Lighting seed 25013: a warm light's balance turns the arm's shadow band blue, and a blue 2x3
// and a blue 2x6 at its edge are one blob with it (in depth it was rejected whole as flat on
// the table). That blob is mostly pale, larger than bricks: its deeply coloured pieces are read
// alone. Both bricks are found, graspable, of their sizes, from colour and with depth.
TEST(SimFrames, BricksInAShadowOfTheirColourAreReadApartFromIt) {
  const Rendered f = Render("scenes/lighting.yaml", 25013);
  Perception perception(StockedConfig("scenes/lighting.yaml"));
  for (const cv::Mat& depth : {cv::Mat(), f.depth}) {
    const std::string what = depth.empty() ? "colour" : "depth";
    const DetectionResult r = perception.Detect(f.bgr, &f.camera, depth);
    EXPECT_TRUE(std::any_of(r.rejected.begin(), r.rejected.end(),
                            [](const Rejection& j) {
                              return j.colour == "blue" && j.area_px > 2000 &&
                                     j.reason.rfind("mostly pale", 0) == 0;
                            }))
        << what << ": no pale band of blue is left in the frame: this test needs another seed";
    for (const auto& [u, v] : {std::pair{408.0, 146.0}, std::pair{447.0, 283.0}}) {
      const nlohmann::json* truth = TruthNear(f, "blue", u, v);
      ASSERT_NE(truth, nullptr) << "the scene no longer has the brick at " << u << "," << v;
      const Brick* b = Near(r, "blue", u, v, 6);
      ASSERT_NE(b, nullptr) << what << ": " << (*truth)["size_name"] << " at " << u << "," << v;
      EXPECT_EQ(b->size, (*truth)["size_name"]) << what;
      EXPECT_TRUE(b->graspable) << what << ": " << b->note;
      ExpectAtTruth(*b, *truth, 0.002);
    }
  }
}

// Lighting seeds 25046 and 25074: two thirds of a 2x2 seen beside a forearm. With the scene's
// stock (no 1x2) the piece matches no size, and was rejected: the controller did not know a
// brick was there. Something taller lies along its outline in depth: it is reported as the
// piece of a hidden brick, not graspable.
TEST(SimFrames, APieceOfABrickBesideAnArmThatMatchesNoSizeIsAHiddenPiece) {
  for (const uint64_t seed : {25046, 25074}) {
    const Rendered f = Render("scenes/lighting.yaml", seed);
    const nlohmann::json* truth = nullptr;
    for (const auto& t : f.truth["bricks"])
      if (t["size_name"] == "2x2" && t.value("visible_fraction", 1.0) < 0.8 && t["visible"])
        truth = &t;
    ASSERT_NE(truth, nullptr) << "seed " << seed << " has no partly seen 2x2: it needs another";
    Perception perception(StockedConfig("scenes/lighting.yaml"));
    const DetectionResult r = perception.Detect(f.bgr, &f.camera, f.depth);
    const Brick* b = nullptr;
    for (const Brick& d : r.bricks)
      if (d.colour == (*truth)["colour"] &&
          std::hypot(d.centre_B.x() - double((*truth)["x"]),
                     d.centre_B.y() - double((*truth)["y"])) < 0.012)
        b = &d;
    ASSERT_NE(b, nullptr) << "seed " << seed;
    EXPECT_FALSE(b->graspable) << "seed " << seed;
    EXPECT_EQ(b->note, kNoteMayContinueHidden) << "seed " << seed;
  }
}

// Lighting seed 14003: the stud shadows of a blue 2x4 are too dark for the colour table to
// tell their hue; they left a diagonal line of holes across it, and the 3 x 3 opening cut it
// there into a 2x3 and a sliver read as a 1x2. Filled as dark holes of the blob's deep core,
// they leave the 2x4 whole. From colour alone.
TEST(SimFrames, StudShadowsDoNotCutABrick) {
  const Rendered f = Render("scenes/lighting.yaml", 14003);
  const nlohmann::json* truth = TruthNear(f, "blue", 242, 220);
  ASSERT_NE(truth, nullptr) << "the scene no longer has the brick: this test needs another seed";
  Perception perception;
  const DetectionResult r = perception.Detect(f.bgr, &f.camera, cv::Mat());
  const Brick* b = Near(r, "blue", 242, 220, 6);
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(b->size, "2x4");
  EXPECT_NEAR(b->length, 0.0318, 0.0015);
  ExpectAtTruth(*b, *truth, 0.001);
  EXPECT_EQ(CountNear(r, 242, 220, 15), 1);
}

}  // namespace
}  // namespace brickkit
