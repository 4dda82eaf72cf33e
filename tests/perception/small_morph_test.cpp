// The small-patch morphology against OpenCV's: the same result, bit for bit, for the kernels
// perception uses, on random grey patches and binary masks of odd shapes (1 pixel wide too).
#include "perception/small_morph.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace brickkit::perception {
namespace {

cv::Mat RandomPatch(int rows, int cols, bool binary, uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat m(rows, cols, CV_8U);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  if (binary) cv::threshold(m, m, 100, 255, cv::THRESH_BINARY);
  return m;
}

void ExpectSame(const cv::Mat& a, const cv::Mat& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0) << what;
}

TEST(SmallMorph, MatchesOpenCvBitForBit) {
  const std::vector<cv::Size> sizes = {{1, 1}, {1, 9}, {9, 1}, {3, 4}, {17, 23}, {56, 41}};
  uint64_t seed = 1;
  for (const cv::Size& size : sizes) {
    for (bool binary : {false, true}) {
      const cv::Mat src = RandomPatch(size.height, size.width, binary, seed++);
      for (int shape : {cv::MORPH_RECT, cv::MORPH_ELLIPSE}) {
        for (int k : {3, 5, 7, 9, 11}) {
          const cv::Mat kernel = cv::getStructuringElement(shape, {k, k});
          const RowKernel rows = RowKernel::From(kernel);
          const std::string what = std::to_string(size.width) + "x" + std::to_string(size.height) +
                                   " k" + std::to_string(k) +
                                   (shape == cv::MORPH_RECT ? " rect" : " ellipse");
          cv::Mat want, got;
          cv::erode(src, want, kernel);
          Erode(src, got, rows);
          ExpectSame(want, got, "erode " + what);
          cv::dilate(src, want, kernel);
          Dilate(src, got, rows);
          ExpectSame(want, got, "dilate " + what);
          cv::morphologyEx(src, want, cv::MORPH_OPEN, kernel);
          Open(src, got, rows);
          ExpectSame(want, got, "open " + what);
          cv::morphologyEx(src, want, cv::MORPH_BLACKHAT, kernel);
          BlackHat(src, got, rows);
          ExpectSame(want, got, "black-hat " + what);
        }
      }
    }
  }
}

TEST(SmallMorph, InPlaceAndRectKernels) {
  const cv::Mat src = RandomPatch(30, 40, true, 99);
  cv::Mat want, got = src.clone();
  cv::erode(src, want, cv::getStructuringElement(cv::MORPH_RECT, {7, 3}));
  Erode(got, got, RowKernel::Rect(7, 3));
  ExpectSame(want, got, "erode in place, 7 x 3");
}

TEST(SmallMorph, RefusesKernelsItCannotDo) {
  cv::Mat cross = cv::getStructuringElement(cv::MORPH_CROSS, {5, 5});
  EXPECT_NO_THROW(RowKernel::From(cross));  // rows are centred runs
  cv::Mat off = cv::Mat::zeros(3, 3, CV_8U);
  off.at<uint8_t>(1, 2) = 1;
  EXPECT_THROW(RowKernel::From(off), std::exception);
  EXPECT_THROW(RowKernel::From(cv::Mat::ones(4, 4, CV_8U)), std::exception);
  EXPECT_THROW(RowKernel::Rect(4, 3), std::exception);
}

}  // namespace
}  // namespace brickkit::perception
