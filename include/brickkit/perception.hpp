// Perception: bricks from one camera image. The course project's five steps (crop, normalise,
// segment, contour, pose), calibrated through the CameraModel instead of hard-coded, plus
// splitting of touching bricks, rejection of non-bricks and a score per detection.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "brickkit/brick.hpp"
#include "brickkit/camera_model.hpp"
#include "brickkit/frame.hpp"

namespace brickkit {

// A colour class, defined on the unit RGB vector (so independent of shading): a pixel belongs
// to the class when its hue (direction of the unit vector around the grey axis) is within
// hue_tolerance_deg of the reference's, its chroma (angle between the unit vector and the grey
// axis) is at least min_chroma_deg, and its brightness (max channel, relative to the table's
// white) is at least min_value.
struct ColourClass {
  std::string name;
  Eigen::Vector3d rgb{1, 0, 0};  // reference colour, any scale
  double hue_tolerance_deg = 15;
  double min_chroma_deg = 12;
  double min_value = 0.08;
  // Dark pixels have noisy, greyish chroma (black plastic reads as dark blue): below
  // dark_value they need at least dark_min_chroma_deg.
  double dark_value = 0.5;
  double dark_min_chroma_deg = 12;
  // A blob of the class needs a core: at least a tenth of its pixels (and a few in all) with
  // chroma >= core_min_chroma_deg. Grey shadows lit by a light of another colour than the
  // table's pass the per-pixel tests weakly everywhere and have no such core; a brick washed
  // out by glare keeps saturated patches. 0 = no core needed.
  double core_min_chroma_deg = 0;
};

// One member of the brick family: top face sides and height, m.
struct FamilyMember {
  std::string name;  // "2x4"
  double length = 0, width = 0, height = 0;
};

// The horizontal table region in B that the camera looks at; the crop is its image.
struct TableRegion {
  double x_min = -0.1, x_max = 1.0, y_min = -0.65, y_max = 0.65;  // m, the cell's table top
  double z = 0.0;                                                 // height of the table top in B, m
};

struct PerceptionConfig {
  std::vector<ColourClass> colours;  // red and blue by default
  std::vector<FamilyMember> family;  // LEGO 1x2 ... 2x6 by default
  TableRegion table;
  std::optional<cv::Rect> roi;    // pixel-mode crop; whole image when absent
  bool white_balance = true;      // divide by the table colour before classifying
  int downsample = 0;             // coarse-pass factor; 0 = automatic (2 for >= 480 px wide)
  double min_area_frac = 0.0015;  // pixel mode: smallest blob, fraction of the crop's area
  double min_fill = 0.72;         // blob area / rectangle area below this: not a rectangle
  double max_aspect = 8.0;        // longer / shorter side above this: not a brick
  double size_tolerance = 0.30;   // relative size error allowed when matching the family
};

// Red and blue classes, the LEGO family, default table region.
PerceptionConfig DefaultPerceptionConfig();

// Reads a YAML config (see DefaultPerceptionConfig for the fields); every field is optional
// and overrides the default. Throws InputError naming the file, line and field.
PerceptionConfig LoadPerceptionConfig(const std::string& path);

// Narrows the family to the sizes a cell stocks (CellConfig::stock, by name; in simulation the
// scene's sizes), in the family's order. A blob with the outline of a member the cell does not
// stock is then read as the stocked bricks that make it: two 2x3 or a 2x2 and a 2x4 end to end,
// which from above look like one 2x6, are two bricks where no 2x6 is stocked. An empty stock
// (any size may come) leaves the family whole. Throws InputError when a stocked size is not in
// the family (`what` names where the stock came from).
void KeepStockedFamily(const std::vector<std::string>& stock, const std::string& what,
                       PerceptionConfig* config);

// A blob that was looked at and not reported, with the reason (for debug output).
struct Rejection {
  std::string colour;
  double u = 0, v = 0;  // centre, pixels
  double area_px = 0;
  std::string reason;
  // No bricks at all: a tool, or a shadow or a tint on the table. Nothing a push could part
  // into bricks (the controller pushes only blobs that may be bricks in a clump).
  bool not_bricks = false;
};

struct DetectionResult {
  std::vector<Brick> bricks;
  std::vector<Rejection> rejected;
  cv::Rect crop;  // the region that was searched, full-image pixels
};

// Holds the config and reusable buffers; Detect is not thread-safe on one instance.
class Perception {
 public:
  explicit Perception(PerceptionConfig config = DefaultPerceptionConfig());
  ~Perception();
  Perception(Perception&&) noexcept;
  Perception& operator=(Perception&&) noexcept;

  const PerceptionConfig& config() const { return config_; }

  // Pixel mode when camera is null; depth (CV_32F, m) is optional. Throws InputError when the
  // image is not 8-bit BGR or its size differs from the camera's.
  DetectionResult Detect(const cv::Mat& bgr, const CameraModel* camera = nullptr,
                         const cv::Mat& depth = cv::Mat());
  DetectionResult Detect(const Frame& frame) {
    return Detect(frame.bgr, &frame.camera, frame.depth);
  }

 private:
  struct Workspace;
  PerceptionConfig config_;
  std::unique_ptr<Workspace> ws_;
};

}  // namespace brickkit
