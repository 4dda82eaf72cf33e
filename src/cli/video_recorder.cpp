#include "cli/video_recorder.hpp"

#include <opencv2/imgproc.hpp>

#include "brickkit/errors.hpp"

namespace brickkit::cli {

VideoRecorder::VideoRecorder(SimCell& cell, const std::string& path, double fps)
    : cell_(cell), file_(path), period_(1.0 / fps) {
  const CameraSpec& c = cell.world().world().scene.camera;
  if (!writer_.open(file_.temp_path(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps,
                    cv::Size(2 * c.width, c.height)))
    throw InputError("--video " + path + ": cannot open a video writer (mp4v)");
  renderer_ = std::make_unique<OffscreenRenderer>(cell.world().model(), c.width, c.height);
  side_camera_ = mj_name2id(cell.world().model(), mjOBJ_CAMERA, "side");
  next_ = cell.world().time();
  cell_.set_step_observer([this] { OnStep(); });
}

VideoRecorder::~VideoRecorder() {
  if (!finished_) cell_.set_step_observer(nullptr);
}

void VideoRecorder::OnStep() {
  SimWorld& w = cell_.world();
  if (w.time() + 1e-9 < next_) return;
  next_ += period_;
  cv::Mat top, side, both;
  renderer_->Render(w.model(), w.data(), w.camera_id(), &top);
  renderer_->Render(w.model(), w.data(), side_camera_, &side);
  cv::hconcat(top, side, both);
  char stamp[32];
  std::snprintf(stamp, sizeof(stamp), "t = %.1f s", w.time());
  cv::putText(both, stamp, {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.7, {20, 20, 20}, 2);
  writer_.write(both);
}

void VideoRecorder::Finish() {
  if (finished_) return;
  finished_ = true;
  cell_.set_step_observer(nullptr);
  writer_.release();
  file_.Commit();
}

}  // namespace brickkit::cli
