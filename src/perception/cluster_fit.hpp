// Touching bricks that no cut separates: a cluster's bricks share their yaw, so the blob is
// explained as the union of two or three family rectangles, all axis-parallel in the blob's
// outline's edge frame, placed by a small beam search over the pixel grid.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "brickkit/perception.hpp"

namespace brickkit::perception {

struct FittedBrick {
  cv::Mat mask;  // CV_8U 0/255, the part's size
  // False for the rest of an ambiguous blob: the pixels of the bricks its equally good fits
  // do not agree on (see FitCluster).
  bool certain = true;
  // Where the fit placed it: a rectangle in the frame turned to the cluster's yaw, shared by
  // the bricks of one fit (pixels).
  cv::Rect placed;
};

// Whether the bricks of one fit make a rectangle themselves (two squares end to end, two bars
// side by side, with no more than a pixel's step or gap between them): such a union has the
// outline of one larger brick and the image does not tell which it is.
bool MakeOneRectangle(const std::vector<FittedBrick>& fitted);

// part: CV_8U 0/255 mask of one blob; px_per_m: image scale on the brick-top plane. Returns
// one fitted brick (part's size, each inside part), or nothing when no union of two
// or three bricks explains the blob (pixels missed + pixels wrongly covered + overlaps) to
// within 12% of its area and clearly better than one brick does. When other fits explain it
// about as well, only the bricks they all place alike are returned, and the rest of the blob
// as one part that is not `certain`; nothing if they agree on none. pairs_only: unions of
// two bricks only, placed without the side faces' pad (a part already read as one brick, to
// be told from two; see MayBeTwoBricks in perception.cpp).
std::vector<FittedBrick> FitCluster(const cv::Mat& part, double px_per_m,
                                    const std::vector<FamilyMember>& family,
                                    bool pairs_only = false);

}  // namespace brickkit::perception
