// brickkit detect IMAGE [--camera CAMERA.yaml] [--depth DEPTH] [--config FILE]
//                [--annotate OUT.png]
// Bricks in one image, as JSON on stdout (DESIGN.md). Exit 0, or 2 on bad input.
#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "brickkit/errors.hpp"
#include "brickkit/perception.hpp"
#include "cli/commands.hpp"
#include "core/atomic_file.hpp"
#include "perception/output.hpp"

namespace brickkit::cli {

namespace {

// An image file decoded with imread's flags; what names it in the messages ("image").
cv::Mat ReadImageFile(const std::string& path, int flags, const std::string& what) {
  ThrowUnless(std::filesystem::exists(path), path + ": " + what + " file not found");
  ThrowUnless(std::filesystem::is_regular_file(path), path + ": not a regular file");
  cv::Mat m;
  try {
    m = cv::imread(path, flags);
  } catch (const cv::Exception& e) {
    throw InputError(path + ": cannot decode " + what + " (" + e.msg + ")");
  }
  ThrowUnless(!m.empty(), path + ": cannot read or decode as an " + what);
  return m;
}

// A depth image as render --depth writes it: 32-bit float TIFF in metres, or 16-bit PNG in
// tenths of a millimetre (0 = no depth); returned as CV_32F metres.
cv::Mat ReadDepth(const std::string& path, const cv::Size& size) {
  const cv::Mat raw = ReadImageFile(path, cv::IMREAD_UNCHANGED, "image of depth");
  cv::Mat depth;
  if (raw.type() == CV_32FC1) {
    depth = raw;
  } else if (raw.type() == CV_16UC1) {
    raw.convertTo(depth, CV_32F, 1e-4);
  } else {
    throw InputError(path + ": depth must be one channel, float32 (m) or uint16 (0.1 mm)");
  }
  ThrowUnless(depth.size() == size,
              path + ": depth is " + std::to_string(depth.cols) + "x" + std::to_string(depth.rows) +
                  ", the image " + std::to_string(size.width) + "x" + std::to_string(size.height));
  return depth;
}

}  // namespace

int DetectMain(int argc, char** argv) {
  CLI::App app{"Detect bricks in an image; prints JSON on stdout.", "brickkit detect"};
  std::string image_path, camera_path, depth_path, config_path, annotate_path;
  app.add_option("IMAGE", image_path, "image file (PNG, JPEG, ...)")->required();
  app.add_option("--camera", camera_path, "camera file (render --camera-out); world poses");
  app.add_option("--depth", depth_path,
                 "depth image (render --depth: .tiff float32 m or .png uint16 0.1 mm); needs "
                 "--camera");
  app.add_option("--config", config_path, "perception config (YAML): colours, table, family");
  app.add_option("--annotate", annotate_path, "write the image with the detections drawn");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    const PerceptionConfig config =
        config_path.empty() ? DefaultPerceptionConfig() : LoadPerceptionConfig(config_path);
    std::optional<CameraModel> camera;
    if (!camera_path.empty()) camera = LoadCameraModel(camera_path);
    const cv::Mat bgr = ReadImageFile(image_path, cv::IMREAD_COLOR, "image");
    if (camera) {
      ThrowUnless(bgr.cols == camera->width && bgr.rows == camera->height,
                  image_path + ": image is " + std::to_string(bgr.cols) + "x" +
                      std::to_string(bgr.rows) + " but camera file " + camera_path + " says " +
                      std::to_string(camera->width) + "x" + std::to_string(camera->height));
    }
    cv::Mat depth;
    if (!depth_path.empty()) {
      ThrowUnless(camera.has_value(), "--depth " + depth_path + ": needs --camera");
      depth = ReadDepth(depth_path, bgr.size());
    }
    Perception perception(config);
    const auto t0 = std::chrono::steady_clock::now();
    const DetectionResult result = perception.Detect(bgr, camera ? &*camera : nullptr, depth);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!annotate_path.empty()) {
      cv::Mat drawn = bgr.clone();
      perception::Annotate(drawn, result);
      PendingFile out(annotate_path);
      bool ok = false;
      try {
        ok = cv::imwrite(out.temp_path(), drawn);
      } catch (const cv::Exception& e) {
        throw InputError(annotate_path + ": cannot write image (" + e.msg + ")");
      }
      ThrowUnless(ok, annotate_path + ": cannot write image (unknown extension or folder?)");
      out.Commit();
    }
    std::cout << perception::ToJson(result, bgr.cols, bgr.rows, ms).dump() << "\n";
    return 0;
  } catch (const InputError& e) {
    std::cerr << "brickkit detect: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace brickkit::cli
