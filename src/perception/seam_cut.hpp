// Seams between touching bricks. Two family bricks end to end, in line, make the outline of
// one larger brick (two 2x2 a 2x4, a 2x2 and a 2x4 a 2x6), and a row of touching bricks has
// the same outline whichever order its bricks lie in. Only the seam between them tells: a
// gap of a few tenths of a millimetre through which the table or a side face shows, a thin
// line less saturated than the tops on either side. The lines between a brick's stud rows
// lie at the same places, and dip a little too (the studs' shading), so a line is read
// against the other stud-gap lines of the same top.
#pragma once

#include <limits>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "brickkit/brick.hpp"
#include "brickkit/camera_model.hpp"
#include "brickkit/perception.hpp"

namespace brickkit::perception {

// A brick's top face as the image shows it: centre, unit directions of its length and its
// width, half sides; pixels.
struct TopInImage {
  cv::Point2d centre, along, across;
  double half_l = 0, half_w = 0;
};
// From a measured brick: its top's sides as measured (not the blob's rectangle, which holds
// the side faces turned to the camera too) when it has a pose, and its axes in the image: the
// length's direction in the image is the image of the direction of its yaw in B, and the
// width's of the direction a quarter turn on (so that strips counted along either run the
// way B's do), when a camera is given.
TopInImage TopOf(const Brick& b, double px_per_m, const CameraModel* camera = nullptr);

// The unit direction in the image of the direction dir_B (horizontal, in B) at p_B; `fallback`
// when either end does not project.
cv::Point2d ImageDirection(const CameraModel& camera, const Eigen::Vector3d& p_B,
                           const Eigen::Vector2d& dir_B, const cv::Point2d& fallback);

// How far a line across a top dips below the chroma on both sides of it: the lower side's
// level less the line's, over the mean level of the sides (negative when the line is the
// brighter; a shadow's edge is a step, below the mean of its sides but not below the lower).
// se: the standard error of that figure, from the spread of the chroma along the line (the
// sensor's noise, and the aliasing of a seam a pixel does not resolve).
struct LineDip {
  double dip = std::numeric_limits<double>::quiet_NaN();
  double se = 0;
};

// The dips of the n - 1 lines that cut the top into n equal strips across its length (dir 0)
// or across its width (dir 1): its stud-gap lines when n is its studs that way. Empty when
// one of them cannot be read (off the image). bgr: the whole image; px_per_m: on the top.
std::vector<LineDip> StripLineDips(const cv::Mat& bgr, const TopInImage& top, int dir, int n,
                                   double px_per_m);

// How clearly the seams show a tiling that cuts along the given lines (1 .. dips.size()):
// the least dip among its lines less the largest among the others (0 when it cuts them all).
// se: that figure's standard error.
double SeamScore(const std::vector<LineDip>& dips, const std::vector<int>& cuts, double* se);

// The studs across and along a family member named "WxL" (W <= L), or nothing for any other
// name (a configured family may name its members as it likes).
std::optional<std::pair<int, int>> StudsOf(const std::string& name);

// A cut of a brick's top into two family bricks, as a line in image pixels.
struct SeamCut {
  cv::Point2d a, b;           // the line's ends, beyond the top's sides
  std::string first, second;  // the pieces' family names
  double score = 0;           // SeamScore of the cut (0 from FindOffsetPair)
};

// The stud-gap line across brick b's length (b.size a family member named by its studs, two
// or more wide) that is the seam between two family bricks, or nothing: it cuts the top into
// two family bricks, neither one stud long; it dips at least kMinDip and kZ of its standard
// errors; and it dips more than every other stud-gap line of the top by kMargin and by kZ
// standard errors (seam_cut.cpp).
std::optional<SeamCut> FindFamilySeam(const cv::Mat& bgr, const Brick& b, double px_per_m,
                                      const std::vector<FamilyMember>& family);

}  // namespace brickkit::perception
