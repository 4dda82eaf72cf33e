#include "brickkit/camera_monitor.hpp"

#include <opencv2/core.hpp>

namespace brickkit {

Frame CameraMonitor::Capture() {
  Frame frame = camera_.Capture();
  ++captures_;
  const std::string at = "capture " + std::to_string(captures_) + ": ";

  double max_level = 0;
  if (!frame.bgr.empty()) cv::minMaxLoc(frame.bgr.reshape(1), nullptr, &max_level);
  const bool black = !frame.bgr.empty() && max_level < kBlackLevel;
  if (black && !in_black_)
    anomalies_.push_back(at + "black frame (max level " + std::to_string(int(max_level)) + ")");
  in_black_ = black;

  const bool stale = have_last_ && frame.timestamp_s <= last_timestamp_s_;
  if (stale && !in_stale_)
    anomalies_.push_back(at + "stale frame (timestamp " + std::to_string(frame.timestamp_s) +
                         " s, not newer than the last)");
  in_stale_ = stale;
  if (!stale) last_timestamp_s_ = frame.timestamp_s;
  have_last_ = true;
  return frame;
}

}  // namespace brickkit
