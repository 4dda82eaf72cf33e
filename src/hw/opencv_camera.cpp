#include "brickkit/opencv_camera.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "brickkit/errors.hpp"

namespace brickkit {
namespace {

bool IsImageFile(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" ||
         ext == ".tiff" || ext == ".ppm" || ext == ".pgm";
}

bool IsIndex(const std::string& s) {
  return !s.empty() && s.size() < 4 &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

}  // namespace

OpenCvCamera::SourceKind OpenCvCamera::Classify(const std::string& source) {
  if (IsIndex(source)) return SourceKind::kDevice;
  if (source.find("://") != std::string::npos) return SourceKind::kStream;
  if (std::filesystem::is_directory(source)) return SourceKind::kImageFolder;
  return SourceKind::kVideoFile;
}

OpenCvCamera::OpenCvCamera(const std::string& source, const std::string& camera_file)
    : OpenCvCamera(source, LoadCameraModel(camera_file), camera_file) {}

OpenCvCamera::OpenCvCamera(const std::string& source, const CameraModel& model,
                           const std::string& model_name)
    : source_(source), model_name_(model_name), model_(model), kind_(Classify(source)) {
  Open();
  opened_ = std::chrono::steady_clock::now();
}

OpenCvCamera::~OpenCvCamera() = default;

void OpenCvCamera::Open() {
  switch (kind_) {
    case SourceKind::kImageFolder: {
      for (const auto& entry : std::filesystem::directory_iterator(source_)) {
        if (entry.is_regular_file() && IsImageFile(entry.path())) {
          images_.push_back(entry.path().string());
        }
      }
      std::sort(images_.begin(), images_.end());
      ThrowUnless(!images_.empty(), source_ + ": camera folder holds no images");
      return;
    }
    case SourceKind::kVideoFile:
      ThrowUnless(std::filesystem::is_regular_file(source_),
                  source_ + ": camera source is not a device index, URL, video file or folder");
      capture_ = std::make_unique<cv::VideoCapture>(source_);
      break;
    case SourceKind::kDevice:
      capture_ = std::make_unique<cv::VideoCapture>(std::stoi(source_));
      if (capture_->isOpened()) {
        capture_->set(cv::CAP_PROP_FRAME_WIDTH, model_.width);
        capture_->set(cv::CAP_PROP_FRAME_HEIGHT, model_.height);
      }
      break;
    case SourceKind::kStream:
      capture_ = std::make_unique<cv::VideoCapture>(source_);
      break;
  }
  if (!capture_->isOpened()) {
    throw BackendError(source_ + ": OpenCV cannot open the camera source");
  }
}

cv::Mat OpenCvCamera::Read() {
  cv::Mat image;
  if (kind_ == SourceKind::kImageFolder) {
    if (next_image_ >= images_.size()) {
      throw BackendError(source_ + ": end of the image folder after " +
                         std::to_string(images_.size()) + " images");
    }
    const std::string& file = images_[next_image_++];
    image = cv::imread(file, cv::IMREAD_COLOR);
    if (image.empty()) throw BackendError(file + ": cannot read the image");
    return image;
  }
  if (!capture_->read(image) || image.empty()) {
    throw BackendError(source_ + (kind_ == SourceKind::kVideoFile
                                      ? ": end of the video"
                                      : ": the camera delivered no image"));
  }
  return image;
}

Frame OpenCvCamera::Capture() {
  cv::Mat image = Read();
  const std::string where = kind_ == SourceKind::kImageFolder ? images_[next_image_ - 1] : source_;
  if (image.cols != model_.width || image.rows != model_.height) {
    throw InputError(where + " gives " + std::to_string(image.cols) + "x" +
                     std::to_string(image.rows) + " images but " + model_name_ + " says " +
                     std::to_string(model_.width) + "x" + std::to_string(model_.height));
  }
  if (image.channels() == 1) cv::cvtColor(image, image, cv::COLOR_GRAY2BGR);
  if (image.channels() == 4) cv::cvtColor(image, image, cv::COLOR_BGRA2BGR);
  if (image.depth() != CV_8U) image.convertTo(image, CV_8U);
  Frame f;
  f.bgr = image;
  f.camera = model_;
  f.timestamp_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - opened_).count();
  return f;
}

}  // namespace brickkit
