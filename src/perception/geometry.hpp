// From blobs to bricks: the crop from the calibrated camera, rectangle fitting, world poses
// on the table plane, matching to the brick family, rejection with a reason, and the score.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "brickkit/perception.hpp"
#include "perception/seam_cut.hpp"

namespace brickkit::perception {

// The bounding box of the table region's image (at the table top and at brick-top height).
cv::Rect TableCrop(const CameraModel& camera, const TableRegion& table,
                   const std::vector<FamilyMember>& family);

struct PixelScale {
  double px_per_m = 0;           // at the crop's centre, on the brick-top plane
  double min_brick_area_px = 0;  // smallest blob worth looking at
  double max_brick_area_px = 0;  // the family's largest top face
};
PixelScale EstimateScale(const CameraModel& camera, const TableRegion& table, const cv::Rect& crop,
                         const std::vector<FamilyMember>& family);

// The family member nearest to (length, width) within the relative tolerance, or -1.
int MatchFamily(const std::vector<FamilyMember>& family, double length, double width,
                double tolerance, double* relative_error = nullptr);

struct BlobContext {
  const cv::Mat& bgr;
  const cv::Mat& depth;
  const CameraModel* camera;
  const PerceptionConfig* config;
  const PixelScale* scale;
  double min_area_px;
  const uint8_t* opponent;  // ColourLut::opponent(), for the coverage of edge pixels
  const uint8_t* labels;    // ColourLut::data(): class per quantised colour
  const uint8_t* core;      // ColourLut::core(): saturated enough for its class's core
  DetectionResult* result;
  // The table's luminance in the open, (B + 2 G + R) / 4 of its median colour (from the white
  // balance), or 0 when unknown.
  double table_lum = 0;
};

// How a part came out of its blob: the whole blob, one of several split bricks, one brick of
// a cluster fitted as a union of family rectangles (its shape already checked: the fill test
// is not made again on its thin, staircase-edged mask), or a whole blob whose parts meet at
// right angles (an L or T of connected bricks: one object), or a part grown to the pixels
// at its top's height in depth (its colour lost at the edges: see AnalysePart).
enum class PartKind { kWhole, kSplit, kFitted, kConnected, kGrownInDepth };

// With a camera: the family member whose top face matches the part's rectangle (within the
// config's size tolerance) on the table at brick-top height, or -1 (always without a camera);
// and the part's fill of its rectangle.
struct PartMatch {
  int member = -1;
  double fill = 0;
};
PartMatch FamilyMatchOfPart(const BlobContext& ctx, const cv::Mat& part, const cv::Rect& box,
                            std::vector<std::vector<cv::Point>>& contours);

// Whether a part (own: its bounding box in the patch) of at least kMinStudArea px shows no
// stud on its inner top where the table around it is lit (see kNoStuds in geometry.cpp): a
// smooth thing of a brick's colour, a tool's handle, not bricks. Rejected as kNoteNoStuds.
bool ShowsNoStuds(const BlobContext& ctx, const cv::Mat& part, const cv::Rect& own,
                  const cv::Rect& box);
inline constexpr const char* kNoteNoStuds = "no studs on its top: not bricks (a tool?)";

// Two bricks of one family member side by side, offset along their seam, read as one brick
// (`whole`, measured from the part): their union's outline is a rectangle with a step in two
// opposite sides, which the outline fit of one brick leaves partly unexplained. The outline is
// fitted as the one brick and as each pair of equal members that makes its size (two 2x2 or
// two 1x4 for a 2x4), sharing a yaw, one offset along the seam; the pair's cut (the line
// between them) is returned when its error is at most `gain` times the one's (kOffsetPairGain
// for a part read whole or split) at an offset the image shows (kOffsetPairMinShear). Only
// outlines the one brick fits worse than kOffsetPairGate are tried.
inline constexpr double kOffsetPairGain = 0.6;
std::optional<SeamCut> FindOffsetPair(const BlobContext& ctx, const std::string& colour,
                                      const cv::Mat& part, const cv::Rect& box, const Brick& whole,
                                      double gain);

// Fits, measures and checks one part (CV_8U mask of box's size, in the image at box.tl());
// appends a Brick or a Rejection to ctx.result.
void AnalysePart(const BlobContext& ctx, const std::string& colour, const cv::Mat& part,
                 const cv::Rect& box, PartKind kind, std::vector<std::vector<cv::Point>>& contours);

}  // namespace brickkit::perception
