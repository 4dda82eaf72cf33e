// Headless rendering of a MuJoCo camera: an OSMesa context (software GL, no display) owned
// for the renderer's lifetime, and MuJoCo's renderer on top. One renderer per thread.
#pragma once

#include <mujoco/mujoco.h>

#include <memory>
#include <opencv2/core.hpp>

namespace brickkit {

class OffscreenRenderer {
 public:
  // A context for images of width x height, each pixel the mean of supersample x supersample
  // samples (CameraSpec::supersample); the model's <global offwidth offheight/> must be at
  // least the rendered size, supersample times the image's. Throws BackendError when OSMesa
  // or MuJoCo's renderer cannot start.
  OffscreenRenderer(const mjModel* model, int width, int height, int supersample = 1);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  // Renders camera `camera_id` of (model, data): BGR (CV_8UC3, row 0 at the top) and, if
  // depth is not null, metric depth along the optical axis (CV_32FC1, m). With supersampling
  // both are block means of the larger rendering (a depth pixel across an edge lies between
  // the two surfaces).
  void Render(const mjModel* model, mjData* data, int camera_id, cv::Mat* bgr,
              cv::Mat* depth = nullptr);

  int width() const { return width_; }
  int height() const { return height_; }

 private:
  struct Gl;
  std::unique_ptr<Gl> gl_;
  int width_, height_;
  int supersample_;
};

// Adds zero-mean Gaussian noise of sigma (8-bit levels) to every channel, from a seeded
// generator; sigma 0 leaves the image unchanged.
void AddImageNoise(cv::Mat& bgr, double sigma, uint64_t seed);

}  // namespace brickkit
