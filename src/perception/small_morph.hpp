// Erosion and dilation of the small 8-bit patches perception works on (a blob's box, tens of
// pixels across). cv::erode and cv::dilate cost a few microseconds per call on such a patch
// whatever its size (filter set-up, border copy); these compute the same result, bit for bit,
// in a fraction of that. Pixels outside the patch are ignored, as OpenCV's default border does.
#pragma once

#include <opencv2/core.hpp>

namespace brickkit::perception {

// A structuring element whose rows are each one run of ones centred on the kernel's middle
// column, with its anchor at the centre: rectangles and OpenCV's ellipses
// (cv::getStructuringElement(MORPH_RECT or MORPH_ELLIPSE, odd size)).
struct RowKernel {
  std::vector<int> half_widths;  // per kernel row, top to bottom; -1 for an empty row
  static RowKernel Rect(int width, int height);
  static RowKernel Ellipse(int size);
  // From a CV_8U 0/1 kernel of odd size with centred runs; throws otherwise.
  static RowKernel From(const cv::Mat& kernel);
};

// dst = min (erode) or max (dilate) of src over the kernel; src CV_8UC1, dst may be src.
void Erode(const cv::Mat& src, cv::Mat& dst, const RowKernel& kernel);
void Dilate(const cv::Mat& src, cv::Mat& dst, const RowKernel& kernel);

// Opening (erode then dilate) and black-hat (closing minus src) with the kernel.
void Open(const cv::Mat& src, cv::Mat& dst, const RowKernel& kernel);
void BlackHat(const cv::Mat& src, cv::Mat& dst, const RowKernel& kernel);

}  // namespace brickkit::perception
