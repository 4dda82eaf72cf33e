// brickkit replay: today's perception, target choice and pick planning on a recording.
#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "brickkit/errors.hpp"
#include "brickkit/paths.hpp"
#include "brickkit/recording.hpp"
#include "brickkit/trial.hpp"
#include "control/json_place.hpp"

namespace brickkit {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// How far a value may move before it counts as a different decision. Perception on the same
// pixels gives the same numbers; these only absorb the JSON round trip.
constexpr double kPixelTol = 0.05;   // px
constexpr double kMetreTol = 1e-4;   // m
constexpr double kAngleTol = 1e-3;   // rad
constexpr double kScoreTol = 1e-3;   // score in [0, 1]
constexpr double kSecondTol = 1e-3;  // s, a plan segment's duration

std::vector<json> ReadLines(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file + ": cannot read (missing: not a whole recording?)");
  std::vector<json> lines;
  std::string text;
  for (int n = 1; std::getline(in, text); ++n) {
    try {
      lines.push_back(json::parse(text));
    } catch (const json::exception&) {
      throw InputError(file + ":" + std::to_string(n) + ": malformed JSON line");
    }
  }
  return lines;
}

double AngleDiff(double a, double b) {  // modulo pi
  const double d = std::fmod(std::abs(a - b), M_PI);
  return std::min(d, M_PI - d);
}

json Brief(const Brick& b) {
  json j = {{"colour", b.colour}, {"size", b.size}, {"u", b.u}, {"v", b.v}, {"score", b.score}};
  if (b.has_pose) j["x"] = b.centre_B.x(), j["y"] = b.centre_B.y(), j["z"] = b.centre_B.z();
  return j;
}

// Whether a recorded brick (JSON) is the brick today's perception reports.
bool SameBrick(const json& r, const Brick& b, const JsonPlace& w) {
  if (w.String(r, "colour") != b.colour || w.String(r, "size") != b.size) return false;
  if (w.Field(r, "graspable").get<bool>() != b.graspable) return false;
  if (std::abs(w.Number(r, "u") - b.u) > kPixelTol || std::abs(w.Number(r, "v") - b.v) > kPixelTol)
    return false;
  if (std::abs(w.Number(r, "score") - b.score) > kScoreTol) return false;
  if (r.contains("x") != b.has_pose) return false;
  if (!b.has_pose) return true;
  return std::abs(w.Number(r, "x") - b.centre_B.x()) <= kMetreTol &&
         std::abs(w.Number(r, "y") - b.centre_B.y()) <= kMetreTol &&
         std::abs(w.Number(r, "z") - b.centre_B.z()) <= kMetreTol &&
         AngleDiff(w.Number(r, "yaw"), b.yaw) <= kAngleTol;
}

json TargetBrief(const Target& t) {
  json j = Brief(t.brick);
  j["grasp_yaw"] = t.yaw, j["opening"] = t.opening, j["clear"] = t.clear;
  return j;
}

json RecordedTargetBrief(const json& r, const JsonPlace& w) {
  json j = {{"colour", w.String(r, "colour")},
            {"size", w.String(r, "size")},
            {"u", w.Number(r, "u")},
            {"v", w.Number(r, "v")},
            {"score", w.Number(r, "score")},
            {"grasp_yaw", w.Number(r, "grasp_yaw")},
            {"opening", w.Number(r, "opening")},
            {"clear", w.Field(r, "clear")}};
  for (const char* k : {"x", "y", "z"})
    if (r.contains(k)) j[k] = w.Number(r, k);
  return j;
}

bool SameTarget(const json& r, const Target& t, const JsonPlace& w) {
  return SameBrick(r, t.brick, w) && AngleDiff(w.Number(r, "grasp_yaw"), t.yaw) <= kAngleTol &&
         std::abs(w.Number(r, "opening") - t.opening) <= kMetreTol &&
         w.Field(r, "clear").get<bool>() == t.clear;
}

struct LoadedFrame {
  Frame frame;
  std::string tag;
  JointVector q;
  json detections;  // null for hazard-only frames
};

LoadedFrame LoadFrame(const std::string& dir, const json& line, const JsonPlace& w,
                      const CameraModel& camera) {
  LoadedFrame f;
  f.tag = w.String(line, "tag");
  f.q = w.Vector(line, "q", kChainDof);
  f.frame.timestamp_s = w.Number(line, "timestamp_s");
  f.frame.camera = camera;
  if (line.contains("camera"))
    f.frame.camera = LoadCameraModel(dir + "/" + w.String(line, "camera"));
  const std::string bgr = dir + "/" + w.String(line, "bgr");
  if (!fs::exists(bgr)) throw InputError(bgr + ": missing frame image (named at " + w.str() + ")");
  f.frame.bgr = cv::imread(bgr, cv::IMREAD_UNCHANGED);
  if (f.frame.bgr.type() != CV_8UC3) throw InputError(bgr + ": not an 8-bit BGR image");
  const json& depth = w.Field(line, "depth");
  if (!depth.is_null()) {
    if (!depth.is_string()) w.Fail("field 'depth' is not a file name");
    const std::string file = dir + "/" + depth.get<std::string>();
    if (!fs::exists(file))
      throw InputError(file + ": missing depth image (named at " + w.str() + ")");
    f.frame.depth = cv::imread(file, cv::IMREAD_UNCHANGED);
    if (f.frame.depth.type() != CV_32FC1) throw InputError(file + ": not 32-bit float depth");
    if (f.frame.depth.size() != f.frame.bgr.size())
      throw InputError(file + ": not the size of " + bgr);
  }
  if (f.frame.bgr.cols != f.frame.camera.width || f.frame.bgr.rows != f.frame.camera.height)
    throw InputError(bgr + ": " + std::to_string(f.frame.bgr.cols) + " x " +
                     std::to_string(f.frame.bgr.rows) + ", the camera file says " +
                     std::to_string(f.frame.camera.width) + " x " +
                     std::to_string(f.frame.camera.height));
  if (line.contains("detections")) f.detections = line["detections"];
  return f;
}

}  // namespace

json ReplayRecording(const std::string& dir_in, const ReplayOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string dir = dir_in;
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  if (!fs::is_directory(dir)) throw InputError(dir + ": no such recording (not a folder)");
  const JsonPlace mw{dir + "/manifest.json"};
  json manifest;
  {
    std::ifstream in(mw.file);
    if (!in) mw.Fail("missing: not a whole recording");
    try {
      manifest = json::parse(in);
    } catch (const json::exception&) {
      mw.Fail("malformed JSON (truncated?)");
    }
  }
  if (mw.String(manifest, "format") != "brickkit-recording")
    mw.Fail("field 'format' is not brickkit-recording");
  if (mw.Number(manifest, "version") != 1) mw.Fail("field 'version': only version 1 is known");
  const int frame_count = static_cast<int>(mw.Number(manifest, "frames"));
  const int decision_count = static_cast<int>(mw.Number(manifest, "decisions"));
  const CellConfig recorded_cell = CellFromJson(mw.Field(manifest, "cell"), mw.file + ": cell");
  const bool cobot = mw.Field(manifest, "cobot").get<bool>();
  const std::string backend = mw.String(manifest, "backend");

  // Today's cell: the recorded one, or the given limits and behaviour on the recorded layout.
  CellConfig cell = recorded_cell;
  if (options.cell) {
    cell = *options.cell;
    cell.fence_min = recorded_cell.fence_min, cell.fence_max = recorded_cell.fence_max;
    cell.bin_centre = recorded_cell.bin_centre;
    cell.bin_inner_half = recorded_cell.bin_inner_half;
    cell.bin_floor_z = recorded_cell.bin_floor_z, cell.home_q = recorded_cell.home_q;
    cell.bin_top_z = recorded_cell.bin_top_z, cell.stock = recorded_cell.stock;
  }
  if (!options.strategy.empty()) cell.strategy = options.strategy;
  // The perception the run used: the default configuration, its family narrowed to the
  // cell's stock; in simulation, RunSimTrial's (its crop starts 20 cm before the fence).
  PerceptionConfig perception_config = DefaultPerceptionConfig();
  if (backend == "sim") {
    perception_config = SimPerceptionConfig(perception_config, cell);
  } else {
    KeepStockedFamily(cell.stock, mw.file + ": cell.stock", &perception_config);
  }
  Perception perception(perception_config);
  const Chain chain = Chain::FromUrdfFile(ProjectPath("models/panda/panda.urdf"));
  const CameraModel camera = LoadCameraModel(dir + "/camera.yaml");

  const std::string frames_file = dir + "/frames.jsonl";
  const std::string decisions_file = dir + "/decisions.jsonl";
  const std::vector<json> frame_lines = ReadLines(frames_file);
  const std::vector<json> decision_lines = ReadLines(decisions_file);
  if (static_cast<int>(frame_lines.size()) != frame_count)
    throw InputError(frames_file + ": " + std::to_string(frame_lines.size()) +
                     " frames, the manifest says " + std::to_string(frame_count));
  if (static_cast<int>(decision_lines.size()) != decision_count)
    throw InputError(decisions_file + ": " + std::to_string(decision_lines.size()) +
                     " decisions, the manifest says " + std::to_string(decision_count));
  // Decisions by the frame they were taken on.
  std::vector<std::vector<int>> by_frame(frame_count);
  for (int i = 0; i < decision_count; ++i) {
    const JsonPlace w{decisions_file, i + 1};
    const int k = static_cast<int>(w.Number(decision_lines[i], "frame"));
    if (k < 0 || k >= frame_count) w.Fail("field 'frame' is not a recorded frame");
    by_frame[k].push_back(i);
  }

  json differences = json::array();
  std::map<std::string, int> compared;
  auto differ = [&](int frame, int decision, const std::string& kind, const std::string& what,
                    json recorded, json today) {
    differences.push_back({{"frame", frame},
                           {"decision", decision < 0 ? json(nullptr) : json(decision + 1)},
                           {"kind", kind},
                           {"what", what},
                           {"recorded", std::move(recorded)},
                           {"today", std::move(today)}});
  };

  for (int k = 0; k < frame_count; ++k) {
    const JsonPlace fw{frames_file, k + 1};
    const LoadedFrame f = LoadFrame(dir, frame_lines[k], fw, camera);
    if (f.detections.is_null()) continue;  // a hazard-only frame: nothing perceived on it
    const DetectionResult seen = perception.Detect(f.frame);
    ++compared["perception"];
    if (!f.detections.is_array()) fw.Fail("field 'detections' is not a list");
    bool same = f.detections.size() == seen.bricks.size();
    for (size_t i = 0; same && i < seen.bricks.size(); ++i)
      same = SameBrick(f.detections[i], seen.bricks[i], fw);
    if (!same) {
      json recorded = json::array(), today = json::array();
      for (const json& r : f.detections) {
        json b = {{"colour", r.value("colour", "")},
                  {"size", r.value("size", "")},
                  {"u", r.value("u", 0.0)},
                  {"v", r.value("v", 0.0)},
                  {"score", r.value("score", 0.0)}};
        for (const char* key : {"x", "y", "z"})
          if (r.contains(key)) b[key] = r[key];
        recorded.push_back(b);
      }
      for (const Brick& b : seen.bricks) today.push_back(Brief(b));
      differ(k, -1, "perception",
             std::to_string(f.detections.size()) + " bricks recorded, " +
                 std::to_string(seen.bricks.size()) + " today (or one differs)",
             recorded, today);
    }
    // The decisions taken on this frame, made again.
    std::optional<TargetChoice> choice;  // today's, when it agreed with the recorded one
    for (int i : by_frame[k]) {
      const json& d = decision_lines[i];
      const JsonPlace w{decisions_file, i + 1};
      const std::string kind = w.String(d, "kind");
      if (kind == "choice") {
        ++compared["choice"];
        ChoiceInputs in;
        const json& need = w.Field(d, "need");
        if (!need.is_object()) w.Fail("field 'need' is not colour: count");
        for (const auto& [c, n] : need.items()) {
          if (!n.is_number_integer()) w.Fail("field 'need' is not colour: count");
          in.need[c] = n.get<int>();
        }
        const json& given_up = w.Field(d, "given_up");
        if (!given_up.is_array()) w.Fail("field 'given_up' is not a list");
        for (const json& g : given_up) {
          const json holder = {{"xy", g}};
          in.given_up.push_back(w.Vector(holder, "xy", 2));
        }
        // Recordings before the field existed have none: no blob pushed.
        if (d.contains("probed")) {
          const json& probed = d["probed"];
          if (!probed.is_array()) w.Fail("field 'probed' is not a list");
          for (const json& p : probed) in.probed.push_back(w.Vector(json{{"xy", p}}, "xy", 2));
        }
        in.tcp_B = ForwardKinematics(chain, f.q).translation();
        const TargetChoice now = ChooseTarget(seen, f.frame, cell, in);
        const json& recorded = w.Field(d, "chosen");
        const json& candidates = w.Field(d, "candidates");
        if (!candidates.is_array()) w.Fail("field 'candidates' is not a list");
        const Target* t = now.target();
        const bool same_choice =
            recorded.is_null() ? t == nullptr : t != nullptr && SameTarget(recorded, *t, w);
        if (!same_choice) {
          json r = recorded.is_null() ? json(nullptr) : RecordedTargetBrief(recorded, w);
          json td = t == nullptr ? json(nullptr) : TargetBrief(*t);
          auto describe = [](const std::string& colour, double x, double y, double u) {
            char text[96];
            std::snprintf(text, sizeof(text), "%s at (%.3f, %.3f) (u %.1f px)", colour.c_str(), x,
                          y, u);
            return std::string(text);
          };
          const std::string was =
              recorded.is_null() ? "none"
                                 : describe(w.String(recorded, "colour"), recorded.value("x", 0.0),
                                            recorded.value("y", 0.0), w.Number(recorded, "u"));
          const std::string is = t == nullptr ? "none"
                                              : describe(t->brick.colour, t->brick.centre_B.x(),
                                                         t->brick.centre_B.y(), t->brick.u);
          differ(k, i, "choice",
                 "target " + was + " of " + std::to_string(candidates.size()) +
                     " candidates recorded, " + is + " of " +
                     std::to_string(now.candidates.size()) + " today",
                 {{"candidates", candidates.size()}, {"chosen", r}},
                 {{"candidates", now.candidates.size()}, {"chosen", td}});
          choice.reset();
        } else {
          choice = now;
        }
      } else if (kind == "plan") {
        // Planned again only for a target chosen alike (otherwise the choice is the difference).
        if (!choice || choice->target() == nullptr) continue;
        ++compared["plan"];
        const Target& t = *choice->target();
        PickMotionOptions motion = KitPickMotion(cell, cobot);
        const int slot = static_cast<int>(w.Number(d, "slot"));
        const Eigen::Vector3d grasp(t.at.x(), t.at.y(), t.brick.centre_B.z() + 0.001);
        const JointVector q_start = w.Vector(d, "q_start", kChainDof);
        Eigen::Vector2d lands_at;
        const PickPlan plan =
            PlanKitPickOverSlot(chain, cell, q_start, {grasp, t.yaw}, t.brick.centre_B,
                                BinSlot(cell, slot), &motion, &lands_at);
        const bool ok = w.Field(d, "ok").get<bool>();
        const json& segments = w.Field(d, "segments");
        if (!segments.is_array()) w.Fail("field 'segments' is not a list");
        bool same = ok == plan.ok() && w.String(d, "failure") == plan.failure &&
                    segments.size() == plan.segments.size();
        for (size_t s = 0; same && s < plan.segments.size(); ++s)
          same = w.String(segments[s], "phase") == plan.segments[s].phase &&
                 std::abs(w.Number(segments[s], "duration_s") -
                          plan.segments[s].trajectory.duration()) <= kSecondTol;
        if (!same) {
          json today_segments = json::array();
          for (const TrajectorySegment& s : plan.segments)
            today_segments.push_back({{"phase", s.phase}, {"duration_s", s.trajectory.duration()}});
          differ(k, i, "plan",
                 std::string("plan ") + (ok ? "ok" : "failed") + " recorded, " +
                     (plan.ok() ? "ok" : "failed") + " today (or its segments differ)",
                 {{"ok", ok}, {"failure", d["failure"]}, {"segments", segments}},
                 {{"ok", plan.ok()}, {"failure", plan.failure}, {"segments", today_segments}});
        }
      }
    }
  }
  return {
      {"recording", dir},
      {"frames", frame_count},
      {"decisions", decision_count},
      {"compared", compared},
      {"differences", differences},
      {"strategy", cell.strategy},
      {"min_score", cell.min_score},
      {"elapsed_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}};
}

}  // namespace brickkit
