// One camera image, as the controller receives it from any backend.
#pragma once

#include <opencv2/core.hpp>

#include "brickkit/camera_model.hpp"

namespace brickkit {

struct Frame {
  cv::Mat bgr;             // CV_8UC3, OpenCV's BGR channel order, row 0 at the top
  cv::Mat depth;           // CV_32FC1 metric depth along the optical axis (m); empty if none
  double timestamp_s = 0;  // capture time (sim time in simulation), s
  CameraModel camera;
};

}  // namespace brickkit
