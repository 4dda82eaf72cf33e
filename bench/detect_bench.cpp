// Perception::Detect on a 640 x 480 frame drawn with OpenCV (white table with seeded noise and
// shading, 8 red and blue bricks, distractors): pixel mode and with a camera; and the same with
// the light changing every frame, so that the colour table is rebuilt each time.
#include <benchmark/benchmark.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "brickkit/colour.hpp"
#include "brickkit/perception.hpp"

namespace {

using brickkit::CameraModel;

cv::Scalar Bgr(const std::string& name) {
  const Eigen::Vector3d c = brickkit::ColourByName(name).rgb * 255.0;
  return {c.z(), c.y(), c.x()};
}

CameraModel DownCamera() {
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
  X_BC.translation() = Eigen::Vector3d(0.45, 0.0, 0.95);
  X_BC.linear() << 0, -1, 0, -1, 0, 0, 0, 0, -1;
  return CameraModel::FromFovy(640, 480, 42, X_BC);
}

// brick_px: a 2x4's long side in pixels; 21 is the overhead camera's scale (~0.66 px/mm).
cv::Mat Frame(uint32_t seed, float brick_px = 21) {
  cv::Mat img(480, 640, CV_8UC3);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 2.5);
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      for (int c = 0; c < 3; ++c) {
        img.at<cv::Vec3b>(y, x)[c] =
            cv::saturate_cast<uint8_t>(225 * (0.8 + 0.2 * x / img.cols) + noise(rng));
      }
    }
  }
  // Bricks of brick_px x brick_px / 2.
  std::uniform_real_distribution<float> ux(60, 580), uy(60, 420), ua(0, 180);
  const char* colours[] = {"red", "blue", "red",    "blue", "red",    "blue",
                           "red", "blue", "orange", "cyan", "yellow", "magenta"};
  for (const char* name : colours) {
    cv::Point2f p[4];
    cv::RotatedRect({ux(rng), uy(rng)}, {brick_px, 0.5f * brick_px}, ua(rng)).points(p);
    std::vector<cv::Point> poly;
    for (auto& q : p) poly.emplace_back(cvRound(q.x * 16), cvRound(q.y * 16));
    cv::fillConvexPoly(img, poly, Bgr(name), cv::LINE_AA, 4);
  }
  return img;
}

// Pixel mode keeps blobs of at least 0.15% of the image (460 px here): the bricks of a close
// view (a photograph), 2x4 of 44 x 22 px, not the overhead camera's 21 x 10.
void BM_DetectPixelMode(benchmark::State& state) {
  const cv::Mat img = Frame(42, 44);
  brickkit::Perception perception;
  size_t n = 0;
  for (auto _ : state) {
    const auto r = perception.Detect(img);
    n = r.bricks.size();
    benchmark::DoNotOptimize(n);
  }
  state.counters["bricks"] = double(n);
  if (n < 8) state.SkipWithError("fewer bricks found than the 8 red and blue drawn");
}
BENCHMARK(BM_DetectPixelMode)->Unit(benchmark::kMillisecond)->MinTime(1.0);

void BM_DetectWithCamera(benchmark::State& state) {
  const cv::Mat img = Frame(42);
  const CameraModel camera = DownCamera();
  brickkit::Perception perception;
  size_t n = 0;
  for (auto _ : state) {
    const auto r = perception.Detect(img, &camera);
    n = r.bricks.size();
    benchmark::DoNotOptimize(n);
  }
  state.counters["bricks"] = double(n);
  if (n < 8) state.SkipWithError("fewer bricks found than the 8 red and blue drawn");
}
BENCHMARK(BM_DetectWithCamera)->Unit(benchmark::kMillisecond)->MinTime(1.0);

// The worst case: the table's colour changes every frame, so the LUT is rebuilt every call.
void BM_DetectLightChangesEveryFrame(benchmark::State& state) {
  const cv::Mat a = Frame(42);
  const cv::Mat b = a * 0.8;
  const CameraModel camera = DownCamera();
  brickkit::Perception perception;
  bool flip = false;
  for (auto _ : state) {
    const auto r = perception.Detect(flip ? a : b, &camera);
    flip = !flip;
    benchmark::DoNotOptimize(r.bricks.data());
  }
}
BENCHMARK(BM_DetectLightChangesEveryFrame)->Unit(benchmark::kMillisecond)->MinTime(1.0);

}  // namespace
