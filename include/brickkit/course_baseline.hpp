// A re-implementation of the course project's pipeline, kept as the baseline that Perception
// is measured against: a hard-coded crop, each pixel normalised to its unit RGB vector, a
// fixed threshold per colour on one component of that vector, contours and minAreaRect. No
// white balance, no splitting, no rejection beyond a fixed minimum area.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "brickkit/brick.hpp"

namespace brickkit {

// Red: unit-vector red component >= 0.85; blue: blue component >= 0.80. The crop is the
// course's fixed rows and columns (10 px margin, as for its 400 x 400 images).
std::vector<Brick> CourseBaselineDetect(const cv::Mat& bgr);

}  // namespace brickkit
