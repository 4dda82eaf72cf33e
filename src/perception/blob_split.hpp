// Splitting a blob of one colour into the bricks it is made of. Touching bricks show as one
// blob; they are separated by thin dark seams between them (found by a black-hat filter on
// the luminance) and by the necks a distance transform finds between convex parts.
#pragma once

#include <functional>
#include <opencv2/core.hpp>
#include <vector>

namespace brickkit::perception {

struct SplitBuffers {
  cv::Mat lum, blackhat, core, dist, seeds, labels, part;
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Point3i> taken;  // (x, y, label) given to unlabelled pixels
};

// blob: CV_8U 0/255 filled mask of one connected blob; bgr: the image patch under it (same
// size), where seams between bricks are sought, or empty to seek none. Returns the part masks
// (CV_8U 0/255), one per marker, or just the blob when it has a single marker. min_part_area:
// smallest part kept, pixels. keep_split, when given, is asked about every split (the blob and its
// parts) and a split it refuses is not made.
using SplitCheck = std::function<bool(const cv::Mat& blob, const std::vector<cv::Mat>& parts)>;
std::vector<cv::Mat> SplitBlob(const cv::Mat& blob, const cv::Mat& bgr, double min_part_area,
                               SplitBuffers& buffers, const SplitCheck& keep_split = nullptr,
                               int levels = 5);

// The share of its rectangle a part fills: its pixels over the area of the minAreaRect of its
// largest outline (pixel centres, so 1 px wider and longer), and that rectangle in rect when
// given. 0 for an empty part. contours: scratch. Without rect, a part of one run per row is
// measured from its runs' ends, not traced (the split's fills 32.7 -> 19.9 M instructions,
// callgrind, clutter 16000-16009).
double RectFill(const cv::Mat& part, std::vector<std::vector<cv::Point>>& contours,
                cv::RotatedRect* rect = nullptr);

// The yaw modulo 90 deg of the edges of an outline (every pixel, as CHAIN_APPROX_NONE lists
// them), degrees in [-45, 45): the length-weighted mean direction of its chords four points
// long, with angles taken four times so that sides at right angles agree, then twice more
// over the chords within 12 deg of that mean (those across a corner are not). A pixel
// staircase's chords average to its line's direction.
double EdgeYawDeg(const std::vector<cv::Point>& outline);

}  // namespace brickkit::perception
