// brickkit run --view: a live window on a simulated run. Left, MuJoCo's own rendering of the
// cell from the side camera; right, the overhead camera's latest frame with what perception
// found in it. The window has its own GL context (GLX through GLFW), apart from the OSMesa
// contexts of the simulated camera and the video recorder: each is made current before use,
// and the window's is released after every frame.
#pragma once

#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "brickkit/sim_backend.hpp"

namespace brickkit::cli {

// Throws InputError when brickkit was built without GLFW or no window can be opened (no
// display), before anything moves.
void CheckViewerAvailable();

class Viewer {
 public:
  struct Options {
    double fps = 20;         // window frames a second of sim time
    std::string screenshot;  // if set: the window's last frame is saved here (.png) at Finish
  };
  Viewer(SimCell& cell, Options options);
  ~Viewer();
  Viewer(const Viewer&) = delete;
  Viewer& operator=(const Viewer&) = delete;

  // The overhead frame to show beside the cell (BGR, annotated); drawn at the next frame.
  void ShowImage(const cv::Mat& bgr);
  // Called after each physics step; draws a frame when one is due.
  void OnStep();
  // Draws a last frame, saves the screenshot if asked, closes the window, and gives the step
  // observer back to what watched before. Finish a viewer before an earlier recorder.
  void Finish();

 private:
  struct Window;
  void Draw();
  SimCell& cell_;
  Options options_;
  std::unique_ptr<Window> window_;
  std::function<void()> previous_observer_;
  double next_ = 0;
  bool finished_ = false;
};

}  // namespace brickkit::cli
