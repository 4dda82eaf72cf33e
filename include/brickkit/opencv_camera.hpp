// A camera through OpenCV: a device index ("0"), a stream URL ("rtsp://...", "http://..."), a
// video file, or a folder of images (sorted by name, one per Capture). Intrinsics and X_BC come
// from a camera file (CAMERA.yaml, see camera_model.hpp); every image must have the size the
// file says. Needs no libfranka.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "brickkit/camera.hpp"

namespace cv {
class VideoCapture;
}

namespace brickkit {

class OpenCvCamera : public Camera {
 public:
  enum class SourceKind { kDevice, kStream, kVideoFile, kImageFolder };

  // Throws InputError for a bad camera file or a missing file/folder, BackendError when OpenCV
  // cannot open the device, stream or video.
  OpenCvCamera(const std::string& source, const std::string& camera_file);
  OpenCvCamera(const std::string& source, const CameraModel& model,
               const std::string& model_name = "<camera model>");
  ~OpenCvCamera() override;

  // The next image (BGR). Throws BackendError when the source has no more images (end of the
  // folder or video, camera unplugged) and InputError when an image's size differs from the
  // camera file's. timestamp_s: steady-clock time since the camera was opened, s.
  Frame Capture() override;
  const CameraModel& model() const override { return model_; }

  SourceKind kind() const { return kind_; }
  static SourceKind Classify(const std::string& source);

 private:
  void Open();
  cv::Mat Read();

  std::string source_;
  std::string model_name_;
  CameraModel model_;
  SourceKind kind_;
  std::unique_ptr<cv::VideoCapture> capture_;
  std::vector<std::string> images_;  // for kImageFolder, sorted
  std::size_t next_image_ = 0;
  std::chrono::steady_clock::time_point opened_;
};

}  // namespace brickkit
