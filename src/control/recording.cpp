#include "brickkit/recording.hpp"
#include "control/json_place.hpp"

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "brickkit/errors.hpp"
#include "core/atomic_file.hpp"

namespace brickkit {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kFormat = "brickkit-recording";
constexpr int kVersion = 1;

json Vec(const Eigen::VectorXd& v) {
  json a = json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

json BrickJson(const Brick& b) {
  json j = {{"colour", b.colour},
            {"u", b.u},
            {"v", b.v},
            {"length_px", b.length_px},
            {"width_px", b.width_px},
            {"angle_deg", b.angle_deg},
            {"score", b.score},
            {"graspable", b.graspable},
            {"note", b.note},
            {"has_pose", b.has_pose},
            {"size", b.size}};
  if (b.has_pose) {
    j["x"] = b.centre_B.x(), j["y"] = b.centre_B.y(), j["z"] = b.centre_B.z();
    j["yaw"] = b.yaw, j["length"] = b.length, j["width"] = b.width;
  }
  return j;
}

json TargetJson(const Target& t) {
  json j = BrickJson(t.brick);
  j["grasp_yaw"] = t.yaw, j["grasp_width"] = t.width, j["opening"] = t.opening;
  j["clear"] = t.clear;
  return j;
}

json ChoiceJson(const TargetChoice& c) {
  json candidates = json::array();
  for (const Target& t : c.candidates) candidates.push_back(TargetJson(t));
  return {{"candidates", candidates},
          {"chosen", c.chosen < 0 ? json(nullptr) : TargetJson(c.candidates[c.chosen])}};
}

json PlanJson(const PickPlan& p) {
  json segments = json::array();
  for (const TrajectorySegment& s : p.segments)
    segments.push_back({{"phase", s.phase}, {"duration_s", s.trajectory.duration()}});
  return {{"ok", p.ok()}, {"failure", p.failure}, {"segments", segments}};
}

}  // namespace

json CellToJson(const CellConfig& c) {
  return {{"grasp_force", c.grasp_force},
          {"max_tcp_speed", c.max_tcp_speed},
          {"cobot_tcp_speed", c.cobot_tcp_speed},
          {"clearance_z", c.clearance_z},
          {"hazard_height", c.hazard_height},
          {"hazard_min_area", c.hazard_min_area},
          {"grasp_speed", c.grasp_speed},
          {"epsilon_inner", c.epsilon_inner},
          {"epsilon_outer", c.epsilon_outer},
          {"max_attempts", c.max_attempts},
          {"strategy", c.strategy},
          {"wait_s", c.wait_s},
          {"bin_capacity", c.bin_capacity},
          {"min_score", c.min_score},
          {"fence_min", Vec(c.fence_min)},
          {"fence_max", Vec(c.fence_max)},
          {"bin_centre", Vec(c.bin_centre)},
          {"bin_inner_half", Vec(c.bin_inner_half)},
          {"bin_floor_z", c.bin_floor_z},
          {"bin_top_z", c.bin_top_z},
          {"stock", c.stock},
          {"home_q", c.home_q}};
}

CellConfig CellFromJson(const json& j, const std::string& where) {
  const JsonPlace src{where};
  CellConfig c;
  c.grasp_force = src.Number(j, "grasp_force");
  c.max_tcp_speed = src.Number(j, "max_tcp_speed");
  c.cobot_tcp_speed = src.Number(j, "cobot_tcp_speed");
  c.clearance_z = src.Number(j, "clearance_z");
  c.hazard_height = src.Number(j, "hazard_height");
  c.hazard_min_area = src.Number(j, "hazard_min_area");
  c.grasp_speed = src.Number(j, "grasp_speed");
  c.epsilon_inner = src.Number(j, "epsilon_inner");
  c.epsilon_outer = src.Number(j, "epsilon_outer");
  c.max_attempts = static_cast<int>(src.Number(j, "max_attempts"));
  const json& strategy = src.Field(j, "strategy");
  if (!strategy.is_string()) src.Fail("field 'strategy' is not a string");
  c.strategy = strategy.get<std::string>();
  c.wait_s = src.Number(j, "wait_s");
  c.bin_capacity = static_cast<int>(src.Number(j, "bin_capacity"));
  c.min_score = src.Number(j, "min_score");
  c.fence_min = src.Vector(j, "fence_min", 2);
  c.fence_max = src.Vector(j, "fence_max", 2);
  c.bin_centre = src.Vector(j, "bin_centre", 2);
  c.bin_inner_half = src.Vector(j, "bin_inner_half", 2);
  c.bin_floor_z = src.Number(j, "bin_floor_z");
  // Recordings made before these fields: the defaults (walls 6 cm, any size of the family).
  if (j.contains("bin_top_z")) c.bin_top_z = src.Number(j, "bin_top_z");
  if (j.contains("stock")) {
    const json& stock = j["stock"];
    if (!stock.is_array()) src.Fail("field 'stock' is not a list");
    for (const json& v : stock) {
      if (!v.is_string()) src.Fail("field 'stock' is not brick sizes");
      c.stock.push_back(v.get<std::string>());
    }
  }
  const json& home = src.Field(j, "home_q");
  if (!home.is_array()) src.Fail("field 'home_q' is not a list");
  for (const json& v : home) {
    if (!v.is_number()) src.Fail("field 'home_q' is not numbers");
    c.home_q.push_back(v.get<double>());
  }
  return c;
}

// ---------------------------------------------------------------------------------------------
// Recording

struct Recorder::Files {
  std::ofstream frames, decisions;
};

Recorder::Recorder(std::string dir, const CellConfig& cell, bool cobot, std::string backend,
                   json run)
    : dir_(std::move(dir)),
      cell_(cell),
      cobot_(cobot),
      backend_(std::move(backend)),
      run_(std::move(run)),
      files_(std::make_unique<Files>()) {
  while (dir_.size() > 1 && dir_.back() == '/') dir_.pop_back();
  ThrowUnless(!dir_.empty(), "--record: empty folder name");
  const fs::path parent = fs::absolute(dir_).parent_path();
  ThrowUnless(fs::is_directory(parent),
              "--record " + dir_ + ": folder " + parent.string() + " does not exist");
  ThrowUnless(!fs::exists(dir_) || (fs::is_directory(dir_) && fs::is_empty(dir_)) ||
                  fs::exists(fs::path(dir_) / "manifest.json"),
              "--record " + dir_ + ": exists and is not a recording (not replaced)");
  tmp_ = dir_ + ".tmp";
  std::error_code ec;
  fs::remove_all(tmp_, ec);
  fs::create_directories(fs::path(tmp_) / "frames", ec);
  ThrowUnless(!ec, "--record " + tmp_ + ": cannot create (" + ec.message() + ")");
  files_->frames.open(tmp_ + "/frames.jsonl");
  files_->decisions.open(tmp_ + "/decisions.jsonl");
  ThrowUnless(files_->frames && files_->decisions, "--record " + tmp_ + ": cannot write");
}

Recorder::~Recorder() {
  if (finished_) return;
  std::error_code ec;
  files_.reset();
  fs::remove_all(tmp_, ec);
}

void Recorder::Fail(const std::string& what) {
  if (error_.empty()) error_ = what;
}

void Recorder::OnFrame(const std::string& tag, const Frame& frame, const JointVector& q,
                       const DetectionResult* detections) {
  if (!error_.empty()) return;
  char stem[32];
  std::snprintf(stem, sizeof(stem), "frames/%06d", frame_count_);
  json line = {{"index", frame_count_},
               {"tag", tag},
               {"timestamp_s", frame.timestamp_s},
               {"q", Vec(q)},
               {"bgr", std::string(stem) + ".png"},
               {"depth", nullptr}};
  try {
    if (!cv::imwrite(tmp_ + "/" + line["bgr"].get<std::string>(), frame.bgr))
      return Fail(tmp_ + "/" + line["bgr"].get<std::string>() + ": cannot write");
    if (!frame.depth.empty()) {
      line["depth"] = std::string(stem) + "_depth.tiff";
      if (!cv::imwrite(tmp_ + "/" + line["depth"].get<std::string>(), frame.depth))
        return Fail(tmp_ + "/" + line["depth"].get<std::string>() + ": cannot write");
    }
    if (!camera_) {
      camera_ = frame.camera;
      SaveCameraModel(frame.camera, tmp_ + "/camera.yaml");
    }
    const CameraModel& c0 = *camera_;
    const CameraModel& c = frame.camera;
    if (c.width != c0.width || c.height != c0.height || c.fx != c0.fx || c.fy != c0.fy ||
        c.cx != c0.cx || c.cy != c0.cy || !c.X_BC.isApprox(c0.X_BC, 0)) {
      line["camera"] = std::string(stem) + "_camera.yaml";
      SaveCameraModel(c, tmp_ + "/" + line["camera"].get<std::string>());
    }
  } catch (const std::exception& e) {
    return Fail(e.what());
  }
  if (detections != nullptr) {
    json bricks = json::array();
    for (const Brick& b : detections->bricks) bricks.push_back(BrickJson(b));
    line["detections"] = bricks;
  }
  if (tag == "perceive") last_perceive_ = frame_count_;
  files_->frames << line.dump() << "\n";
  ++frame_count_;
}

void Recorder::Decision(json d) {
  if (!error_.empty()) return;
  d["frame"] = frame_count_ - 1;
  files_->decisions << d.dump() << "\n";
  ++decision_count_;
}

void Recorder::OnHazard(bool hazard) { Decision({{"kind", "hazard"}, {"hazard", hazard}}); }

void Recorder::OnChoice(const ChoiceInputs& inputs, const TargetChoice& choice) {
  json given_up = json::array();
  for (const Eigen::Vector2d& g : inputs.given_up) given_up.push_back(Vec(g));
  json probed = json::array();
  for (const Eigen::Vector2d& p : inputs.probed) probed.push_back(Vec(p));
  json d = {{"kind", "choice"},
            {"need", inputs.need},
            {"given_up", given_up},
            {"probed", probed},
            {"tcp_B", Vec(inputs.tcp_B)}};
  d.update(ChoiceJson(choice));
  Decision(d);
}

void Recorder::OnPlan(const JointVector& q_start, const PickTarget& target, int slot,
                      const PickMotionOptions& motion, const PickPlan& plan) {
  json d = {{"kind", "plan"},
            {"q_start", Vec(q_start)},
            {"grasp_B", Vec(target.grasp_B)},
            {"yaw", target.yaw},
            {"slot", slot},
            {"bin_B", Vec(motion.bin_B)}};
  d.update(PlanJson(plan));
  Decision(d);
}

void Recorder::OnGrasp(bool grasped, double width, bool width_ok) {
  Decision({{"kind", "grasp"}, {"grasped", grasped}, {"width", width}, {"width_ok", width_ok}});
}

void Recorder::OnBinCount(bool final, const Order& counted) {
  Decision({{"kind", "bin_count"}, {"final", final}, {"counted", counted}});
}

void Recorder::Finish(const json& outcome) {
  files_->frames.close();
  files_->decisions.close();
  if (files_->frames.fail() || files_->decisions.fail())
    Fail(tmp_ + "/frames.jsonl or decisions.jsonl: write failed");
  ThrowUnless(error_.empty(), "--record: " + error_ + " (nothing recorded)");
  const json manifest = {{"format", kFormat},         {"version", kVersion},
                         {"frames", frame_count_},    {"decisions", decision_count_},
                         {"cell", CellToJson(cell_)}, {"cobot", cobot_},
                         {"backend", backend_},       {"run", run_},
                         {"outcome", outcome}};
  WriteFileAtomically(tmp_ + "/manifest.json", manifest.dump(2) + "\n");
  std::error_code ec;
  if (fs::exists(dir_)) fs::remove_all(dir_, ec);  // a recording (or empty), checked at start
  fs::rename(tmp_, dir_, ec);
  ThrowUnless(!ec,
              "--record " + dir_ + ": cannot move " + tmp_ + " into place (" + ec.message() + ")");
  finished_ = true;
}

}  // namespace brickkit
