#include "brickkit/perception.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "brickkit/brick_family.hpp"
#include "brickkit/errors.hpp"
#include "perception/blob_split.hpp"
#include "perception/cluster_fit.hpp"
#include "perception/colour_lut.hpp"
#include "perception/geometry.hpp"
#include "perception/seam_cut.hpp"
#include "perception/small_morph.hpp"

namespace brickkit {

using perception::ColourLut;

struct Perception::Workspace {
  ColourLut lut;
  cv::Mat labels;       // coarse class labels
  cv::Mat coarse_mask;  // one class at coarse resolution
  cv::Mat fine_mask, fine_core, gate, blob, filled, dark;
  std::vector<std::vector<cv::Point>> coarse_contours, fine_contours, part_contours;
  std::vector<cv::Vec4i> hierarchy;  // of fine_contours
  std::vector<int> samples;
  std::vector<uint16_t> column_sums;  // CoarseLabels' block sums of a row pair
  perception::SplitBuffers split;
};

Perception::Perception(PerceptionConfig config)
    : config_(std::move(config)), ws_(std::make_unique<Workspace>()) {
  ThrowUnless(!config_.colours.empty(), "perception config: no colour classes");
  ThrowUnless(config_.colours.size() < 255, "perception config: at most 254 colour classes");
}
Perception::~Perception() = default;
Perception::Perception(Perception&&) noexcept = default;
Perception& Perception::operator=(Perception&&) noexcept = default;

namespace {

// A blob at least this full of its rectangle is measured whole as a row of bricks (see
// AnalysePart's DecomposeRow, which takes rows from fill 0.85).
constexpr double kRowFill = 0.85;

// With a camera, seams between touching bricks are sought only where a stud pitch spans this
// many pixels or more. Below it the seam filter's kernel (5 px or more) spans a stud, and rows
// of stud rims line up into dark lines as long as a seam: on the kept clutter frames
// 16000-21039 (5.3 px a pitch) the search cut 9 of the 1596 blobs it looked at, and the one
// cut that was kept was wrong (19039: a 2x4 and a 1x4 side by side, read with their places
// swapped); on lighting 16000-21039 it cut 28 of 270, none kept. It was 4% of Detect's
// instructions there. Pixel mode (the photos) always looks.
constexpr double kSeamPitchPx = 10;

// Below this in every channel a pixel's colour-table cell (8 levels wide) spans more than an
// eighth of its value, and its hue is not told reliably.
constexpr int kDarkRaw = 64;
// The largest hole in a mask that is filled, m^2: two studs' top faces (4.8 mm across; one
// measured worse on lighting seeds 5000-5009, four no better).
constexpr double kMaxHoleArea = 2 * M_PI * 0.0024 * 0.0024;

// Class labels at 1/f resolution: each label classifies the mean colour of an f x f block.
// f = 2, the usual case, has its own loops, two rows at a time (column_sums: their scratch).
BRICKKIT_AVX2_CLONES void CoarseLabels(const cv::Mat& crop, int f, const ColourLut& lut,
                                       cv::Mat& labels, std::vector<uint16_t>& column_sums) {
  labels.create(crop.rows / f, crop.cols / f, CV_8U);
  column_sums.resize(size_t(6) * labels.cols);
  const uint8_t* table = lut.data();
  for (int y = 0; y < labels.rows; ++y) {
    uint8_t* out = labels.ptr<uint8_t>(y);
    if (f == 1) {
      // Four pixels per step, stored as one word: the stores cannot alias the loads.
      const uint8_t* p = crop.ptr<uint8_t>(y);
      int x = 0;
      for (; x + 4 <= labels.cols; x += 4, p += 12) {
        const uint8_t four[4] = {
            table[ColourLut::Index(p[0], p[1], p[2])], table[ColourLut::Index(p[3], p[4], p[5])],
            table[ColourLut::Index(p[6], p[7], p[8])], table[ColourLut::Index(p[9], p[10], p[11])]};
        std::memcpy(out + x, four, 4);
      }
      for (; x < labels.cols; ++x, p += 3) out[x] = table[ColourLut::Index(p[0], p[1], p[2])];
      continue;
    }
    if (f == 2) {
      // Each 2 x 2 block's channel sums, over 32 (the table's 5 bits), for every byte of the
      // row pair in one loop that GCC vectorises (only every sixth triple is read), then the
      // table: the same cells as summing each block's four pixels, in half the instructions.
      static_assert(ColourLut::kBits == 5);
      const uint8_t* a = crop.ptr<uint8_t>(2 * y);
      const uint8_t* b = crop.ptr<uint8_t>(2 * y + 1);
      const int n = 6 * labels.cols - 3;
      uint16_t* __restrict q = column_sums.data();
      for (int i = 0; i < n; ++i) q[i] = uint16_t((a[i] + b[i] + a[i + 3] + b[i + 3]) >> 5);
      for (int x = 0; x < labels.cols; ++x, q += 6)
        out[x] = table[(q[0] << 10) | (q[1] << 5) | q[2]];
      continue;
    }
    const uint8_t* rows[4];
    for (int j = 0; j < f; ++j) rows[j] = crop.ptr<uint8_t>(y * f + j);
    const int shift = f == 2 ? 2 : 4;
    for (int x = 0; x < labels.cols; ++x) {
      int s0 = 0, s1 = 0, s2 = 0;
      for (int j = 0; j < f; ++j) {
        const uint8_t* p = rows[j] + 3 * f * x;
        for (int i = 0; i < f; ++i) s0 += p[3 * i], s1 += p[3 * i + 1], s2 += p[3 * i + 2];
      }
      out[x] = table[ColourLut::Index(s0 >> shift, s1 >> shift, s2 >> shift)];
    }
  }
}

// Full-resolution mask of one class inside rect of the image; core: 128 where the pixel is
// also saturated enough for the class's core, 255 where it is deeply so (ColourLut::core()).
// Returns whether some row has a dark pixel (every channel below kDarkRaw) that is not deep
// core between two that are: without one, the deep core has no dark hole to fill.
constexpr uint8_t kCoreMark[3] = {0, 128, 255};
bool FineMask(const cv::Mat& bgr, const cv::Rect& rect, const ColourLut& lut, int label,
              cv::Mat& mask, cv::Mat& core) {
  mask.create(rect.size(), CV_8U);
  core.create(rect.size(), CV_8U);
  const uint8_t* table = lut.data();
  const uint8_t* strong = lut.core();
  bool dark_between = false;
  for (int y = 0; y < rect.height; ++y) {
    const uint8_t* p = bgr.ptr<uint8_t>(rect.y + y) + 3 * rect.x;
    uint8_t* out = mask.ptr<uint8_t>(y);
    uint8_t* c = core.ptr<uint8_t>(y);
    bool seen_deep = false, dark_since = false;
    for (int x = 0; x < rect.width; ++x, p += 3) {
      const int i = ColourLut::Index(p[0], p[1], p[2]);
      const bool in = table[i] == label;
      out[x] = in ? 255 : 0;
      c[x] = in ? kCoreMark[strong[i]] : 0;
      if (c[x] == 255) {
        dark_between = dark_between || dark_since;
        seen_deep = true, dark_since = false;
      } else if (seen_deep && p[0] < kDarkRaw && p[1] < kDarkRaw && p[2] < kDarkRaw) {
        dark_since = true;
      }
    }
  }
  return dark_between;
}

// Whether a bar with a square of its width beside its end (their sides in px, each measured
// a pixel long, as below) can be an L of two family bricks at right angles: one along the bar,
// without the square's side, and one across it, the bar's width and the square's side long.
bool ArmsAreBricks(double bar_length, double bar_width, double square_side,
                   const perception::BlobContext& ctx) {
  const double px_per_m = ctx.scale->px_per_m, slack = 0.004 * px_per_m;
  bool along = false, across = false;
  for (const FamilyMember& m : ctx.config->family) {
    if (std::abs(m.width * px_per_m - (bar_width - 1.0)) > slack) continue;
    along = along || std::abs(m.length * px_per_m - (bar_length - square_side)) <= slack;
    across = across || std::abs(m.length * px_per_m - (bar_width + square_side - 3.0)) <= slack;
  }
  return along && across;
}

// Whether the parts are the bars of an L or T moulded or stuck together: two elongated parts
// (aspect >= 1.5) perpendicular within 12 deg, of one width (within 25%: a T's stem takes
// pixels of its bar where the split cuts them; 15% let a T through as two graspable 2x4s,
// clutter seeds 10040-10079 false detections 15 -> 7) and of lengths within 30% (the stem of
// a T is measured short where it meets the bar); or an L cut at its inner
// corner the other way: a bar (aspect >= 2.5) with a square of the bar's width beside its end.
// Bricks of a cluster share their yaw; a square beside a bar's very end can be a 2x2 beside a
// 2x6 too, which is then reported as one connected shape, not graspable.
bool IsConnectedShape(const std::vector<cv::Mat>& parts,
                      std::vector<std::vector<cv::Point>>& contours,
                      const perception::BlobContext* ctx = nullptr) {
  struct Bar {
    cv::Point2f centre, axis;  // axis: unit vector along the longer side
    double length, width;
  };
  std::vector<Bar> bars;
  for (const cv::Mat& part : parts) {
    cv::findContours(part, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    if (contours.empty()) continue;
    size_t largest = 0;
    for (size_t i = 1; i < contours.size(); ++i) {
      if (cv::contourArea(contours[i]) > cv::contourArea(contours[largest])) largest = i;
    }
    const cv::RotatedRect r = cv::minAreaRect(contours[largest]);
    const double angle = (r.size.width >= r.size.height ? r.angle : r.angle + 90.0) * CV_PI / 180.0;
    bars.push_back({r.center,
                    {float(std::cos(angle)), float(std::sin(angle))},
                    std::max(r.size.width, r.size.height) + 1.0,
                    std::min(r.size.width, r.size.height) + 1.0});
  }
  auto within = [](double a, double b, double tol) {
    return std::abs(a - b) <= tol * std::max(a, b);
  };
  for (size_t i = 0; i < bars.size(); ++i) {
    for (size_t j = 0; j < bars.size(); ++j) {
      if (i == j) continue;
      const Bar &p = bars[i], &q = bars[j];
      const double cos_pq = std::abs(p.axis.dot(q.axis));
      if (i < j && p.length >= 1.5 * p.width && q.length >= 1.5 * q.width &&
          cos_pq < std::sin(12.0 * CV_PI / 180.0) && within(p.width, q.width, 0.25) &&
          within(p.length, q.length, 0.30)) {
        return true;
      }
      if (parts.size() == 2 && p.length >= 2.5 * p.width && q.length < 1.35 * q.width &&
          within(q.length, p.width, 0.2)) {
        const cv::Point2f d = q.centre - p.centre;
        const double along = std::abs(d.dot(p.axis));
        const double across = std::abs(d.x * p.axis.y - d.y * p.axis.x);
        if (std::abs(along - 0.5 * (p.length - q.length)) < 0.3 * p.width &&
            std::abs(across - 0.5 * (p.width + q.width)) < 0.35 * p.width &&
            (!ctx || !ctx->scale || ArmsAreBricks(p.length, p.width, q.length, *ctx))) {
          return true;
        }
      }
    }
  }
  return false;
}

// A brick grown in depth from one piece of a blob covers the blob's other pieces, and can
// cover another blob's of its colour: bricks whose centre lies on its footprint are dropped
// (lighting seed 10061: a blue 2x3 cut into a 2x2 and a sliver, the sliver grown back to the
// 2x3; seed 5002: a blue 2x6 in deep shadow, a speck of it grown to the 2x6 beside a
// connected shape read from another patch of it).
void DropPiecesOfGrownBricks(std::vector<Brick>& bricks) {
  std::vector<Brick> grown;
  for (const Brick& b : bricks)
    if (b.note == "grown in depth") grown.push_back(b);
  if (grown.empty()) return;
  auto covered = [&](const Brick& b) {
    if (b.note == "grown in depth" || !b.has_pose) return false;
    for (const Brick& g : grown) {
      const Eigen::Vector2d d = (b.centre_B - g.centre_B).head<2>();
      const Eigen::Vector2d axis(std::cos(g.yaw), std::sin(g.yaw));
      if (b.colour == g.colour && std::abs(d.dot(axis)) < 0.5 * g.length &&
          std::abs(d.x() * axis.y() - d.y() * axis.x()) < 0.5 * g.width)
        return true;
    }
    return false;
  };
  bricks.erase(std::remove_if(bricks.begin(), bricks.end(), covered), bricks.end());
}

// Whether AnalysePart found no graspable brick in a part because of its size or shape (it
// added a rejection of that kind, or one brick flagged as touching bricks not split).
bool NotABrick(const DetectionResult& r, size_t n_bricks, size_t n_rejected) {
  if (r.bricks.size() == n_bricks + 1 && r.rejected.size() == n_rejected) {
    const std::string& note = r.bricks.back().note;
    return !r.bricks.back().graspable &&
           (note.rfind("connected shape, not", 0) == 0 || note.rfind("larger than any", 0) == 0 ||
            note.rfind("touching bricks not split", 0) == 0);
  }
  if (r.bricks.size() == n_bricks && r.rejected.size() == n_rejected + 1) {
    const std::string& why = r.rejected.back().reason;
    return why.rfind("size ", 0) == 0 || why.rfind("not rectangular", 0) == 0;
  }
  return false;
}

// What the analysis of a part added to the result (from n_bricks, n_rejected on), taken out
// while another reading of the part is tried; Restore() puts it back in that reading's place.
class FirstReading {
 public:
  FirstReading(DetectionResult& r, size_t n_bricks, size_t n_rejected)
      : r_(r),
        n_bricks_(n_bricks),
        n_rejected_(n_rejected),
        bricks_(r.bricks.begin() + n_bricks, r.bricks.end()),
        rejected_(r.rejected.begin() + n_rejected, r.rejected.end()) {
    r.bricks.resize(n_bricks), r.rejected.resize(n_rejected);
  }
  void Restore() {
    r_.bricks.resize(n_bricks_), r_.rejected.resize(n_rejected_);
    r_.bricks.insert(r_.bricks.end(), bricks_.begin(), bricks_.end());
    r_.rejected.insert(r_.rejected.end(), rejected_.begin(), rejected_.end());
  }

 private:
  DetectionResult& r_;
  size_t n_bricks_, n_rejected_;
  std::vector<Brick> bricks_;
  std::vector<Rejection> rejected_;
};

// The bricks of a fitted cluster share their yaw (the fit places them so); each one's own
// outline fit measures it from its share of the outline alone, and the seams between them
// are no edges. So each takes the cluster's yaw: the mean of theirs modulo a quarter turn
// (a 2x2's outline tells its yaw only so), weighted by how elongated each is, turned to lie
// within an eighth of a turn of its own; its image angle and corners turn with it. (Elongated
// fitted bricks' yaw error p95, clutter kept frames 16000-18039 and unseen 24000-24079: 2.28,
// 2.21, 2.07, 2.20 -> 1.56, 1.73, 1.60, 2.00 deg. Clutter yaw p95 from colour, the mean of the
// kept sets 16000-21039: 2.07 -> 1.80 deg; unseen: 2.07 -> 1.88 deg.)
void ShareTheClustersYaw(std::vector<Brick>& bricks, size_t first, const CameraModel& camera) {
  if (bricks.size() < first + 2) return;
  const double ref = bricks[first].yaw;
  double sx = 0, sy = 0;
  for (size_t i = first; i < bricks.size(); ++i) {
    const Brick& b = bricks[i];
    if (!b.has_pose || b.width <= 0) return;
    const double a = ref + std::remainder(b.yaw - ref, M_PI / 2);
    sx += b.length / b.width * std::cos(4 * a), sy += b.length / b.width * std::sin(4 * a);
  }
  const double mean = std::atan2(sy, sx) / 4;
  for (size_t i = first; i < bricks.size(); ++i) {
    Brick& b = bricks[i];
    const double yaw = b.yaw + std::remainder(mean - b.yaw, M_PI / 2);
    // The long axis's image direction, from the centre and a point along it on its top plane.
    const Eigen::Vector3d along(std::cos(yaw), std::sin(yaw), 0);
    const auto p0 = camera.Project(b.centre_B), p1 = camera.Project(b.centre_B + 0.01 * along);
    if (!p0 || !p1) continue;
    double angle = std::atan2(p1->y() - p0->y(), p1->x() - p0->x()) * 180.0 / M_PI;
    const double turn = std::remainder(angle - b.angle_deg, 180.0);
    angle = std::fmod(b.angle_deg + turn + 360.0, 180.0);
    const double c = std::cos(turn * M_PI / 180.0), s = std::sin(turn * M_PI / 180.0);
    for (Eigen::Vector2d& q : b.corners_px) {
      const Eigen::Vector2d d = q - Eigen::Vector2d(b.u, b.v);
      q = Eigen::Vector2d(b.u, b.v) + Eigen::Vector2d(c * d.x() - s * d.y(), s * d.x() + c * d.y());
    }
    b.angle_deg = angle;
    b.yaw = std::fmod(yaw + 2 * M_PI, M_PI);
  }
}

// Reads the two sides of `cut` through `part` instead of the one brick that was read from it
// (the last of ctx.result's bricks, with nothing rejected since): kept, noted `note`, when both
// are the family bricks the cut makes, graspable. Whether they were.
bool ReadCut(const perception::BlobContext& ctx, const std::string& colour, const cv::Mat& part,
             const cv::Rect& box, const perception::SeamCut& cut, perception::PartKind kind,
             const std::string& note, std::vector<std::vector<cv::Point>>& contours) {
  DetectionResult& r = *ctx.result;
  const size_t n_bricks = r.bricks.size() - 1, n_rejected = r.rejected.size();
  // The part's pixels on either side of the cut line.
  cv::Mat halves[2] = {cv::Mat::zeros(part.size(), CV_8U), cv::Mat::zeros(part.size(), CV_8U)};
  const cv::Point2d d = cut.b - cut.a, normal(-d.y, d.x);
  for (int y = 0; y < part.rows; ++y) {
    const uint8_t* m = part.ptr<uint8_t>(y);
    for (int x = 0; x < part.cols; ++x) {
      if (!m[x]) continue;
      const cv::Point2d p(x + box.x - cut.a.x, y + box.y - cut.a.y);
      halves[p.dot(normal) > 0 ? 1 : 0].at<uint8_t>(y, x) = 255;
    }
  }
  FirstReading first(r, n_bricks, n_rejected);
  for (const cv::Mat& h : halves) perception::AnalysePart(ctx, colour, h, box, kind, contours);
  bool both = r.bricks.size() == n_bricks + 2 && r.rejected.size() == n_rejected;
  if (both) {
    const std::string& s0 = r.bricks[n_bricks].size;
    const std::string& s1 = r.bricks[n_bricks + 1].size;
    both = ((s0 == cut.first && s1 == cut.second) || (s0 == cut.second && s1 == cut.first)) &&
           r.bricks[n_bricks].graspable && r.bricks[n_bricks + 1].graspable;
  }
  if (!both) {
    first.Restore();
    return false;
  }
  for (size_t i = n_bricks; i < r.bricks.size(); ++i) r.bricks[i].note = note;
  return true;
}

constexpr double kOffsetPairFittedGain = 0.5;

// Replaces what AnalysePart added for the part (from n_bricks, n_rejected on; nothing when it
// is called before AnalysePart) by the bricks of a fitted cluster, when every one of them is
// measured as a graspable brick of the family.
void RefitAsCluster(const perception::BlobContext& ctx, const std::string& colour,
                    const cv::Mat& part, const cv::Rect& box, const perception::PixelScale& scale,
                    const std::vector<FamilyMember>& family, size_t n_bricks, size_t n_rejected,
                    std::vector<std::vector<cv::Point>>& contours, bool over_one_brick = false) {
  const std::vector<perception::FittedBrick> fitted =
      perception::FitCluster(part, scale.px_per_m, family, over_one_brick);
  if (fitted.empty()) return;
  // Over a reading as one brick, only a fit of two bricks that all fits agree on, and whose
  // union is no rectangle: two squares end to end make a 2x4's outline, and the image does not
  // tell them from it (the controller's probe push does).
  if (over_one_brick) {
    for (const perception::FittedBrick& f : fitted)
      if (!f.certain) return;
    if (perception::MakeOneRectangle(fitted)) return;
  }
  DetectionResult& r = *ctx.result;
  FirstReading first(r, n_bricks, n_rejected);
  // Fitted bricks that make an L or T (a square of a bar's width beside its end: clutter seed
  // 19031's L of two 2x4 fitted as a 2x6 and a 2x2) are one connected shape, as split parts
  // that do are.
  std::vector<cv::Mat> masks;
  for (const perception::FittedBrick& f : fitted) masks.push_back(f.mask);
  if (IsConnectedShape(masks, contours, &ctx)) {
    if (over_one_brick) return;
    perception::AnalysePart(ctx, colour, part, box, perception::PartKind::kConnected, contours);
    return;
  }
  // Bricks have studs: a blob fitted as bricks whose top shows none is a smooth thing (clutter
  // 16005: a blue tool's handle, fitted as three 2x4 in a row), as a row of bricks with none is.
  // (Over a reading as one brick, that reading stands unless every fitted brick is one.)
  const cv::Rect own = cv::boundingRect(part);
  if (!over_one_brick && perception::ShowsNoStuds(ctx, part, own, box)) {
    const cv::Moments mo = cv::moments(part(own), true);
    r.rejected.push_back({colour, box.x + own.x + mo.m10 / mo.m00, box.y + own.y + mo.m01 / mo.m00,
                          mo.m00, perception::kNoteNoStuds, true});
    return;
  }
  bool all_bricks = true;
  for (const perception::FittedBrick& f : fitted) {
    if (!f.certain) continue;
    const size_t before = r.bricks.size();
    perception::AnalysePart(ctx, colour, f.mask, box, perception::PartKind::kFitted, contours);
    all_bricks = all_bricks && r.bricks.size() == before + 1;
    if (!all_bricks) break;
    Brick& b = r.bricks.back();
    all_bricks = b.graspable && !b.size.empty();
    b.note = "fitted cluster";
    // A fitted brick may be two offset along their seam, as a part read as one brick may. Its
    // edge along the cluster's other bricks is where the fit's pixel owner drew it, which two
    // offset fit more easily: the two must fit twice as well (clutter 19020: a 2x4 fitted beside
    // a 1x4 was explained 0.53 as well by two 1x4 offset 1.3 px).
    if (all_bricks) {
      if (const std::optional<perception::SeamCut> pair =
              perception::FindOffsetPair(ctx, colour, f.mask, box, b, kOffsetPairFittedGain))
        ReadCut(ctx, colour, f.mask, box, *pair, perception::PartKind::kFitted, "fitted cluster",
                contours);
    }
  }
  if (!all_bricks || r.rejected.size() != n_rejected) {
    first.Restore();
    return;
  }
  ShareTheClustersYaw(r.bricks, n_bricks, *ctx.camera);
  for (const perception::FittedBrick& f : fitted)
    if (!f.certain)
      perception::AnalysePart(ctx, colour, f.mask, box, perception::PartKind::kSplit, contours);
}

// When what AnalysePart made of a part (from n_bricks, n_rejected on) is one graspable family
// brick whose top shows the seam between two family bricks (see seam_cut.hpp), the two halves
// of the part on either side of it are read instead, if both are the family bricks the cut
// makes. Kept clutter frames 16000-21039, matched / false detections from colour, then with
// depth, against the rows' choice alone: rendered at four samples a pixel 2214/28 -> 2244/28
// and 2204/26 -> 2231/22; at one 2225/28 -> 2229/28 and 2218/26 -> 2221/26 (there a pixel
// does not resolve the gap, and few seams pass); the lighting frames' false detections
// 17/2 -> 19/4 at four, 21/1 -> 21/2 at one. Unseen clutter 24000-24079 at four: 729/14 ->
// 743/13 from colour. With no such seam, its outline may show two bricks side by side, offset
// along theirs (FindOffsetPair): those are read instead on the same terms.
void CutAtFamilySeam(const perception::BlobContext& ctx, const std::string& colour,
                     const cv::Mat& part, const cv::Rect& box, size_t n_bricks, size_t n_rejected,
                     std::vector<std::vector<cv::Point>>& contours) {
  DetectionResult& r = *ctx.result;
  if (r.bricks.size() != n_bricks + 1 || r.rejected.size() != n_rejected) return;
  const Brick whole = r.bricks.back();
  if (!whole.graspable || whole.size.empty()) return;
  if (const std::optional<perception::SeamCut> cut =
          perception::FindFamilySeam(ctx.bgr, whole, ctx.scale->px_per_m, ctx.config->family)) {
    ReadCut(ctx, colour, part, box, *cut, perception::PartKind::kSplit, "seam", contours);
  } else if (const std::optional<perception::SeamCut> pair = perception::FindOffsetPair(
                 ctx, colour, part, box, whole, perception::kOffsetPairGain)) {
    ReadCut(ctx, colour, part, box, *pair, perception::PartKind::kSplit, "offset pair", contours);
  }
}

// Whether what AnalysePart (and a cluster refit) made of a part, from n_bricks, n_rejected on,
// says it is not a rectangle: one connected shape, or rejected as not rectangular.
bool NotRectangular(const DetectionResult& r, size_t n_bricks, size_t n_rejected) {
  if (r.bricks.size() == n_bricks + 1 && r.rejected.size() == n_rejected)
    return r.bricks.back().note.rfind("connected shape, not", 0) == 0;
  if (r.bricks.size() == n_bricks && r.rejected.size() == n_rejected + 1)
    return r.rejected.back().reason.rfind("not rectangular", 0) == 0;
  return false;
}

// A glossy brick under a lamp shows a sheen: a band of its top face so nearly white that no
// colour class takes it (chroma under 5 deg after the white balance, the table's about 2), so
// the part's mask is ragged and fails the fill test (photo tomsep_train03: two red 2x2s read
// as one connected shape, and a blue 2x2 as another). The sheen is told from the table by
// the edges around it. A watershed of the patch is flooded from the part (eroded) and from
// all that is not it: the patch beyond its rectangle, the blob's other parts, and pixels of
// the other colour classes. It gives the unclassified pixels in the rectangle to the part up
// to the strongest edge between. The region is returned when it fills its rectangle better
// than the part did and what it added is a highlight: brighter than the part by
// kSheenBrighter (the photos' sheens 1.31-1.85 times their bricks' luminance; what the
// watershed adds in shadow, as beside a forearm's skin read as red in lighting seed 19002,
// 0.99-1.00). Otherwise empty.
constexpr double kSheenBrighter = 1.15;
cv::Mat WithSheen(const perception::BlobContext& ctx, const std::string& colour,
                  const cv::Mat& blob, const cv::Mat& part, const cv::Rect& box,
                  std::vector<std::vector<cv::Point>>& contours) {
  cv::RotatedRect rect;
  const double own_fill = perception::RectFill(part, contours, &rect);
  if (contours.empty()) return {};
  rect.size.width += 4.0f, rect.size.height += 4.0f;  // 2 px beyond the outermost pixels
  cv::Point2f corners[4];
  rect.points(corners);
  std::vector<cv::Point> outline;
  for (const cv::Point2f& c : corners) outline.emplace_back(cvRound(c.x), cvRound(c.y));
  cv::Mat in_rect = cv::Mat::zeros(part.size(), CV_8U), seed;
  cv::fillConvexPoly(in_rect, outline, 255);
  perception::Erode(part, seed, perception::RowKernel::Rect(3, 3));
  int own = 0;
  for (size_t k = 0; k < ctx.config->colours.size(); ++k)
    if (ctx.config->colours[k].name == colour) own = int(k) + 1;
  // Markers: 1 the part, 2 not the part, 0 for the watershed to decide: the part's edge, and
  // unclassified pixels or ones of the part's colour in its rectangle but not in the blob.
  const cv::Mat patch = ctx.bgr(box).clone();
  cv::Mat markers(part.size(), CV_32S, cv::Scalar(2));
  for (int y = 0; y < part.rows; ++y) {
    const uint8_t* in = in_rect.ptr<uint8_t>(y);
    const uint8_t* on = part.ptr<uint8_t>(y);
    const uint8_t* in_blob = blob.ptr<uint8_t>(y);
    const uint8_t* s = seed.ptr<uint8_t>(y);
    const uint8_t* px = patch.ptr<uint8_t>(y);
    int* out = markers.ptr<int>(y);
    for (int x = 0; x < part.cols; ++x, px += 3) {
      if (s[x]) {
        out[x] = 1;
      } else if (on[x]) {
        out[x] = 0;
      } else if (in[x] && !in_blob[x]) {
        const int label = ctx.labels[ColourLut::Index(px[0], px[1], px[2])];
        if (label == 0 || label == own) out[x] = 0;
      }
    }
  }
  cv::watershed(patch, markers);
  cv::Mat region;
  cv::compare(markers, 1, region, cv::CMP_EQ);
  perception::Open(region, region, perception::RowKernel::Rect(3, 3));
  if (cv::countNonZero(region) <= cv::countNonZero(part)) return {};
  if (perception::RectFill(region, contours) <= own_fill) return {};
  cv::Mat grey;
  cv::cvtColor(patch, grey, cv::COLOR_BGR2GRAY);
  const double part_lum = cv::mean(grey, part)[0];
  const double added_lum = cv::mean(grey, region & ~part)[0];
  if (added_lum < kSheenBrighter * part_lum) return {};
  return region;
}

// A part read as one graspable brick may be two touching, one beside the other and offset
// along their seam (clutter 25059: two 2x2 3.7 mm apart along it, read as one 2x4 10 deg off
// theirs): the union's outline is no rectangle, and fills its rectangle less than a brick's
// does. It is fitted as a pair when its score (its fill, the size matched) is under
// kPairScore and its size is one that two stocked bricks together fill within the size
// tolerance.
// The gate saves time only: with every reading of a stocked pair's size fitted (half the 1375
// single readings on clutter 24000-26079), the detections there were the same as with the 11
// under 0.83 fitted (6 of them pairs), and Detect took 11% longer.
constexpr double kPairScore = 0.83;

bool MayBeTwoBricks(const DetectionResult& r, size_t n_bricks, size_t n_rejected,
                    const std::vector<FamilyMember>& family, double size_tolerance) {
  if (r.bricks.size() != n_bricks + 1 || r.rejected.size() != n_rejected) return false;
  const Brick& b = r.bricks.back();
  if (!b.graspable || b.size.empty() || (!b.note.empty() && b.note != "split") ||
      b.score >= kPairScore)
    return false;
  // The smallest two stocked bricks together are two of the smallest.
  double smallest = 1e9;
  for (const FamilyMember& m : family) smallest = std::min(smallest, m.length * m.width);
  return 2 * smallest <= b.length * b.width * (1 + size_tolerance) * (1 + size_tolerance);
}

// 5. Split a blob of one colour into touching bricks, then fit, measure and check each part;
// a part that is not a rectangle is tried again with its sheen (recover_sheen; once).
void AnalyseBlob(const perception::BlobContext& ctx, const std::string& colour, const cv::Mat& blob,
                 const cv::Rect& box, perception::SplitBuffers& split,
                 std::vector<std::vector<cv::Point>>& contours, bool recover_sheen = true) {
  DetectionResult& r = *ctx.result;
  // With a camera, a split none of whose parts is a brick is refused when the blob is
  // a brick or a clean rectangle (a row of bricks, measured whole in AnalysePart): the
  // valley between the stud rows of a 2x6 is not a seam between two (non-existent) 1x6.
  perception::SplitCheck keep_split;
  if (ctx.camera) {
    keep_split = [&](const cv::Mat& whole, const std::vector<cv::Mat>& pieces) {
      for (const cv::Mat& p : pieces) {
        if (perception::FamilyMatchOfPart(ctx, p, box, contours).member >= 0) return true;
      }
      const perception::PartMatch m = perception::FamilyMatchOfPart(ctx, whole, box, contours);
      return m.member < 0 && m.fill < kRowFill;
    };
  }
  // The split one level deep first. A blob it cuts, not into an L or T, is explained whole
  // as a cluster of family bricks sharing a yaw; the parts are measured, split as deep as
  // they go, when no fit is clearly better than one brick or another fit is as good (clutter
  // recall 0.870 -> 0.905 on seeds 10040-10079, 0.872 -> 0.882 on 100-139; yaw p95 5.7 -> 2.4
  // deg on 100-139). A fitted cluster's parts are not split further. (Fitting only after the
  // whole split, as before: 2 bricks fewer matched in each mode on the kept clutter frames
  // 16000-21039, the same on unseen 24000-24079, and 4% more of Detect's instructions.)
  const double min_part = 0.5 * ctx.min_area_px;
  auto fitted_whole = [&] {
    const size_t n_bricks = r.bricks.size();
    RefitAsCluster(ctx, colour, blob, box, *ctx.scale, ctx.config->family, n_bricks,
                   r.rejected.size(), contours);
    return r.bricks.size() > n_bricks;
  };
  const bool seams = !ctx.camera || ctx.scale->px_per_m * kStudPitch >= kSeamPitchPx;
  const cv::Mat under = seams ? ctx.bgr(box) : cv::Mat();
  std::vector<cv::Mat> parts = perception::SplitBlob(blob, under, min_part, split, keep_split, 1);
  // fit_tried: these parts are not an L or T, and the whole blob was not a fitted cluster.
  bool fit_tried = false;
  if (ctx.camera && parts.size() > 1 && !IsConnectedShape(parts, contours, &ctx)) {
    if (fitted_whole()) return;
    fit_tried = true;
  }
  const size_t first_level = parts.size();
  if (parts.size() > 1) {
    std::vector<cv::Mat> deeper;
    for (const cv::Mat& p : parts) {
      for (cv::Mat& q : perception::SplitBlob(p, under, min_part, split, keep_split, 4))
        deeper.push_back(std::move(q));
    }
    parts = std::move(deeper);
  }
  // Bricks of a cluster share their yaw; parts meeting at right angles are one
  // connected object (an L or T), reported whole and flagged not graspable. (Parts the first
  // level's check passed and no deeper cut changed are not checked again.)
  const bool checked = fit_tried && parts.size() == first_level;
  if (parts.size() > 1 && !checked && IsConnectedShape(parts, contours, &ctx)) {
    perception::AnalysePart(ctx, colour, blob, box, perception::PartKind::kConnected, contours);
    return;
  }
  // A blob whose first cut made an L or T but whose parts split deeper do not: fitted now.
  if (ctx.camera && parts.size() > 1 && !fit_tried && fitted_whole()) return;
  for (const cv::Mat& part : parts) {
    const size_t n_bricks = r.bricks.size(), n_rejected = r.rejected.size();
    perception::AnalysePart(
        ctx, colour, part, box,
        parts.size() > 1 ? perception::PartKind::kSplit : perception::PartKind::kWhole, contours);
    if (ctx.camera && NotABrick(r, n_bricks, n_rejected)) {
      RefitAsCluster(ctx, colour, part, box, *ctx.scale, ctx.config->family, n_bricks, n_rejected,
                     contours);
    } else if (ctx.camera && MayBeTwoBricks(r, n_bricks, n_rejected, ctx.config->family,
                                            ctx.config->size_tolerance)) {
      RefitAsCluster(ctx, colour, part, box, *ctx.scale, ctx.config->family, n_bricks, n_rejected,
                     contours, true);
    }
    if (ctx.camera) CutAtFamilySeam(ctx, colour, part, box, n_bricks, n_rejected, contours);
    if (recover_sheen && NotRectangular(r, n_bricks, n_rejected)) {
      const cv::Mat region = WithSheen(ctx, colour, blob, part, box, contours);
      if (region.empty()) continue;
      FirstReading first(r, n_bricks, n_rejected);
      AnalyseBlob(ctx, colour, region, box, split, contours, false);
      // Kept only when every piece of the region is a graspable brick.
      bool all_bricks = r.bricks.size() > n_bricks && r.rejected.size() == n_rejected;
      for (size_t i = n_bricks; i < r.bricks.size(); ++i)
        all_bricks = all_bricks && r.bricks[i].graspable;
      if (!all_bricks) first.Restore();
    }
  }
}

// A blob larger than kPaleBlobArea of the family's largest bricks with less than kPaleShare
// of its pixels deeply coloured (ColourLut::kDeepChromaDeg) is a tint, not bricks.
constexpr double kPaleBlobArea = 2.0;
constexpr double kPaleShare = 0.5;

// The connected pieces, of at least min_area pixels, of a blob's saturated pixels (opened 3x3).
std::vector<cv::Mat> SaturatedPieces(const cv::Mat& core, double min_area) {
  cv::Mat opened;
  perception::Open(core, opened, perception::RowKernel::Rect(3, 3));
  std::vector<std::vector<cv::Point>> outlines;
  cv::findContours(opened, outlines, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  std::vector<cv::Mat> pieces;
  for (size_t i = 0; i < outlines.size(); ++i) {
    if (cv::contourArea(outlines[i]) < min_area) continue;
    pieces.push_back(cv::Mat::zeros(core.size(), CV_8U));
    cv::drawContours(pieces.back(), outlines, int(i), 255, cv::FILLED);
  }
  return pieces;
}

}  // namespace

DetectionResult Perception::Detect(const cv::Mat& bgr, const CameraModel* camera,
                                   const cv::Mat& depth) {
  ThrowUnless(!bgr.empty(), "detect: empty image");
  ThrowUnless(bgr.type() == CV_8UC3, "detect: image must be 8-bit, 3 channels (BGR)");
  if (camera) {
    ThrowUnless(bgr.cols == camera->width && bgr.rows == camera->height,
                "detect: image is " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) +
                    " but the camera model is " + std::to_string(camera->width) + "x" +
                    std::to_string(camera->height));
  }
  ThrowUnless(depth.empty() || (depth.type() == CV_32F && depth.size() == bgr.size()),
              "detect: depth must be CV_32F of the image's size");
  Workspace& ws = *ws_;
  DetectionResult result;

  // 1. Crop: the image of the table region (camera), or the configured ROI, or everything.
  const cv::Rect whole(0, 0, bgr.cols, bgr.rows);
  if (camera) {
    result.crop = perception::TableCrop(*camera, config_.table, config_.family) & whole;
  } else {
    result.crop = config_.roi ? (*config_.roi & whole) : whole;
  }
  if (result.crop.area() == 0) return result;
  const cv::Mat crop = bgr(result.crop);

  // 2. Normalise: white balance against the table, then the unit-RGB-vector classes (LUT).
  const std::array<float, 3> gains = config_.white_balance
                                         ? perception::WhiteBalanceGains(crop, ws.samples)
                                         : std::array<float, 3>{1, 1, 1};
  ws.lut.Build(config_.colours, gains);

  // Sizes in pixels: from the family through the camera, or a fraction of the crop.
  const perception::PixelScale scale =
      camera ? perception::EstimateScale(*camera, config_.table, result.crop, config_.family)
             : perception::PixelScale{};
  const double min_area =
      camera ? scale.min_brick_area_px : config_.min_area_frac * result.crop.area();
  const double max_hole = kMaxHoleArea * scale.px_per_m * scale.px_per_m;  // 0 without a camera

  // 3. Segment at reduced resolution.
  int f = config_.downsample;
  if (f == 0) f = result.crop.width >= 480 ? 2 : 1;
  CoarseLabels(crop, f, ws.lut, ws.labels, ws.column_sums);

  // The table's median colour is what the white balance maps to white.
  const double table_lum =
      config_.white_balance ? 0.25 * 255 * (1 / gains[2] + 2 / gains[1] + 1 / gains[0]) : 0.0;
  perception::BlobContext ctx{
      bgr,           depth,         camera,  &config_, &scale, min_area, ws.lut.opponent(),
      ws.lut.data(), ws.lut.core(), &result, table_lum};
  for (size_t k = 0; k < config_.colours.size(); ++k) {
    const int label = static_cast<int>(k) + 1;
    cv::compare(ws.labels, label, ws.coarse_mask, cv::CMP_EQ);
    cv::findContours(ws.coarse_mask, ws.coarse_contours, cv::RETR_EXTERNAL,
                     cv::CHAIN_APPROX_SIMPLE);
    for (size_t ci = 0; ci < ws.coarse_contours.size(); ++ci) {
      auto& coarse = ws.coarse_contours[ci];
      const double coarse_area = cv::contourArea(coarse) * f * f;
      if (coarse_area < 0.5 * min_area) {
        if (coarse_area >= 0.1 * min_area) {
          const cv::Rect r = cv::boundingRect(coarse);
          result.rejected.push_back(
              {config_.colours[k].name, result.crop.x + f * (r.x + 0.5 * r.width),
               result.crop.y + f * (r.y + 0.5 * r.height), coarse_area, "too small"});
        }
        continue;
      }
      // 4. Refine at full resolution inside the coarse blob's box, gated by the coarse blob.
      const cv::Rect cb = cv::boundingRect(coarse);
      const int pad = 2 * f + 2;
      const cv::Rect box = cv::Rect(result.crop.x + f * cb.x - pad, result.crop.y + f * cb.y - pad,
                                    f * cb.width + 2 * pad, f * cb.height + 2 * pad) &
                           result.crop;
      const bool dark_between = FineMask(bgr, box, ws.lut, label, ws.fine_mask, ws.fine_core);
      ws.gate = cv::Mat::zeros(box.size(), CV_8U);
      for (cv::Point& p : coarse) {
        p = cv::Point(result.crop.x + f * p.x + f / 2 - box.x,
                      result.crop.y + f * p.y + f / 2 - box.y);
      }
      // The coarse blob and a margin of f pixels around it: a square's margin, not the disc's
      // of an outline drawn 2f + 1 thick, which took 6% of a pixel-mode frame (callgrind).
      cv::drawContours(ws.gate, ws.coarse_contours, int(ci), 255, cv::FILLED);
      perception::Dilate(ws.gate, ws.gate, perception::RowKernel::Rect(2 * f + 1, 2 * f + 1));
      cv::bitwise_and(ws.fine_mask, ws.gate, ws.fine_mask);
      // Dark holes in the blob's deeply saturated core, up to two studs' tops in size, are
      // filled before the opening: stud shadows too dark for the colour table to tell their hue
      // left a diagonal line of holes across a blue 2x4, and the opening cut it there (lighting
      // seed 14003). Only dark ones: the speckle of skin tones read as red on a forearm has
      // bright holes (seed 5008). Only the deep core's: a bin wall's grey, tinted blue by a
      // warm light's balance, is a speckle of pale blue with dark holes (seeds 14011, 15008).
      // Only small ones, and only with a camera to say how small: the seam between two dark
      // blue bricks that touch is a dark hole too (photo tomsep_train06).
      if (max_hole > 0 && dark_between) {
        cv::compare(ws.fine_core, 128, ws.filled, cv::CMP_GT);
        cv::bitwise_and(ws.filled, ws.gate, ws.filled);
        cv::findContours(ws.filled, ws.fine_contours, ws.hierarchy, cv::RETR_CCOMP,
                         cv::CHAIN_APPROX_SIMPLE);
        ws.filled = cv::Mat::zeros(box.size(), CV_8U);
        for (size_t hi = 0; hi < ws.fine_contours.size(); ++hi) {
          if (ws.hierarchy[hi][3] >= 0 && cv::contourArea(ws.fine_contours[hi]) <= max_hole)
            cv::drawContours(ws.filled, ws.fine_contours, int(hi), 255, cv::FILLED);
        }
        cv::inRange(bgr(box), cv::Scalar(0, 0, 0), cv::Scalar::all(kDarkRaw - 1), ws.dark);
        cv::bitwise_and(ws.filled, ws.dark, ws.filled);
        cv::bitwise_or(ws.fine_mask, ws.filled, ws.fine_mask);
      }
      perception::Open(ws.fine_mask, ws.fine_mask, perception::RowKernel::Rect(3, 3));
      cv::findContours(ws.fine_mask, ws.fine_contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
      for (size_t fi = 0; fi < ws.fine_contours.size(); ++fi) {
        const double area = cv::contourArea(ws.fine_contours[fi]);
        if (area < 0.5 * min_area) continue;
        ws.blob = cv::Mat::zeros(box.size(), CV_8U);
        cv::drawContours(ws.blob, ws.fine_contours, int(fi), 255, cv::FILLED);
        // A tint of the colour on the table, not bricks, is rejected whole, and the pieces of
        // it that are coloured enough are read alone: a brick may stand in it.
        auto read_tint = [&](const char* why, const cv::Mat& coloured) {
          const cv::Rect r = cv::boundingRect(ws.fine_contours[fi]);
          result.rejected.push_back({config_.colours[k].name, box.x + r.x + 0.5 * r.width,
                                     box.y + r.y + 0.5 * r.height, area, why, true});
          for (const cv::Mat& piece : SaturatedPieces(coloured, 0.5 * min_area))
            AnalyseBlob(ctx, config_.colours[k].name, piece, box, ws.split, ws.part_contours);
        };
        // No saturated core: a tinted shadow (lighting seed 14009: a blue 2x4 half in the arm's
        // shadow band, which the warm light's balance makes a pale blue, is the core's own blob).
        if (config_.colours[k].core_min_chroma_deg > 0) {
          cv::bitwise_and(ws.fine_core, ws.blob, ws.filled);
          if (cv::countNonZero(ws.filled) < std::max(6.0, 0.1 * area)) {
            read_tint("too grey: no saturated core (a tinted shadow?) ", ws.filled);
            continue;
          }
        }
        // Mostly pale and larger than bricks: the same, its deeply coloured pieces read alone
        // (lighting 25001, 25013: 13 -> 5 false detections from colour on 25000-25079; nothing
        // else changed on the kept frames 16000-21039, 24000-24079 or 26000-26079, in either
        // scene).
        if (camera && area > kPaleBlobArea * scale.max_brick_area_px) {
          cv::compare(ws.fine_core, 255, ws.filled, cv::CMP_EQ);
          cv::bitwise_and(ws.filled, ws.blob, ws.filled);
          if (cv::countNonZero(ws.filled) < kPaleShare * area) {
            read_tint("mostly pale: a tint of its colour (a shadow?)", ws.filled);
            continue;
          }
        }
        AnalyseBlob(ctx, config_.colours[k].name, ws.blob, box, ws.split, ws.part_contours);
      }
    }
  }
  DropPiecesOfGrownBricks(result.bricks);
  return result;
}

}  // namespace brickkit
