// A video of a simulated run: the overhead camera and a side view, side by side, at 10 frames
// per second of sim time. Written to a temporary file and moved into place by Finish.
#pragma once

#include <memory>
#include <opencv2/videoio.hpp>
#include <string>

#include "brickkit/offscreen_renderer.hpp"
#include "brickkit/sim_backend.hpp"
#include "core/atomic_file.hpp"

namespace brickkit::cli {

class VideoRecorder {
 public:
  VideoRecorder(SimCell& cell, const std::string& path, double fps = 10);
  ~VideoRecorder();
  void Finish();  // closes the file and moves it into place

 private:
  void OnStep();
  SimCell& cell_;
  PendingFile file_;
  cv::VideoWriter writer_;
  std::unique_ptr<OffscreenRenderer> renderer_;
  double period_, next_ = 0;
  int side_camera_ = -1;
  bool finished_ = false;
};

}  // namespace brickkit::cli
