// The camera seam: one image at a time, with its intrinsics and pose in the base frame.
#pragma once

#include "brickkit/frame.hpp"

namespace brickkit {

class Camera {
 public:
  virtual ~Camera() = default;
  // The newest image. Throws BackendError when the camera is gone.
  virtual Frame Capture() = 0;
  virtual const CameraModel& model() const = 0;
};

}  // namespace brickkit
