// CameraMonitor: a pass-through Camera on the control side that notices frames no real scene
// gives: all black (a blackout) or not newer than the last one (a frozen stream). It does not
// change the frames; it records what it saw, once per burst, for the report.
#pragma once

#include <string>
#include <vector>

#include "brickkit/camera.hpp"

namespace brickkit {

class CameraMonitor : public Camera {
 public:
  explicit CameraMonitor(Camera& camera) : camera_(camera) {}
  Frame Capture() override;
  const CameraModel& model() const override { return camera_.model(); }

  // One line per anomalous burst: "capture 4: black frame (max level 0)".
  const std::vector<std::string>& anomalies() const { return anomalies_; }

  // A frame whose brightest pixel is below this level is black.
  static constexpr int kBlackLevel = 8;

 private:
  Camera& camera_;
  std::vector<std::string> anomalies_;
  int captures_ = 0;
  bool have_last_ = false;
  double last_timestamp_s_ = 0;
  bool in_black_ = false, in_stale_ = false;
};

}  // namespace brickkit
