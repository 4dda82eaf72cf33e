#include "brickkit/course_baseline.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace brickkit {

namespace {

constexpr int kCropMargin = 10;         // px, fixed rows and columns cut from every side
constexpr double kRedThreshold = 0.85;  // unit-vector component
constexpr double kBlueThreshold = 0.80;
constexpr double kMinArea = 400;  // px

}  // namespace

std::vector<Brick> CourseBaselineDetect(const cv::Mat& bgr) {
  std::vector<Brick> out;
  const cv::Rect crop(kCropMargin, kCropMargin, bgr.cols - 2 * kCropMargin,
                      bgr.rows - 2 * kCropMargin);
  if (crop.width <= 0 || crop.height <= 0) return out;
  cv::Mat image;
  bgr(crop).convertTo(image, CV_32FC3);
  // Normalise: every pixel to its unit RGB vector.
  cv::Mat unit(image.size(), CV_32FC3);
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3f p = image.at<cv::Vec3f>(y, x);
      const float n = std::sqrt(p.dot(p)) + 1e-6f;
      unit.at<cv::Vec3f>(y, x) = p / n;
    }
  }
  std::vector<cv::Mat> channels;
  cv::split(unit, channels);  // b, g, r
  const std::pair<const char*, cv::Mat> masks[] = {
      {"red", channels[2] >= kRedThreshold},
      {"blue", channels[0] >= kBlueThreshold},
  };
  for (const auto& [name, mask] : masks) {
    cv::Mat m;
    cv::morphologyEx(mask, m, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, {5, 5}));
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(m, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE, crop.tl());
    for (const auto& c : contours) {
      if (cv::contourArea(c) < kMinArea) continue;
      const cv::RotatedRect r = cv::minAreaRect(c);
      Brick b;
      b.colour = name;
      b.u = r.center.x, b.v = r.center.y;
      b.length_px = std::max(r.size.width, r.size.height);
      b.width_px = std::min(r.size.width, r.size.height);
      b.angle_deg =
          std::fmod(r.angle + (r.size.width >= r.size.height ? 0.0 : 90.0) + 180.0, 180.0);
      b.score = 1.0;
      out.push_back(b);
    }
  }
  return out;
}

}  // namespace brickkit
