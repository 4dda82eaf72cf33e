// Record and replay: `brickkit run --record DIR` keeps every frame the controller used, the
// arm's joints at each, and every decision; `brickkit replay DIR` runs today's perception,
// target choice and pick planning on it and reports where they decide differently.
//
// A recording (whole or absent: written into DIR.tmp, manifest.json last, then renamed to DIR):
//   manifest.json      {"format": "brickkit-recording", "version", "frames", "decisions",
//                       "cell": {...}, "cobot", "backend", "run": {...}, "outcome": {...}}
//   camera.yaml        the camera file of render --camera-out (of frame 0)
//   frames.jsonl       one line per frame: index, tag, timestamp_s, q, bgr, depth, camera,
//                      detections (as recorded; absent for hazard-only frames)
//   frames/NNNNNN.png  the image (8-bit BGR, lossless)
//   frames/NNNNNN_depth.tiff  depth, 32-bit float metres (bit-exact); absent without depth
//   decisions.jsonl    one line per decision: {"kind": "hazard" | "choice" | "plan" | "grasp" |
//                      "bin_count", "frame", ...}
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "brickkit/cell_config.hpp"
#include "brickkit/decision_log.hpp"

namespace brickkit {

class Recorder : public DecisionObserver {
 public:
  // Refuses (InputError naming DIR) a DIR that exists and is not a recording, or whose folder
  // does not exist. `run` is kept in the manifest as given (scene, seed, order, ...).
  Recorder(std::string dir, const CellConfig& cell, bool cobot, std::string backend,
           nlohmann::json run);
  ~Recorder() override;  // an unfinished recording is removed
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // Writes the manifest and moves the recording into place (an existing recording at DIR is
  // replaced). Throws InputError naming the file that could not be written.
  void Finish(const nlohmann::json& outcome);
  int frames() const { return frame_count_; }

  void OnFrame(const std::string& tag, const Frame& frame, const JointVector& q,
               const DetectionResult* detections) override;
  void OnHazard(bool hazard) override;
  void OnChoice(const ChoiceInputs& inputs, const TargetChoice& choice) override;
  void OnPlan(const JointVector& q_start, const PickTarget& target, int slot,
              const PickMotionOptions& motion, const PickPlan& plan) override;
  void OnGrasp(bool grasped, double width, bool width_ok) override;
  void OnBinCount(bool final, const Order& counted) override;

 private:
  void Decision(nlohmann::json d);
  void Fail(const std::string& what);

  std::string dir_, tmp_;
  CellConfig cell_;
  bool cobot_;
  std::string backend_;
  nlohmann::json run_;
  struct Files;
  std::unique_ptr<Files> files_;
  std::optional<CameraModel> camera_;  // frame 0's
  int frame_count_ = 0, decision_count_ = 0, last_perceive_ = -1;
  std::string error_;  // the first write error (hooks must not throw): reported by Finish
  bool finished_ = false;
};

struct ReplayOptions {
  // Replaces the recorded cell's limits and behaviour (the recorded layout is kept).
  std::optional<CellConfig> cell;
  std::string strategy;  // overrides the (recorded or given) cell's strategy if set
};

// Replays the recording at dir. Returns {"recording", "frames", "compared": {kind: n},
// "differences": [{"frame", "decision", "kind", "what", "recorded", "today"}], "elapsed_s"}.
// Throws InputError naming the file (missing or malformed manifest, frame, ...).
nlohmann::json ReplayRecording(const std::string& dir, const ReplayOptions& options);

// The cell as the recording keeps it, and back (InputError naming `where` on a bad field).
nlohmann::json CellToJson(const CellConfig& cell);
CellConfig CellFromJson(const nlohmann::json& j, const std::string& where);

}  // namespace brickkit
