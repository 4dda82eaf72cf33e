#include "perception/geometry.hpp"

#include "brickkit/brick_family.hpp"
#include "perception/colour_lut.hpp"
#include "perception/seam_cut.hpp"
#include "perception/small_morph.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <optional>

namespace brickkit::perception {

namespace {

// A flat brick's top in depth is its height plus the studs' 1.8 mm; lower than its height by
// more than this, it is no flat brick.
constexpr double kFlatTopSlack = 0.001;  // m

double MaxHeight(const std::vector<FamilyMember>& family) {
  double h = 0.0096;
  for (const FamilyMember& s : family) h = std::max(h, s.height);
  return h;
}

double TypicalHeight(const std::vector<FamilyMember>& family) {
  if (family.empty()) return 0.0096;
  std::vector<double> h;
  for (const FamilyMember& s : family) h.push_back(s.height);
  std::nth_element(h.begin(), h.begin() + h.size() / 2, h.end());
  return h[h.size() / 2];
}

std::string Mm(double metres) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", metres * 1000.0);
  return buf;
}

// Median height in B of the depth pixels under the part (every other pixel); NaN if none.
double TopHeightFromDepth(const cv::Mat& depth, const CameraModel& camera, const cv::Mat& part,
                          const cv::Rect& box) {
  std::vector<double> z;
  for (int y = 0; y < part.rows; y += 2) {
    const uint8_t* m = part.ptr<uint8_t>(y);
    const float* d = depth.ptr<float>(box.y + y) + box.x;
    for (int x = 0; x < part.cols; x += 2) {
      if (!m[x] || !(d[x] > 0) || !std::isfinite(d[x])) continue;
      z.push_back(camera.PointAtDepth_B(box.x + x, box.y + y, d[x]).z());
    }
  }
  if (z.size() < 3) return std::nan("");
  // The 90th percentile: side faces and the table around the edges pull the median down, and
  // the studs' tops are 28% of a flat brick's top face, so the upper quartile read the body's
  // top (1.7 mm lower) on 111 of 1367 bricks of the kept clutter frames 16000-21039 and on 7
  // of 36 turns in TopHeight.AFlatBricksTopIsItsStudsAtEveryYaw, and the grasp went 1.7 mm
  // lower (demo2 seed 26: missed, the brick thrown off the table). Now all read the studs.
  const size_t q = z.size() * 9 / 10;
  std::nth_element(z.begin(), z.begin() + q, z.end());
  return z[q];
}

// The family's member of the largest top face, or null for an empty family.
const FamilyMember* LargestMember(const std::vector<FamilyMember>& family) {
  const FamilyMember* largest = nullptr;
  for (const FamilyMember& f : family)
    if (!largest || f.length * f.width > largest->length * largest->width) largest = &f;
  return largest;
}

// The part grown in depth: the pixels of box whose point in B lies within kTopBand of z_top
// and that the colour table gives to no other class, connected to the part. A brick's top in
// a shadow or under a dim coloured light loses its colour towards its edges, not its height.
constexpr double kTopBand = 0.0025;  // m
cv::Mat GrowInDepth(const BlobContext& ctx, const cv::Mat& part, const cv::Rect& box,
                    double z_top) {
  const CameraModel& cam = *ctx.camera;
  // The part's class: the most common label among its pixels.
  std::array<int, 256> votes{};
  cv::Mat allowed(part.size(), CV_8U);
  for (int y = 0; y < part.rows; ++y) {
    const uint8_t* m = part.ptr<uint8_t>(y);
    const uint8_t* p = ctx.bgr.ptr<uint8_t>(box.y + y) + 3 * box.x;
    for (int x = 0; x < part.cols; ++x, p += 3)
      if (m[x]) ++votes[ctx.labels[ColourLut::Index(p[0], p[1], p[2])]];
  }
  votes[0] = 0;
  const int label = int(std::max_element(votes.begin(), votes.end()) - votes.begin());
  for (int y = 0; y < part.rows; ++y) {
    const uint8_t* p = ctx.bgr.ptr<uint8_t>(box.y + y) + 3 * box.x;
    const float* d = ctx.depth.ptr<float>(box.y + y) + box.x;
    uint8_t* a = allowed.ptr<uint8_t>(y);
    for (int x = 0; x < part.cols; ++x, p += 3) {
      const int l = ctx.labels[ColourLut::Index(p[0], p[1], p[2])];
      a[x] = 0;
      if ((l != 0 && l != label) || !(d[x] > 0) || !std::isfinite(d[x])) continue;
      a[x] =
          std::abs(cam.PointAtDepth_B(box.x + x, box.y + y, d[x]).z() - z_top) < kTopBand ? 255 : 0;
    }
  }
  allowed |= part;
  cv::Mat labels;
  const int n = cv::connectedComponents(allowed, labels, 4, CV_32S);
  std::vector<bool> keep(n, false);
  for (int y = 0; y < part.rows; ++y) {
    const uint8_t* m = part.ptr<uint8_t>(y);
    const int* l = labels.ptr<int>(y);
    for (int x = 0; x < part.cols; ++x)
      if (m[x]) keep[l[x]] = true;
  }
  cv::Mat grown = cv::Mat::zeros(part.size(), CV_8U);
  for (int y = 0; y < part.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    uint8_t* g = grown.ptr<uint8_t>(y);
    for (int x = 0; x < part.cols; ++x)
      if (l[x] > 0 && keep[l[x]]) g[x] = 255;
  }
  Open(grown, grown, RowKernel::Rect(3, 3));
  return grown;
}

// Occlusion in depth: the share of the ring just outside the part (2 px) whose height in B is
// above z_above. A brick's ring is table, its own side faces and shadow, or a neighbour of at
// most a brick's height more (one stacked, one on its side: under 1.5 cm).
// Measured on lighting seeds 10040-10079 (forearm over bricks): bricks 67-89% visible have
// 0.21-0.30 of the ring covered, pieces 22% visible 0.38-0.39; a brick in the open 0.
constexpr double kStudHeight = 0.0017;  // a stud above the brick's top face, m
// A part matched to one member with more than this relative error is tried as a row of
// bricks too (0.15 let a 2x4 and a 2x3 end to end, measured at their top in depth, pass as
// one 2x6; 0.10 measured the same on lighting seeds 100-139, 5000-5009, 10040-10079).
constexpr double kRowErr = 0.10;
constexpr double kCoverRise = 0.015;    // m above the part's top
constexpr double kPartlyHidden = 0.15;  // share of the ring: partly hidden, no row
constexpr double kMostlyHidden = 0.34;  // share of the ring: mostly hidden, rejected
constexpr double kSideHidden = 0.5;     // share of a side's outside: something taller past it
constexpr double kOnTheTable = 0.004;   // m: a part's top below this is the table's
double CoveredShare(const cv::Mat& depth, const CameraModel& camera, const cv::Mat& part,
                    const cv::Rect& box, double z_above) {
  cv::Mat ring;
  Dilate(part, ring, RowKernel::Rect(5, 5));
  int n = 0, above = 0;
  for (int y = 0; y < part.rows; ++y) {
    const uint8_t* r = ring.ptr<uint8_t>(y);
    const uint8_t* m = part.ptr<uint8_t>(y);
    const float* d = depth.ptr<float>(box.y + y) + box.x;
    for (int x = 0; x < part.cols; ++x) {
      if (!r[x] || m[x] || !(d[x] > 0) || !std::isfinite(d[x])) continue;
      ++n;
      above += camera.PointAtDepth_B(box.x + x, box.y + y, d[x]).z() > z_above;
    }
  }
  return n ? double(above) / n : 0.0;
}

// The share of each side of rect (image pixels; side i runs from corner i to corner i + 1 of
// rect.points) whose outside, sampled 3 px beyond it at seven points along it, is above z_above
// in B. Samples with no depth are left out; a side with none has share 0.
std::array<double, 4> SideCover(const cv::Mat& depth, const CameraModel& camera,
                                const cv::RotatedRect& rect, double z_above) {
  cv::Point2f c[4];
  rect.points(c);
  std::array<double, 4> share{};
  for (int i = 0; i < 4; ++i) {
    const cv::Point2f a = c[i], b = c[(i + 1) % 4];
    cv::Point2f out(b.y - a.y, a.x - b.x);  // a normal of the side
    const float n = std::hypot(out.x, out.y);
    if (n < 1) continue;
    out *= 1.0f / n;
    if (out.dot(0.5f * (a + b) - rect.center) < 0) out = -out;
    int valid = 0, above = 0;
    for (int k = 0; k < 7; ++k) {
      const cv::Point2f p = a + (b - a) * (0.15f + 0.7f * k / 6.0f) + 3.0f * out;
      const int u = cvRound(p.x), v = cvRound(p.y);
      if (u < 0 || v < 0 || u >= depth.cols || v >= depth.rows) continue;
      const float d = depth.at<float>(v, u);
      if (!(d > 0) || !std::isfinite(d)) continue;
      ++valid;
      above += camera.PointAtDepth_B(u, v, d).z() > z_above;
    }
    if (valid) share[i] = double(above) / valid;
  }
  return share;
}

// Whether a brick of the family could continue past one side of a part measured e_along x
// e_side m (e_side: the side's length, e_along: the part's extent at right angles to it): a
// member with a side of e_side's and the other longer than e_along by half a stud's pitch.
bool LongerMemberPast(const std::vector<FamilyMember>& family, double e_along, double e_side,
                      double tolerance) {
  constexpr double kLonger = 0.004;  // m
  for (const FamilyMember& f : family) {
    if ((std::abs(f.width - e_side) <= tolerance * f.width && f.length > e_along + kLonger) ||
        (std::abs(f.length - e_side) <= tolerance * f.length && f.width > e_along + kLonger))
      return true;
  }
  return false;
}

// The rectangle of a part from its coverage-weighted moments: interior pixels weigh 1, the
// part's edge pixels and the unlabelled ring just outside it weigh their coverage (opponent
// magnitude over the interior's median), so a blurred or anti-aliased edge is measured at its
// true position. For a uniform rectangle the variance along a side of length s is s^2 / 12.
// Orientation from the principal axis unless the part is nearly square (then fallback's).
// A part's bounding box (own, in its patch) grown by margin px, within the patch: the
// morphology and the loops below reach no farther (a 5 x 5 kernel, 2 px), so they are run
// there alone, with the same results as over the whole patch.
cv::Rect AroundPart(const cv::Rect& own, int margin, const cv::Size& patch) {
  return cv::Rect(own.x - margin, own.y - margin, own.width + 2 * margin, own.height + 2 * margin) &
         cv::Rect(cv::Point(0, 0), patch);
}

cv::RotatedRect SoftRect(const cv::Mat& part, const cv::Rect& own, const cv::Mat& bgr,
                         const cv::Rect& box, const uint8_t* opponent, const uint8_t* labels,
                         const cv::RotatedRect& fallback) {
  const cv::Rect r = AroundPart(own, 2, part.size());
  cv::Mat inner, outer;
  Erode(part(r), inner, RowKernel::Rect(3, 3));
  Dilate(part(r), outer, RowKernel::Rect(3, 3));
  int hist[256] = {};
  int n_inner = 0;
  for (int y = r.y; y < r.y + r.height; ++y) {
    const uint8_t* in = inner.ptr<uint8_t>(y - r.y);
    const uint8_t* p = bgr.ptr<uint8_t>(box.y + y) + 3 * box.x;
    for (int x = r.x; x < r.x + r.width; ++x) {
      if (in[x - r.x])
        ++hist[opponent[ColourLut::Index(p[3 * x], p[3 * x + 1], p[3 * x + 2])]], ++n_inner;
    }
  }
  if (n_inner < 8) return fallback;
  int ref = 255;
  for (int i = 0, acc = 0; i < 256; ++i) {
    acc += hist[i];
    if (2 * acc >= n_inner) {
      ref = std::max(i, 8);
      break;
    }
  }
  double m0 = 0, mx = 0, my = 0, mxx = 0, mxy = 0, myy = 0;
  for (int y = r.y; y < r.y + r.height; ++y) {
    const uint8_t* in = inner.ptr<uint8_t>(y - r.y);
    const uint8_t* on = part.ptr<uint8_t>(y);
    const uint8_t* out = outer.ptr<uint8_t>(y - r.y);
    const uint8_t* p = bgr.ptr<uint8_t>(box.y + y) + 3 * box.x;
    for (int x = r.x; x < r.x + r.width; ++x) {
      if (!out[x - r.x]) continue;
      double w = 1;
      if (!in[x - r.x]) {
        const int idx = ColourLut::Index(p[3 * x], p[3 * x + 1], p[3 * x + 2]);
        w = std::min(1.0, double(opponent[idx]) / ref);
        // Outside the part only unclassified pixels, and only as partly covered ones: a
        // neighbour of another colour or a touching brick of this one is not this brick.
        if (!on[x] && (labels[idx] != 0 || w > 0.5)) continue;
      }
      m0 += w, mx += w * x, my += w * y;
      mxx += w * x * x, mxy += w * x * y, myy += w * y * y;
    }
  }
  if (m0 < 8) return fallback;
  const double cx = mx / m0, cy = my / m0;
  const double sxx = mxx / m0 - cx * cx + 1.0 / 12, syy = myy / m0 - cy * cy + 1.0 / 12;
  const double sxy = mxy / m0 - cx * cy;
  const double half_diff = 0.5 * (sxx - syy);
  const double root = std::sqrt(half_diff * half_diff + sxy * sxy);
  const double l1 = 0.5 * (sxx + syy) + root, l2 = 0.5 * (sxx + syy) - root;
  double angle = 0.5 * std::atan2(2 * sxy, sxx - syy);
  // Nearly square (aspect below 1.4): the principal axis is ill-defined, take the fallback's.
  if (l2 <= 0 || l1 < 1.4 * 1.4 * l2) {
    angle = fallback.angle * M_PI / 180.0;
  }
  const double ca = std::cos(angle), sa = std::sin(angle);
  const double va = ca * ca * sxx + 2 * ca * sa * sxy + sa * sa * syy;
  const double vb = sa * sa * sxx - 2 * ca * sa * sxy + ca * ca * syy;
  return cv::RotatedRect(cv::Point2f(float(box.x + cx), float(box.y + cy)),
                         cv::Size2f(float(std::sqrt(12 * va)), float(std::sqrt(12 * vb))),
                         float(angle * 180.0 / M_PI));
}

// The long axis of rect refined from the part's contour: a straight line fitted (least squares,
// across on along) to each long side's points away from the corners, the two slopes averaged.
// NaN when the rectangle is nearly square or a side has too few points.
double EdgeAxisDeg(const std::vector<cv::Point>& contour, const cv::RotatedRect& r) {
  const bool width_long = r.size.width >= r.size.height;
  const double a = (r.angle + (width_long ? 0.0 : 90.0)) * M_PI / 180.0;
  const double L = std::max(r.size.width, r.size.height), W = std::min(r.size.width, r.size.height);
  if (L < 1.3 * W || L < 12) return std::nan("");
  const double dx = std::cos(a), dy = std::sin(a);
  double slope_sum = 0;
  int sides = 0;
  for (int side = -1; side <= 1; side += 2) {
    double n = 0, st = 0, sn = 0, stt = 0, stn = 0;
    for (const cv::Point& p : contour) {
      const double x = p.x - r.center.x, y = p.y - r.center.y;
      const double t = x * dx + y * dy, m = -x * dy + y * dx;
      if (m * side < 0.25 * W || std::abs(t) > 0.5 * L - 0.35 * W) continue;
      n += 1, st += t, sn += m, stt += t * t, stn += t * m;
    }
    const double var = stt - st * st / std::max(n, 1.0);
    if (n < 6 || var <= 0) return std::nan("");
    slope_sum += (stn - st * sn / n) / var;
    ++sides;
  }
  const double correction = std::atan(slope_sum / sides);
  if (std::abs(correction) > 6.0 * M_PI / 180.0) return std::nan("");
  return (a + correction) * 180.0 / M_PI;
}

// A part pixel short of its class's core (a tinted shadow or a dark side face) counts as half
// a brick pixel in the outline fit (lighting seeds 100-139: one false 2x3 pair gone, yaw p95
// 2.03 -> 1.95 deg; 0.7 measured as 0).
constexpr float kSoft = 0.5f;

// FindOffsetPair: a brick's outline fitted worse than this (mean squared coverage error of its
// ring) is fitted as two as well; the two are taken when they fit within the caller's gain
// (kOffsetPairGain) of the one's error, offset along their seam by kOffsetPairMinShear px or
// more (less is a pair whose union is the brick's outline: the image cannot tell them from
// it). On clutter 24000-30079 the outlines of whole bricks read as 2x4 fitted at 0.035 (median)
// and 0.057 (p95); of the pairs read as one, a third over 0.1.
constexpr double kOffsetPairGate = 0.06, kOffsetPairMinShear = 0.7;

// The Levenberg-Marquardt step of the first N parameters, (J^T J + lambda (diag J^T J + 1e-3))
// x = -J^T r, in fixed-size matrices: no allocation per try.
template <int N>
Eigen::Matrix<double, N, 1> DampedStep(const Eigen::Matrix<double, 5, 5>& jtj,
                                       const Eigen::Matrix<double, 5, 1>& jtr, double lambda) {
  Eigen::Matrix<double, N, N> m = jtj.topLeftCorner<N, N>();
  m.diagonal() += lambda * (jtj.diagonal().template head<N>().array() + 1e-3).matrix();
  return m.ldlt().solve(-jtr.head<N>());
}

// Whether the image pixel (x, y) is of the class label but no 3x3 square of that class holds
// it: the opening of the class mask took it off, and a blob lacks it. Those are the brick's
// pixels where its outline is a staircase one pixel deep: the corners and ends of a brick
// turned from the pixel grid, most of a thin one's end (a 1x4 at 45 deg measured 1.5 px short
// of its 21.1 px top by the outline fit without them, a row of two 1x4 2.2 px short).
// Counting them, the free fit's median length error on clutter 30000-30039 went -0.58 -> -0.12
// px (1x4), -0.26 -> -0.10 (2x4), -0.14 -> -0.01 (2x2); yaw p95 on the 12 clutter sets
// (16000-21039, 24000-30079) 1.30-2.38 -> 0.99-1.94 deg from colour and 1.30-2.13 -> 0.99-1.86
// with depth, lighting's 1.50-1.94 -> 0.75-1.17 in both; matched / false, colour then depth:
// kept clutter 16000-21039 2334/3, 2332/2 -> 2334/3, 2334/1; 24000-30079 (4785) 4673/19,
// 4668/10 -> 4674/18, 4675/11 (30002: a 2x3 and a 2x4 end to end now read as 2x2, 2x2, 2x3,
// 0.2 mm apart in length); lighting the same within one either way.
bool OpenedAway(const cv::Mat& bgr, const uint8_t* labels, int label, int x, int y) {
  auto of_class = [&](int u, int v) {
    if (u < 0 || v < 0 || u >= bgr.cols || v >= bgr.rows) return false;
    const uint8_t* q = bgr.ptr<uint8_t>(v) + 3 * u;
    return labels[ColourLut::Index(q[0], q[1], q[2])] == label;
  };
  if (label <= 0 || !of_class(x, y)) return false;
  for (int y0 = y - 2; y0 <= y; ++y0) {
    for (int x0 = x - 2; x0 <= x; ++x0) {
      bool full = true;
      for (int j = 0; j < 3 && full; ++j)
        for (int i = 0; i < 3 && full; ++i) full = of_class(x0 + i, y0 + j);
      if (full) return false;
    }
  }
  return true;
}

// The colour table's label of the class named colour (1-based, as ClassifyRgb's), or 0.
int ClassLabel(const PerceptionConfig& cfg, const std::string& colour) {
  for (size_t i = 0; i < cfg.colours.size(); ++i)
    if (cfg.colours[i].name == colour) return int(i) + 1;
  return 0;
}

// The pixels 1 px either side of a part's edge (own: its bounding box in the patch), in the
// part's frame, as arrays (so that loops over them vectorise), each valued as the outline fit
// weighs it: 1 for a part pixel in its class's core, kSoft for one short of it, 1 for one the
// mask's opening took off (OpenedAway), 0 for the rest.
struct OutlineRing {
  std::vector<float> x, y, value;
};
OutlineRing RingOf(const cv::Mat& part, const cv::Rect& own, const cv::Mat& bgr,
                   const cv::Rect& box, const uint8_t* core, const uint8_t* labels, int label) {
  const cv::Rect r = AroundPart(own, 2, part.size());
  cv::Mat inner, outer;
  Erode(part(r), inner, RowKernel::Rect(3, 3));
  Dilate(part(r), outer, RowKernel::Rect(3, 3));
  OutlineRing ring;
  for (int y = r.y; y < r.y + r.height; ++y) {
    const uint8_t* m = part.ptr<uint8_t>(y);
    const uint8_t* in = inner.ptr<uint8_t>(y - r.y);
    const uint8_t* out = outer.ptr<uint8_t>(y - r.y);
    const uint8_t* px = bgr.ptr<uint8_t>(box.y + y) + 3 * (box.x + r.x);
    for (int x = r.x; x < r.x + r.width; ++x, px += 3) {
      if (!out[x - r.x] || in[x - r.x]) continue;
      float value = 0;
      if (m[x]) {
        value = (!kSoft || core[ColourLut::Index(px[0], px[1], px[2])]) ? 1.0f : kSoft;
      } else if (OpenedAway(bgr, labels, label, box.x + x, box.y + y)) {
        value = 1.0f;
      }
      ring.x.push_back(float(x)), ring.y.push_back(float(y)), ring.value.push_back(value);
    }
  }
  return ring;
}

// Refines a brick's rectangle (image pixels; part's pixels at part_origin in bgr) by fitting
// its outline to the part. The blob is the top face and the side faces turned to the camera:
// the top face swept towards the nadir's image by sweep (px), a hexagon. A pixel's predicted
// coverage is its signed distance to that hexagon, clamped to [0, 1]; Levenberg-Marquardt
// finds the centre, angle and sides that minimise the squared coverage error, then, when the
// sides are within 15% of a family member's (sides_px: top faces, long side first), the centre
// and angle with that member's sides (a start within 10% of one goes to that fit at once). Moments
// and edge lines measure a small brick's axis with a bias from the side faces and corners; the fit
// models both (lighting yaw p95 3.48 -> 1.95 deg, seeds 100-139; 33 us a brick on the bench).
// labels: the colour table's classes; label: the part's class (1-based; see OpenedAway).
// *ring_error: the fit's mean squared coverage error over the ring (-1: too few pixels to fit).
cv::RotatedRect FitOutline(const cv::Mat& part, const cv::Rect& own, const cv::Mat& bgr,
                           const cv::Rect& box, const uint8_t* core, const uint8_t* labels,
                           int label, const cv::Point2f& part_origin, const cv::RotatedRect& start,
                           const cv::Point2f& sweep, const std::vector<cv::Size2f>& sides_px,
                           double* ring_error) {
  // Only pixels near the outline can change their predicted coverage as the fit moves from a
  // start as close as SoftRect's: the ring 1 px either side of the part's edge. Against 2 px
  // either side, on the kept frames 16000-21039: clutter matched 2217 -> 2218 (colour) and
  // 2210 -> 2212 (depth), false 33 -> 32 and 31 -> 30, the mean yaw p95 2.30 -> 2.22 and
  // 2.29 -> 2.19 deg; lighting's 1.79 -> 1.75 deg; Detect 5% fewer instructions.
  const OutlineRing ring = RingOf(part, own, bgr, box, core, labels, label);
  const std::vector<float>&ring_x = ring.x, &ring_y = ring.y, &ring_value = ring.value;
  const size_t count = ring_x.size();
  *ring_error = -1;
  if (count < 12) return start;
  // The parameters: centre (px, in the part), angle (rad), half sides (px).
  double p[5] = {start.center.x - part_origin.x, start.center.y - part_origin.y,
                 start.angle * M_PI / 180.0, 0.5 * start.size.width, 0.5 * start.size.height};
  const double sx = sweep.x, sy = sweep.y, sn = std::hypot(sx, sy);
  // Each ring pixel's predicted coverage less its value, and (jac, when given) its derivatives
  // by the five parameters. A pixel's signed distance is that of the hexagon's half-plane it
  // lies furthest outside: the rectangle's four sides (normals +-a, +-b) and the two sides
  // parallel to the sweep (support function of rectangle + segment).
  std::vector<float> dist(count), res(count), res_try(count);
  std::vector<int> nearest(count);
  std::vector<Eigen::Matrix<float, 5, 1>> jac(count), jac_try(count);
  auto residuals = [&](const double* q, std::vector<float>& out,
                       std::vector<Eigen::Matrix<float, 5, 1>>* jac_out) {
    const double ca = std::cos(q[2]), sa = std::sin(q[2]);
    struct Plane {
      float nx, ny, off;
      float d_angle_x, d_angle_y, d_angle_c;  // d(distance)/d(angle) = dx x + dy y + dc
      float d_half_l, d_half_w;               // d(distance)/d(half sides)
    };
    Plane planes[6];
    int n = 0;
    const double ax = ca, ay = sa, bx = -sa, by = ca;
    // A rectangle side: normal sign * (a or b); its derivative by the angle is sign * (b or -a).
    for (int side = 0; side < 4; ++side) {
      const double sign = side % 2 == 0 ? 1.0 : -1.0;
      const bool along = side < 2;
      const double ux = sign * (along ? ax : bx), uy = sign * (along ? ay : by);
      const double dux = sign * (along ? bx : -ax), duy = sign * (along ? by : -ay);
      const double half = along ? q[3] : q[4];
      const double us = ux * sx + uy * sy;
      const double off = ux * q[0] + uy * q[1] + half + std::max(0.0, us) + 0.5;
      // d = u.(x - c) - half - max(0, u.s) - 1/2
      const double dc = -(dux * q[0] + duy * q[1]) - (us > 0 ? dux * sx + duy * sy : 0.0);
      planes[n++] = {float(ux),  float(uy), float(off),           float(dux),
                     float(duy), float(dc), along ? -1.0f : 0.0f, along ? 0.0f : -1.0f};
    }
    if (sn > 0.05) {
      for (const double sign : {1.0, -1.0}) {
        const double mx = -sign * sy / sn, my = sign * sx / sn;
        const double ma = mx * ax + my * ay, mb = mx * bx + my * by;
        const double off = mx * q[0] + my * q[1] + q[3] * std::abs(ma) + q[4] * std::abs(mb) +
                           std::max(0.0, mx * sx + my * sy) + 0.5;
        // d(m.a)/d(angle) = m.b, d(m.b)/d(angle) = -m.a
        const double dc = -q[3] * (ma >= 0 ? 1.0 : -1.0) * mb + q[4] * (mb >= 0 ? 1.0 : -1.0) * ma;
        planes[n++] = {float(mx), float(my), float(off),           0.0f,
                       0.0f,      float(dc), float(-std::abs(ma)), float(-std::abs(mb))};
      }
    }
    // Pixel by pixel over all the planes in one pass, the planes unrolled (n is 4 or 6), so
    // that the loop over the pixels vectorises: the same arithmetic, and the same first-found
    // plane on a tie, as plane by plane over all the pixels, which loaded and stored each
    // pixel's distance n times (callgrind, clutter 16000-16009: -1.5% of Detect).
    const float* __restrict xs = ring_x.data();
    const float* __restrict ys = ring_y.data();
    float* __restrict ds = dist.data();
    int* __restrict is = nearest.data();
    auto furthest = [&]<int N>() {
      float nx[N], ny[N], off[N];
      for (int i = 0; i < N; ++i)
        nx[i] = planes[i].nx, ny[i] = planes[i].ny, off[i] = planes[i].off;
      for (size_t k = 0; k < count; ++k) {
        float d = -1e9f;
        int32_t index = 0;
        for (int i = 0; i < N; ++i) {
          // Selected through a mask: GCC 12 vectorises bit operations, not a float select.
          const float di = nx[i] * xs[k] + ny[i] * ys[k] - off[i];
          const int32_t further = -int32_t(di > d);
          d = std::bit_cast<float>((std::bit_cast<int32_t>(di) & further) |
                                   (std::bit_cast<int32_t>(d) & ~further));
          index = (i & further) | (index & ~further);
        }
        ds[k] = d, is[k] = index;
      }
    };
    if (n == 6) {
      furthest.template operator()<6>();
    } else {
      furthest.template operator()<4>();
    }
    double e = 0;
    for (size_t k = 0; k < count; ++k) {
      const float d = dist[k];
      const int active = nearest[k];
      out[k] = std::clamp(-d, 0.0f, 1.0f) - ring_value[k];
      e += double(out[k]) * out[k];
      if (!jac_out) continue;
      Eigen::Matrix<float, 5, 1>& g = (*jac_out)[k];
      if (d <= -1.0f || d >= 0.0f) {
        g.setZero();
        continue;
      }
      // r = -d inside the ramp: dr/dq = -dd/dq.
      const Plane& pl = planes[active];
      g << pl.nx, pl.ny, -(pl.d_angle_x * xs[k] + pl.d_angle_y * ys[k] + pl.d_angle_c),
          -pl.d_half_l, -pl.d_half_w;
    }
    return e;
  };
  // The start's sides include the side faces: take the sweep's share off.
  {
    const double ca = std::cos(p[2]), sa = std::sin(p[2]);
    p[3] = std::max(1.0, p[3] - 0.5 * std::abs(sx * ca + sy * sa));
    p[4] = std::max(1.0, p[4] - 0.5 * std::abs(-sx * sa + sy * ca));
    p[0] -= 0.5 * sx, p[1] -= 0.5 * sy;
  }
  // Levenberg-Marquardt; with sides_free false the half sides stay as they are.
  auto solve = [&](bool sides_free) {
    const int n_free = sides_free ? 5 : 3;
    double best = residuals(p, res, &jac);
    double lambda = 1e-2;
    for (int iter = 0; iter < 12; ++iter) {
      Eigen::Matrix<double, 5, 5> jtj = Eigen::Matrix<double, 5, 5>::Zero();
      Eigen::Matrix<double, 5, 1> jtr = Eigen::Matrix<double, 5, 1>::Zero();
      for (size_t k = 0; k < count; ++k) {
        if (jac[k].isZero()) continue;
        jtj.noalias() += (jac[k] * jac[k].transpose()).cast<double>();
        jtr.noalias() += (jac[k] * res[k]).cast<double>();
      }
      bool improved = false, converged = false;
      for (int tries = 0; tries < 4 && !improved; ++tries) {
        Eigen::Matrix<double, 5, 1> step = Eigen::Matrix<double, 5, 1>::Zero();
        if (n_free == 5) {
          step = DampedStep<5>(jtj, jtr, lambda);
        } else {
          step.head<3>() = DampedStep<3>(jtj, jtr, lambda);
        }
        double q[5];
        std::copy(p, p + 5, q);
        for (int j = 0; j < n_free; ++j) q[j] += step[j];
        q[3] = std::max(1.0, q[3]), q[4] = std::max(1.0, q[4]);
        // With the derivatives: an accepted step's residuals are the next iteration's, and
        // computing them again there was a tenth of the fit's instructions (callgrind).
        const double e = residuals(q, res_try, &jac_try);
        if (e < best) {
          best = e, std::copy(q, q + 5, p), improved = true;
          std::swap(res, res_try), std::swap(jac, jac_try);
          lambda = std::max(1e-4, 0.3 * lambda);
          converged = step.head<2>().norm() < 0.01 && std::abs(step[2]) < 0.01 * M_PI / 180.0;
        } else {
          lambda *= 10;
        }
      }
      if (!improved || converged) break;
    }
  };
  // A top face within tolerance of a family member's is that member's: its sides are known,
  // and fitting only the centre and the angle measures the angle better (yaw p95 on 2x3
  // bricks). Returns whether the sides were set to a member's.
  auto snap_to_member = [&](double tolerance) {
    const double l = 2 * std::max(p[3], p[4]), w = 2 * std::min(p[3], p[4]);
    const cv::Size2f* nearest = nullptr;
    double nearest_err = tolerance;
    for (const cv::Size2f& s : sides_px) {
      const double e = std::max(std::abs(l - s.width) / s.width, std::abs(w - s.height) / s.height);
      if (e < nearest_err) nearest_err = e, nearest = &s;
    }
    if (!nearest) return false;
    const bool first_long = p[3] >= p[4];
    p[3] = 0.5 * (first_long ? nearest->width : nearest->height);
    p[4] = 0.5 * (first_long ? nearest->height : nearest->width);
    return true;
  };
  // A start within 10% of a member is snapped at once; otherwise the sides are fitted too
  // first, and snapped within 15%. Against fitting the sides first always, on the kept frames
  // 16000-21039: clutter matched 2218 -> 2219 and false 32 -> 31 from colour, equal with
  // depth, mean yaw p95 2.22 -> 2.23 and 2.19 -> 2.15 deg; lighting's 1.75 -> 1.70 deg; Detect
  // 4% fewer instructions.
  if (!sides_px.empty() && snap_to_member(0.10)) {
    solve(false);
  } else {
    solve(true);
    if (!sides_px.empty() && snap_to_member(0.15)) solve(false);
  }
  *ring_error = residuals(p, res, nullptr) / double(count);
  // Back to the blob's rectangle (top face and side faces) as the caller measures it.
  const double ca = std::cos(p[2]), sa = std::sin(p[2]);
  const double w = 2 * p[3] + std::abs(sx * ca + sy * sa);
  const double h = 2 * p[4] + std::abs(-sx * sa + sy * ca);
  return cv::RotatedRect(
      cv::Point2f(float(p[0] + 0.5 * sx + part_origin.x), float(p[1] + 0.5 * sy + part_origin.y)),
      cv::Size2f(float(w), float(h)), float(p[2] * 180.0 / M_PI));
}

constexpr double kClusterGap = 0.0004;  // bricks of a cluster touch with this gap, m
constexpr double kCleanFill = 0.85;     // a part this full of its rectangle is a clean rectangle

struct RowPiece {
  std::string name;
  double along = 0;          // the piece's side along the row, m
  bool across_axis = false;  // the row runs across the rectangle's long axis
};

// Rows of touching bricks whose lengths fit a top within kRowTie (relative) of the best are
// told apart by their seams: the same pieces in another order fit exactly as well, and the
// sides of a 2x4 and a 2x3 in a row differ from a 2x2, a 2x3 and a 2x2's by one gap, 0.4 mm
// in 56 mm. One that fits less well is taken when its seams show better by kRowSeamMargin
// and by kRowSeamZ standard errors (SeamScore). Kept clutter frames 16000-21039, matched /
// false detections from colour, then with depth: at one sample a pixel 2219/31 -> 2225/28
// and 2211/30 -> 2218/26; at four (a camera whose pixels integrate) 2206/48 -> 2214/28 and
// 2194/40 -> 2204/26; the lighting frames' the same.
constexpr double kRowTie = 0.01, kRowSeamMargin = 0.04, kRowSeamZ = 2.5;

// A rectangle is read as a row of touching bricks when it fills its fitted rectangle by
// kRowFillMin. A row one stud wide (under kThinRow across: two 1x4 end to end) is about 5 px
// across here, and its edge pixels, half covered and classified or not, are a larger share of
// its rectangle: kThinRowFillMin, except for a piece of a fitted cluster (the fit has made it
// one brick; read as a row, it broke the cluster's fit: unseen clutter 24035). Against 0.85
// for those too, kept clutter frames 16000-21039, matched / false from colour, then with
// depth: 2229/28, 2221/26 -> 2237/24, 2229/22 (0.75 for every piece: 2228/24, 2228/22; 0.82:
// 2234/25, 2227/23). The lighting frames' detections are the same.
constexpr double kRowFillMin = 0.85, kThinRowFillMin = 0.80;
constexpr double kThinRow = 0.012;  // m, 1.5 studs
// A part that thin may be kThinAspectAllowance times as elongated as cfg.max_aspect allows (8
// by default: a wider part that long is a tool, not a row): two 1x4 end to end are 8.2 times
// as long as wide, more in pixels where the 5 px width is measured short (rejected as too
// elongated at 2 of 8 turns, Rows.* in seam_test.cpp). Kept clutter frames 2237/24, 2229/22 ->
// 2239/24, 2231/22 for a thin part's limit of 8.5 to 10 (9 taken); a max_aspect of 8.5 for every
// part instead: 2235/27, 2231/22 (a blue tool read as a row of three 2x6 from colour, seed 18019).
//   Both, at four samples a pixel: 2244/28, 2231/22 -> 2252/25, 2239/19. Unseen clutter
// 24000-24079: 733/11, 732/11 -> 739/9, 738/9 (centre p95 the same). Rows of three pieces are
// read too (DecomposeRow): three 1x4 end to end are 12.4 times as long as wide (clutter
// 28016's blue three, rejected as too elongated at 9). So 13.2.
constexpr double kThinAspectAllowance = 1.65;

// A row of pieces and how far its length is off the side it spans (relative, plus 0.03
// when it mixes pieces along and across, and kRowPiece for each piece past two).
constexpr double kRowPiece = 0.005;
struct Row {
  std::vector<RowPiece> pieces;
  double err = 0;
};

// The row of 2 or 3 family members whose sides add up (with gaps) to one side of a length x
// width rectangle while their other side matches the other, if it fits clearly better than
// any single member (single_err: that member's relative error). near: every row within
// tie of the best, the best first, for the seams to choose among (the same pieces in other
// orders fit exactly as well).
std::vector<RowPiece> DecomposeRow(const std::vector<FamilyMember>& family, double length,
                                   double width, double single_err,
                                   std::vector<Row>* near = nullptr, double tie = 0) {
  std::vector<Row> rows;
  for (int across = 0; across < 2; ++across) {
    const double span = across ? width : length, other = across ? length : width;
    std::vector<RowPiece> options;
    for (const FamilyMember& f : family) {
      if (std::abs(f.width - other) < 0.1 * other + 0.001)
        options.push_back({f.name, f.length, bool(across)});
      if (f.length != f.width && std::abs(f.length - other) < 0.1 * other + 0.001)
        options.push_back({f.name, f.width, bool(across)});
    }
    const size_t n = options.size();
    auto consider = [&](std::vector<RowPiece> row) {
      double sum = kClusterGap * (row.size() - 1);
      for (const RowPiece& p : row) sum += p.along;
      // Bricks of a cluster share their yaw: a row mixing pieces laid along and across
      // (squares are either) is less likely than one of parallel pieces of the same total.
      int along = 0, crosswise = 0;
      for (const RowPiece& p : row) {
        if (std::abs(p.along - other) < 0.002) continue;
        (p.along > other ? along : crosswise) += 1;
      }
      const double size_err = std::abs(sum - span) / span;
      // Of rows whose sums differ by less than a length is measured to (a 2x4 and a 2x3 end to
      // end, 56.0 mm, against two 2x2 and a 2x3, 56.2), the one of fewer bricks. With the
      // outline fit's lengths whole (OpenedAway), against none: false detections on the 12
      // clutter sets 21 -> 14 from colour, 12 -> 9 with depth, matched 2 and 1 fewer of 7172;
      // lighting the same.
      const double e =
          size_err + (along && crosswise ? 0.03 : 0.0) + kRowPiece * double(row.size() - 2);
      if (size_err <= 0.05) rows.push_back({std::move(row), e});
    };
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = 0; j < n; ++j) {
        consider({options[i], options[j]});
        for (size_t k = 0; k < n; ++k) consider({options[i], options[j], options[k]});
      }
    }
  }
  if (near) near->clear();
  // The first of the least error, in the order considered.
  const Row* best = nullptr;
  for (const Row& r : rows)
    if (!best || r.err < best->err - 1e-12) best = &r;
  if (!best || best->err > 0.33 * single_err) return {};
  if (near) {
    near->push_back(*best);
    for (const Row& r : rows)
      if (&r != best && r.err <= best->err + tie) near->push_back(r);
  }
  return best->pieces;
}

// Of rows that fit a top about as well (the best first), the one whose cuts the seams show
// (seam_cut.hpp): another row of the same error when its seams show better, one of a larger
// error when they show clearly better; the best when the lines cannot be read.
std::vector<RowPiece> SeamChosenRow(const BlobContext& ctx, const Brick& top_brick,
                                    const Eigen::Vector2d& axis_B, const std::vector<Row>& rows) {
  // The strips are counted along axis_B and the quarter turn from it, as the pieces are laid.
  TopInImage top = TopOf(top_brick, ctx.scale->px_per_m);
  top.along = ImageDirection(*ctx.camera, top_brick.centre_B, axis_B, top.along);
  top.across =
      ImageDirection(*ctx.camera, top_brick.centre_B, {-axis_B.y(), axis_B.x()}, top.across);
  // A piece's studs along the row, from its family name ("2x3" laid along: 3); none for a
  // member otherwise named.
  auto studs_along = [&](const RowPiece& p) -> int {
    const std::optional<std::pair<int, int>> studs = StudsOf(p.name);
    if (!studs) return 0;
    for (const FamilyMember& f : ctx.config->family) {
      if (f.name == p.name)
        return std::abs(p.along - f.length) < 1e-9 ? studs->second : studs->first;
    }
    return 0;
  };
  // The lines' dips, read once for each direction and strip count (the rows of one top
  // mostly share both: the same pieces in other orders).
  struct Read {
    bool across;
    int n;
    std::vector<LineDip> dips;
  };
  std::vector<Read> read;
  std::vector<double> scores, ses;
  for (const Row& row : rows) {
    const bool across = row.pieces.front().across_axis;
    std::vector<int> cuts;
    int n = 0;
    for (size_t j = 0; j < row.pieces.size(); ++j) {
      const int k = studs_along(row.pieces[j]);
      if (k == 0) return rows.front().pieces;
      n += k;
      if (j + 1 < row.pieces.size()) cuts.push_back(n);
    }
    auto it = std::find_if(read.begin(), read.end(),
                           [&](const Read& r) { return r.across == across && r.n == n; });
    if (it == read.end()) {
      read.push_back(
          {across, n, StripLineDips(ctx.bgr, top, across ? 1 : 0, n, ctx.scale->px_per_m)});
      it = read.end() - 1;
    }
    const std::vector<LineDip>& dips = it->dips;
    if (dips.empty()) return rows.front().pieces;
    double se = 0;
    scores.push_back(SeamScore(dips, cuts, &se));
    ses.push_back(se);
  }
  size_t best = 0;
  for (size_t i = 1; i < rows.size(); ++i) {
    if (scores[i] <= scores[best]) continue;
    const double over_first = scores[i] - scores[0];
    const bool tied = rows[i].err <= rows[0].err + 1e-12;
    if (tied ||
        (over_first >= kRowSeamMargin && over_first >= kRowSeamZ * std::hypot(ses[i], ses[0])))
      best = i;
  }
  return rows[best].pieces;
}

// Bricks have studs. A part of a brick's colour larger than any one brick, measured as a row
// of touching bricks, whose top shows no stud is a smooth thing of that colour (a tool's
// handle), not bricks. Studs show as pixels darker than their surroundings by kStudContrast
// over a stud's span; on the kept clutter frames 16000-18039, parts of bricks of at least
// kMinStudArea px showed 1.3-30% of such pixels on their inner top, the red and blue tools
// there (16-26 mm wide, 100-160 mm long, their top 12-14 mm over the table) none, and were
// read as rows of two or three bricks. Smaller tops (a 1x2, a 2x2) can show none, and so do
// bricks out of the direct light (regression seed 14033: two blue 2x6 side by side in the
// arm's shadow, the table around them at 0.62 of its luminance in the open): the test is made
// only where the table around the part is lit (kLitTable of its luminance in the open;
// Kitting.ABlobSeenAsAnotherSizeAfterItsProbeIsProbedAgain runs that seed).
constexpr int kStudContrast = 12;     // grey levels
constexpr double kNoStuds = 0.003;    // share of the inner top
constexpr double kMinStudArea = 300;  // px
constexpr double kLitTable = 0.8;

struct TopTexture {
  double stud_share = 0;  // of the inner top
  double table_lum = 0;   // median luminance of the table pixels 3-4 px around the part
};

// The share of a part's inner top face that shows studs: pixels darker than their
// surroundings (the black-hat of the luminance over a stud's span) inside the part eroded by
// 2 px, which leaves out the outline's staircase and the side faces; and the luminance of
// the table just around it (pixels of no colour class).
TopTexture MeasureTop(const BlobContext& ctx, const cv::Mat& part, const cv::Rect& own,
                      const cv::Rect& box) {
  if (own.empty()) return {};
  const cv::Rect sub = AroundPart(own, 5, part.size());
  cv::Mat lum(sub.size(), CV_8U), table(sub.size(), CV_8U);
  for (int y = 0; y < sub.height; ++y) {
    const uint8_t* p = ctx.bgr.ptr<uint8_t>(box.y + sub.y + y) + 3 * (box.x + sub.x);
    uint8_t* q = lum.ptr<uint8_t>(y);
    uint8_t* t = table.ptr<uint8_t>(y);
    for (int x = 0; x < sub.width; ++x, p += 3) {
      q[x] = uint8_t((p[0] + 2 * p[1] + p[2] + 2) >> 2);
      t[x] = ctx.labels[ColourLut::Index(p[0], p[1], p[2])] == 0 ? 255 : 0;
    }
  }
  cv::Mat hat, inner, near, far;
  BlackHat(lum, hat, RowKernel::Ellipse(5));
  Erode(part(sub), inner, RowKernel::Rect(5, 5));
  Dilate(part(sub), near, RowKernel::Rect(5, 5));
  Dilate(part(sub), far, RowKernel::Rect(9, 9));
  int n = 0, marked = 0;
  int around[256] = {}, n_around = 0;
  for (int y = 0; y < sub.height; ++y) {
    const uint8_t* h = hat.ptr<uint8_t>(y);
    const uint8_t* m = inner.ptr<uint8_t>(y);
    const uint8_t* a = near.ptr<uint8_t>(y);
    const uint8_t* b = far.ptr<uint8_t>(y);
    const uint8_t* t = table.ptr<uint8_t>(y);
    const uint8_t* l = lum.ptr<uint8_t>(y);
    for (int x = 0; x < sub.width; ++x) {
      if (m[x]) ++n, marked += h[x] >= kStudContrast;
      if (b[x] && !a[x] && t[x]) ++around[l[x]], ++n_around;
    }
  }
  TopTexture top;
  top.stud_share = n > 0 ? double(marked) / n : 0;
  for (int v = 0, acc = 0; v < 256 && n_around > 0; ++v) {
    acc += around[v];
    if (2 * acc >= n_around) {
      top.table_lum = v;
      break;
    }
  }
  return top;
}

}  // namespace

bool ShowsNoStuds(const BlobContext& ctx, const cv::Mat& part, const cv::Rect& own,
                  const cv::Rect& box) {
  if (ctx.table_lum <= 0 || cv::countNonZero(part(own)) < kMinStudArea) return false;
  const TopTexture top = MeasureTop(ctx, part, own, box);
  return top.stud_share < kNoStuds && top.table_lum >= kLitTable * ctx.table_lum;
}

namespace {

// A brick's top face in the image (centre, angle of its first side, half sides, px), and the
// half-planes of the hexagon it sweeps towards the nadir's image by s (its side faces seen):
// a pixel centre's signed distance to the hexagon is the largest of n.x - off over them,
// negative inside. FitOutline's model of a blob.
struct TopFace {
  cv::Point2d c;
  double angle = 0, half_a = 0, half_b = 0;
};
struct SweptPlanes {
  double nx[6], ny[6], off[6];
  int n = 0;
  SweptPlanes(const TopFace& f, const cv::Point2d& s) {
    const double ca = std::cos(f.angle), sa = std::sin(f.angle);
    auto add = [&](double ux, double uy, double reach) {
      nx[n] = ux, ny[n] = uy, off[n] = ux * f.c.x + uy * f.c.y + reach, ++n;
    };
    for (int side = 0; side < 4; ++side) {
      const double sign = side % 2 == 0 ? 1.0 : -1.0;
      const bool along = side < 2;
      const double ux = sign * (along ? ca : -sa), uy = sign * (along ? sa : ca);
      add(ux, uy, (along ? f.half_a : f.half_b) + std::max(0.0, ux * s.x + uy * s.y));
    }
    const double sn = std::hypot(s.x, s.y);
    if (sn > 0.05) {
      for (const double sign : {1.0, -1.0}) {
        const double mx = -sign * s.y / sn, my = sign * s.x / sn;
        const double ma = mx * ca + my * sa, mb = -mx * sa + my * ca;
        add(mx, my,
            f.half_a * std::abs(ma) + f.half_b * std::abs(mb) + std::max(0.0, mx * s.x + my * s.y));
      }
    }
  }
  double Distance(double x, double y) const {
    double d = -1e9;
    for (int i = 0; i < n; ++i) d = std::max(d, nx[i] * x + ny[i] * y - off[i]);
    return d;
  }
};

// Levenberg-Marquardt on forward-difference derivatives: the parameters q that minimise the
// mean squared residual of `residual` (which fills one value per ring pixel), from q, in at
// most `iterations` steps; returns that mean.
template <class Residual>
double FitNumerically(std::vector<double>& q, const std::vector<double>& steps, size_t count,
                      int iterations, const Residual& residual) {
  const size_t n = q.size();
  std::vector<double> r(count), r_step(count), r_try(count);
  auto energy = [](const std::vector<double>& v) {
    double e = 0;
    for (double x : v) e += x * x;
    return e;
  };
  residual(q, r);
  double best = energy(r), lambda = 1e-2;
  Eigen::MatrixXd jac(count, n);
  for (int iter = 0; iter < iterations; ++iter) {
    for (size_t j = 0; j < n; ++j) {
      std::vector<double> qs = q;
      qs[j] += steps[j];
      residual(qs, r_step);
      for (size_t k = 0; k < count; ++k) jac(long(k), long(j)) = (r_step[k] - r[k]) / steps[j];
    }
    const Eigen::Map<const Eigen::VectorXd> rv(r.data(), long(count));
    const Eigen::MatrixXd jtj = jac.transpose() * jac;
    const Eigen::VectorXd jtr = jac.transpose() * rv;
    bool improved = false;
    for (int tries = 0; tries < 3 && !improved; ++tries) {
      Eigen::MatrixXd m = jtj;
      m.diagonal().array() += lambda * (jtj.diagonal().array() + 1e-6);
      const Eigen::VectorXd step = m.ldlt().solve(-jtr);
      std::vector<double> qt = q;
      for (size_t j = 0; j < n; ++j) qt[j] += step[long(j)];
      residual(qt, r_try);
      const double e = energy(r_try);
      if (e < best) {
        best = e, q = qt, improved = true;
        std::swap(r, r_try);
        lambda = std::max(1e-4, 0.3 * lambda);
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  return best / double(std::max<size_t>(count, 1));
}

}  // namespace

std::optional<SeamCut> FindOffsetPair(const BlobContext& ctx, const std::string& colour,
                                      const cv::Mat& part, const cv::Rect& box, const Brick& whole,
                                      double gain) {
  const PerceptionConfig& cfg = *ctx.config;
  if (!ctx.camera || !whole.has_pose || whole.size.empty() || ctx.scale->px_per_m <= 0 ||
      whole.outline_error < kOffsetPairGate)
    return std::nullopt;
  const double ppm = ctx.scale->px_per_m;
  // The two bricks one of `whole`'s size may be: two equal members side by side across its
  // length (split 0: a 2x4 as two 2x2) or across its width (split 1: as two 1x4).
  struct Split {
    const FamilyMember* piece;
    int axis;           // 0: the pieces follow each other along the length, 1: across it
    double pa, pb;      // a piece's half sides along the length and across it, px
    double separation;  // between the pieces' centres, px
  };
  std::vector<Split> splits;
  const double gap = kClusterGap * ppm;
  for (const FamilyMember& f : cfg.family) {
    for (const bool turned : {false, true}) {
      const double fa = turned ? f.width : f.length, fb = turned ? f.length : f.width;
      if (turned && f.length == f.width) continue;
      auto near = [&](double x, double y) { return std::abs(x - y) <= 0.05 * y + 0.0005; };
      if (near(2 * fa + kClusterGap, whole.length) && near(fb, whole.width))
        splits.push_back({&f, 0, 0.5 * fa * ppm, 0.5 * fb * ppm, fa * ppm + gap});
      if (near(fa, whole.length) && near(2 * fb + kClusterGap, whole.width))
        splits.push_back({&f, 1, 0.5 * fa * ppm, 0.5 * fb * ppm, fb * ppm + gap});
    }
  }
  if (splits.empty()) return std::nullopt;
  // The ring of pixels along the part's outline, valued as FitOutline values them, in the
  // image.
  const OutlineRing ring = RingOf(part, cv::boundingRect(part), ctx.bgr, box, ctx.core, ctx.labels,
                                  ClassLabel(cfg, colour));
  std::vector<double> xs(ring.x.begin(), ring.x.end()), ys(ring.y.begin(), ring.y.end());
  for (double& x : xs) x += box.x;
  for (double& y : ys) y += box.y;
  const std::vector<float>& values = ring.value;
  const size_t count = xs.size();
  if (count < 20) return std::nullopt;
  // The side faces seen: the top face swept towards the nadir's image.
  const CameraModel& cam = *ctx.camera;
  const Eigen::Vector3d o = cam.X_BC.translation();
  const double H = o.z() - cfg.table.z, h = TypicalHeight(cfg.family);
  const auto nadir = cam.Project({o.x(), o.y(), cfg.table.z});
  if (!nadir || H <= 0.05) return std::nullopt;
  const cv::Point2d sweep(-(whole.u - nadir->x()) * h / H, -(whole.v - nadir->y()) * h / H);
  const double angle = whole.angle_deg * M_PI / 180.0;
  const TopFace one{{whole.u, whole.v}, angle, 0.5 * whole.length * ppm, 0.5 * whole.width * ppm};
  auto single = [&](const std::array<double, 3>& q, std::vector<double>& out) {
    const SweptPlanes f(TopFace{{q[0], q[1]}, q[2], one.half_a, one.half_b}, sweep);
    for (size_t k = 0; k < count; ++k)
      out[k] = std::clamp(0.5 - f.Distance(xs[k], ys[k]), 0.0, 1.0) - values[k];
  };
  // The one brick's error where its outline fit put it, at its member's sides, on this ring:
  // the same terms the pairs are fitted on. (FitOutline's own error, on its ring and free
  // sides, instead lost two right pairs of the kept clutter frames, 30045 and 30052.)
  double e_one = 0;
  {
    std::vector<double> r0(count);
    single({whole.u, whole.v, angle}, r0);
    for (double x : r0) e_one += x * x;
    e_one /= double(count);
    if (e_one < kOffsetPairGate) return std::nullopt;
  }
  double e_best = e_one, shear_best = 0;
  const Split* best = nullptr;
  std::vector<double> q_best;
  for (const Split& sp : splits) {
    auto pair = [&](const std::vector<double>& q, std::vector<double>& out) {
      const double ca = std::cos(q[2]), sa = std::sin(q[2]);
      const cv::Point2d a(ca, sa), b(-sa, ca);
      const cv::Point2d split_dir = sp.axis == 0 ? a : b, seam_dir = sp.axis == 0 ? b : a;
      const cv::Point2d d = 0.5 * sp.separation * split_dir + 0.5 * q[3] * seam_dir;
      const SweptPlanes f1(TopFace{cv::Point2d(q[0], q[1]) - d, q[2], sp.pa, sp.pb}, sweep);
      const SweptPlanes f2(TopFace{cv::Point2d(q[0], q[1]) + d, q[2], sp.pa, sp.pb}, sweep);
      for (size_t k = 0; k < count; ++k) {
        const double dist = std::min(f1.Distance(xs[k], ys[k]), f2.Distance(xs[k], ys[k]));
        out[k] = std::clamp(0.5 - dist, 0.0, 1.0) - values[k];
      }
    };
    // From the offset either way that fits better.
    std::vector<double> q = {whole.u, whole.v, angle, -1.5}, r_start(count);
    double e_start[2] = {0, 0};
    for (int side = 0; side < 2; ++side) {
      q[3] = side ? 1.5 : -1.5;
      pair(q, r_start);
      for (double x : r_start) e_start[side] += x * x;
    }
    q[3] = e_start[1] < e_start[0] ? 1.5 : -1.5;
    const double e = FitNumerically(q, {0.02, 0.02, 2e-3, 0.02}, count, 6, pair);
    if (e < e_best) e_best = e, shear_best = q[3], best = &sp, q_best = q;
  }
  if (!best || e_best > gain * e_one || std::abs(shear_best) < kOffsetPairMinShear)
    return std::nullopt;
  // The cut: the line between the two, through their middle, along their seam.
  const double ca = std::cos(q_best[2]), sa = std::sin(q_best[2]);
  const cv::Point2d seam_dir = best->axis == 0 ? cv::Point2d(-sa, ca) : cv::Point2d(ca, sa);
  const cv::Point2d c(q_best[0], q_best[1]);
  const double reach = 2 * (one.half_a + one.half_b);
  SeamCut cut;
  cut.a = c - reach * seam_dir, cut.b = c + reach * seam_dir;
  cut.first = cut.second = best->piece->name;
  return cut;
}

cv::Rect TableCrop(const CameraModel& camera, const TableRegion& t,
                   const std::vector<FamilyMember>& family) {
  std::vector<cv::Point2f> pts;
  for (double z : {t.z, t.z + MaxHeight(family)}) {
    for (double x : {t.x_min, t.x_max}) {
      for (double y : {t.y_min, t.y_max}) {
        if (auto uv = camera.Project({x, y, z})) pts.emplace_back(uv->x(), uv->y());
      }
    }
  }
  if (pts.size() < 8) return {0, 0, camera.width, camera.height};  // region behind the camera
  cv::Rect r = cv::boundingRect(pts);
  return {r.x - 2, r.y - 2, r.width + 4, r.height + 4};
}

PixelScale EstimateScale(const CameraModel& camera, const TableRegion& table, const cv::Rect& crop,
                         const std::vector<FamilyMember>& family) {
  PixelScale s;
  const double z = table.z + TypicalHeight(family);
  const double u = crop.x + 0.5 * crop.width, v = crop.y + 0.5 * crop.height;
  const auto a = camera.BackProjectToPlane(u, v, z);
  const auto b = camera.BackProjectToPlane(u + 10, v, z);
  s.px_per_m = (a && b) ? 10.0 / (*a - *b).norm() : camera.fx;
  double smallest = 1e9, largest = 0;
  for (const FamilyMember& m : family) {
    smallest = std::min(smallest, m.length * m.width);
    largest = std::max(largest, m.length * m.width);
  }
  if (family.empty()) smallest = 0.0078 * 0.0158;
  s.min_brick_area_px = std::max(12.0, 0.35 * smallest * s.px_per_m * s.px_per_m);
  s.max_brick_area_px = largest * s.px_per_m * s.px_per_m;
  return s;
}

int MatchFamily(const std::vector<FamilyMember>& family, double length, double width,
                double tolerance, double* relative_error) {
  int best = -1;
  double best_err = tolerance;
  for (size_t i = 0; i < family.size(); ++i) {
    const double err = std::max(std::abs(length - family[i].length) / family[i].length,
                                std::abs(width - family[i].width) / family[i].width);
    if (err <= best_err) best_err = err, best = static_cast<int>(i);
  }
  if (relative_error) *relative_error = best_err;
  return best;
}

PartMatch FamilyMatchOfPart(const BlobContext& ctx, const cv::Mat& part, const cv::Rect& box,
                            std::vector<std::vector<cv::Point>>& contours) {
  if (!ctx.camera) return {};
  const PerceptionConfig& cfg = *ctx.config;
  const CameraModel& cam = *ctx.camera;
  cv::findContours(part, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE, box.tl());
  if (contours.empty()) return {};
  size_t largest = 0;
  for (size_t i = 1; i < contours.size(); ++i) {
    if (contours[i].size() > contours[largest].size()) largest = i;
  }
  cv::RotatedRect rect = cv::minAreaRect(contours[largest]);
  rect.size.width += 1.0f, rect.size.height += 1.0f;
  PartMatch match;
  match.fill = std::min(1.0, cv::countNonZero(part) / std::max(1.0, double(rect.size.area())));
  cv::Point2f corners[4];
  rect.points(corners);
  const double z_top = cfg.table.z + TypicalHeight(cfg.family);
  std::array<Eigen::Vector3d, 4> w;
  for (int i = 0; i < 4; ++i) {
    const auto p = cam.BackProjectToPlane(corners[i].x, corners[i].y, z_top);
    if (!p) return {};
    w[i] = *p;
  }
  const double l01 = 0.5 * ((w[1] - w[0]).norm() + (w[3] - w[2]).norm());
  const double l12 = 0.5 * ((w[2] - w[1]).norm() + (w[0] - w[3]).norm());
  // The side faces seen grow the blob by the top face's shift (as in AnalysePart).
  const Eigen::Vector3d o = cam.X_BC.translation();
  const double H = o.z() - cfg.table.z, h = z_top - cfg.table.z;
  const Eigen::Vector3d centre = 0.25 * (w[0] + w[1] + w[2] + w[3]);
  double length = std::max(l01, l12), width = std::min(l01, l12);
  if (H > 0.05 && h > 0 && h < 0.5 * H) {
    const Eigen::Vector2d s = -(centre.head<2>() - o.head<2>()) * h / H;
    const Eigen::Vector3d axis_B = l01 >= l12 ? (w[1] - w[0]) : (w[2] - w[1]);
    const Eigen::Vector2d a = axis_B.head<2>().normalized(), b(-a.y(), a.x());
    length -= std::abs(s.dot(a));
    width -= std::abs(s.dot(b));
    if (width > length) std::swap(width, length);
  }
  match.member = MatchFamily(cfg.family, length, width, cfg.size_tolerance);
  return match;
}

void AnalysePart(const BlobContext& ctx, const std::string& colour, const cv::Mat& part,
                 const cv::Rect& box, PartKind kind,
                 std::vector<std::vector<cv::Point>>& contours) {
  const PerceptionConfig& cfg = *ctx.config;
  cv::findContours(part, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE, box.tl());
  if (contours.empty()) return;
  size_t largest = 0;
  for (size_t i = 1; i < contours.size(); ++i) {
    if (contours[i].size() > contours[largest].size()) largest = i;
  }
  const std::vector<cv::Point>& contour = contours[largest];
  // The part's bounding box in its patch: its outlines' (traced at the patch's corner in box).
  cv::Rect own;
  for (const std::vector<cv::Point>& c : contours) own |= cv::boundingRect(c);
  own -= box.tl();
  const double area = cv::countNonZero(part);
  cv::RotatedRect rect = cv::minAreaRect(contour);
  // Contour points are pixel centres: the blob reaches half a pixel beyond them.
  rect.size.width += 1.0f, rect.size.height += 1.0f;
  const double rect_area = double(rect.size.width) * rect.size.height;
  const double fill = kind == PartKind::kFitted
                          ? std::max(cfg.min_fill, std::min(1.0, area / std::max(rect_area, 1.0)))
                          : std::min(1.0, area / std::max(rect_area, 1.0));
  double outline_error = -1;
  if (fill >= cfg.min_fill && kind != PartKind::kConnected) {
    rect = SoftRect(part, own, ctx.bgr, box, ctx.opponent, ctx.labels, rect);
    // The moments' axis and the long edges' lines err independently (the edges by their
    // pixel staircase, the moments by a side face or a corner): their mean measured best
    // (yaw p95, dev seeds 100-139 and 5000-5009, both scenes; the edges alone measured worse).
    const double axis = EdgeAxisDeg(contour, rect);
    if (std::isfinite(axis)) {
      const double own = rect.angle + (rect.size.width >= rect.size.height ? 0.0 : 90.0);
      const double mean = own + 0.5 * std::remainder(axis - own, 180.0);
      rect.angle = float(rect.size.width >= rect.size.height ? mean : mean - 90.0);
    }
    if (ctx.camera) {
      const CameraModel& cam = *ctx.camera;
      const Eigen::Vector3d o = cam.X_BC.translation();
      const double H = o.z() - cfg.table.z, h = TypicalHeight(cfg.family);
      if (const auto nadir = cam.Project({o.x(), o.y(), cfg.table.z}); nadir && H > 0.05) {
        const cv::Point2f sweep(float(-(rect.center.x - nadir->x()) * h / H),
                                float(-(rect.center.y - nadir->y()) * h / H));
        std::vector<cv::Size2f> sides_px;
        for (const FamilyMember& m : cfg.family)
          sides_px.emplace_back(float(m.length * ctx.scale->px_per_m),
                                float(m.width * ctx.scale->px_per_m));
        rect = FitOutline(part, own, ctx.bgr, box, ctx.core, ctx.labels, ClassLabel(cfg, colour),
                          cv::Point2f(float(box.x), float(box.y)), rect, sweep, sides_px,
                          &outline_error);
      }
    }
  }
  const double long_px = std::max(rect.size.width, rect.size.height);
  const double short_px = std::min(rect.size.width, rect.size.height);
  auto reject = [&](const std::string& why, bool not_bricks = false) {
    ctx.result->rejected.push_back({colour, rect.center.x, rect.center.y, area, why, not_bricks});
  };
  if (area < ctx.min_area_px) return reject("too small");
  // A part under kThinRow across (one stud wide) may be a row of two 1x4 end to end, 8.2
  // times as long as wide, more in pixels where its 5 px width is measured short.
  const bool thin = ctx.scale->px_per_m > 0 && short_px < kThinRow * ctx.scale->px_per_m;
  if (long_px / short_px > cfg.max_aspect * (thin ? kThinAspectAllowance : 1.0))
    return reject("too elongated for a brick");
  bool graspable = true;
  std::string note = kind == PartKind::kSplit || kind == PartKind::kFitted ? "split" : "";
  char buf[64];
  if (kind == PartKind::kConnected) {
    graspable = false;
    note = "connected shape (L/T), not graspable";
  } else if (fill < cfg.min_fill) {
    // A connected shape (L, T) of bricks that could not be split, or not a brick at all.
    std::snprintf(buf, sizeof buf, "not rectangular (fill %.2f)", fill);
    if (fill < 0.45 || area < 2.5 * ctx.min_area_px) return reject(buf);
    graspable = false;
    note = "connected shape, not graspable";
  }

  Brick brick;
  brick.colour = colour;
  brick.graspable = graspable;
  brick.note = note;
  brick.outline_error = outline_error;
  cv::Point2f corners[4];
  rect.points(corners);
  // The long side's direction in the image.
  Eigen::Vector2d e01(corners[1].x - corners[0].x, corners[1].y - corners[0].y);
  Eigen::Vector2d e12(corners[2].x - corners[1].x, corners[2].y - corners[1].y);
  const Eigen::Vector2d axis = e01.norm() >= e12.norm() ? e01 : e12;
  double angle = std::atan2(axis.y(), axis.x()) * 180.0 / M_PI;
  if (angle < 0) angle += 180.0;
  if (angle >= 180.0) angle -= 180.0;
  brick.u = rect.center.x, brick.v = rect.center.y;
  brick.length_px = long_px, brick.width_px = short_px, brick.angle_deg = angle;
  for (int i = 0; i < 4; ++i) brick.corners_px[i] = {corners[i].x, corners[i].y};
  double size_factor = 1.0;

  if (ctx.camera) {
    const CameraModel& cam = *ctx.camera;
    double z_top = cfg.table.z + TypicalHeight(cfg.family);
    bool depth_top = false;      // z_top measured in depth, not assumed
    bool partly_hidden = false;  // something taller along part of its outline (depth)
    bool mostly_hidden = false;  // along most of it
    if (!ctx.depth.empty()) {
      const double z = TopHeightFromDepth(ctx.depth, cam, part, box);
      // A region of a brick's colour whose top in depth is the table's is no brick but a
      // shadow or a light's tint on the table (lighting seed 19027: under a warm light the
      // balance turns the pole's and the arm's crossed shadows blue, six "bricks" of them). A
      // brick's top is at least its narrowest side above the table (7.8 mm on its side).
      if (std::isfinite(z) && z < cfg.table.z + kOnTheTable)
        return reject("flat on the table in depth: a shadow or a tint, not a brick", true);
      if (std::isfinite(z) && z > cfg.table.z + 0.002) z_top = z, depth_top = true;
      // Something taller along a part of its outline may lie over it (an arm, a hand) or
      // stand beside it (a bin wall, a cylinder): the part seen may not be the brick's whole
      // top. Mostly hidden it is no detection at all (a corner seen under an arm is no brick a
      // hand's width from the brick's centre); partly, it is noted and not read as a row.
      if (depth_top && kind != PartKind::kConnected) {
        const double covered = CoveredShare(ctx.depth, cam, part, box, z_top + kCoverRise);
        mostly_hidden = covered >= kMostlyHidden;
        if (covered >= kPartlyHidden) partly_hidden = true;
      }
    }
    std::array<Eigen::Vector3d, 4> w;
    for (int i = 0; i < 4; ++i) {
      const auto p = cam.BackProjectToPlane(corners[i].x, corners[i].y, z_top);
      if (!p) return reject("not on the table plane");
      w[i] = *p;
    }
    const double l01 = 0.5 * ((w[1] - w[0]).norm() + (w[3] - w[2]).norm());
    const double l12 = 0.5 * ((w[2] - w[1]).norm() + (w[0] - w[3]).norm());
    const Eigen::Vector3d axis_B = l01 >= l12 ? (w[1] - w[0]) : (w[2] - w[1]);
    double length = std::max(l01, l12), width = std::min(l01, l12);
    Eigen::Vector3d centre = 0.25 * (w[0] + w[1] + w[2] + w[3]);
    // The blob holds the top face and the side faces turned towards the camera; on the
    // top plane those add a copy of the top face shifted towards the camera's nadir by
    // s = (p - nadir) h / H. Undo the half shift of the centre and the growth of the sides.
    const Eigen::Vector3d o = cam.X_BC.translation();
    const double H = o.z() - cfg.table.z, h = z_top - cfg.table.z;
    if (H > 0.05 && h > 0 && h < 0.5 * H) {
      Eigen::Vector2d rel = centre.head<2>() - o.head<2>();
      rel /= (1.0 - 0.5 * h / H);
      const Eigen::Vector2d s = -rel * h / H;
      centre.head<2>() = o.head<2>() + rel;
      const Eigen::Vector2d a = axis_B.head<2>().normalized();
      const Eigen::Vector2d b(-a.y(), a.x());
      length -= std::abs(s.dot(a));
      width -= std::abs(s.dot(b));
      if (width > length) std::swap(width, length);
    }
    double yaw = std::atan2(axis_B.y(), axis_B.x());
    if (yaw < 0) yaw += M_PI;
    if (yaw >= M_PI) yaw -= M_PI;
    brick.has_pose = true;
    brick.centre_B = centre;
    brick.yaw = yaw, brick.length = length, brick.width = width;
    if (auto uv = cam.Project(centre)) brick.u = uv->x(), brick.v = uv->y();
    double err = 0;
    int m = MatchFamily(cfg.family, length, width, cfg.size_tolerance, &err);
    // On its side (a brick a person let fall): the face seen is the brick's length by its
    // height, and depth puts the top at the brick's width.
    // So too when the top is lower than the flat match's own height (a 1x2 on its side, top
    // at 7.8 mm and 16.1 x 11.1 mm seen, matched a 2x2 flat within the tolerance and was
    // never picked: regression seed 21174).
    bool on_side = false;
    if (depth_top && (m < 0 || h < cfg.family[m].height - kFlatTopSlack)) {
      int side_m = -1;
      double side_err = 0;
      for (size_t i = 0; i < cfg.family.size(); ++i) {
        const FamilyMember& f = cfg.family[i];
        const double e =
            std::max(std::abs(length - f.length) / f.length, std::abs(width - f.height) / f.height);
        if (e <= cfg.size_tolerance && std::abs(h - f.width) <= 0.003 &&
            (side_m < 0 || e < side_err))
          side_m = static_cast<int>(i), side_err = e;
      }
      if (side_m >= 0) m = side_m, err = side_err, on_side = true;
    }
    // Something taller along a side past which a longer brick of the family could go on: the
    // part may be the visible end of that brick, whose centre is elsewhere (lighting seeds
    // 16000, 16021, 17035: a third of a 2x6 beside a hand, read as a 2x2 or a 2x3 13-16 mm
    // from the 2x6's centre). It is reported, not graspable: no grasp at a centre that may not
    // be the brick's, and no push under the hand.
    bool may_continue = false;
    if (partly_hidden && m >= 0 && !on_side) {
      const std::array<double, 4> cover = SideCover(ctx.depth, cam, rect, z_top + kCoverRise);
      for (int i = 0; i < 4; ++i) {
        const bool long_side = (i % 2 == 0) == (l01 >= l12);
        may_continue =
            may_continue || (cover[i] >= kSideHidden &&
                             LongerMemberPast(cfg.family, long_side ? width : length,
                                              long_side ? length : width, cfg.size_tolerance));
      }
    }
    // A part mostly ringed by something taller is a piece of a hidden brick, unless it is a
    // brick of the family no longer one of which could go on under the taller thing: whole,
    // lying along it (lighting seed 14030: a red 2x6 beside a forearm, 38% of its ring above
    // it; seed 20033: a blue 2x3 89% seen, its long side along a forearm's edge).
    if (mostly_hidden && (m < 0 || on_side || may_continue))
      return reject("mostly hidden: something taller lies over it");
    // Its top in depth well above a brick's lying flat (studs included), and it is no brick
    // on its side: a tool or other tall thing, not bricks (a red tool's 18.9 mm top measured
    // 18 mm wide there, and read as a row of three bricks).
    const bool flat = !depth_top || h < MaxHeight(cfg.family) + kStudHeight + 0.003;
    if (m < 0 && !flat && kind != PartKind::kConnected) {
      return reject("top " + Mm(h) + " mm above the table: no brick lying flat (a tool?)", true);
    }
    // A top larger than a brick's with no stud on it: no bricks (see kNoStuds). Not asked of a
    // row one stud wide: its inner top, the part eroded, is a line along the studs' middles
    // (clutter 28016's three blue 1x4 end to end showed studs on under kNoStuds of it), and
    // the smooth things of a brick's colour, tools, are 16-26 mm wide.
    const bool row_sized = kind != PartKind::kConnected && m < 0 && width >= kThinRow &&
                           !DecomposeRow(cfg.family, length, width, 1).empty();
    if (row_sized && ShowsNoStuds(ctx, part, own, box)) return reject(kNoteNoStuds, true);
    // Bricks of a cluster touch in a line with no visible seam: a rectangle whose sides are
    // a sum of family sides (plus the gaps) is that row of bricks (lying flat).
    if (graspable && flat && !partly_hidden && kind != PartKind::kConnected &&
        fill >= (width < kThinRow && kind != PartKind::kFitted ? kThinRowFillMin : kRowFillMin) &&
        (m < 0 || err > kRowErr)) {
      std::vector<Row> near;
      std::vector<RowPiece> row =
          DecomposeRow(cfg.family, length, width, m >= 0 ? err : 1, &near, kRowTie);
      if (near.size() > 1) row = SeamChosenRow(ctx, brick, axis_B.head<2>().normalized(), near);
      if (!row.empty()) {
        const Eigen::Vector2d a = axis_B.head<2>().normalized(), b(-a.y(), a.x());
        double total = 0;
        for (const RowPiece& p : row) total += p.along + (p.across_axis ? 0 : 0);
        const bool across = row.front().across_axis;
        const double span = across ? width : length;
        const Eigen::Vector2d dir = across ? b : a;
        const double gaps = kClusterGap * (row.size() - 1);
        const double scale = span / (total + gaps);
        double pos = -0.5 * span;
        for (const RowPiece& p : row) {
          Brick piece = brick;
          const double d = p.along * scale;
          Eigen::Vector3d c = centre;
          c.head<2>() += dir * (pos + 0.5 * d);
          pos += d + kClusterGap * scale;
          const double other = across ? length : width;
          piece.centre_B = c;
          piece.length = std::max(d, other), piece.width = std::min(d, other);
          const bool turned = (d > other) == across;  // long side across the row's axis
          piece.yaw = std::fmod(yaw + (turned ? M_PI / 2 : 0.0), M_PI);
          piece.size = p.name;
          piece.note = "split by size";
          if (auto uv = cam.Project(c)) piece.u = uv->x(), piece.v = uv->y();
          piece.score = std::clamp(fill, 0.0, 1.0) * 0.8;
          ctx.result->bricks.push_back(piece);
        }
        return;
      }
    }
    if (may_continue) {
      brick.graspable = false;
      brick.note = kNoteMayContinueHidden;
    } else if (partly_hidden) {
      brick.note = brick.graspable ? "partly beside or under something taller"
                                   : "partly beside or under something taller, not graspable";
    }
    if (m >= 0) {
      brick.size = cfg.family[m].name;
      if (on_side) brick.note = "on its side";
      size_factor = 1.0 - 0.5 * err / cfg.size_tolerance;
    } else if (graspable) {
      const FamilyMember* largest = LargestMember(cfg.family);
      const double largest_area = largest ? largest->length * largest->width : 0.0;
      // A rectangle whose sides are a row of bricks' but that was not split as one (not
      // clean enough, or something taller beside it) is touching bricks all the same:
      // reported, not graspable, so that the controller can push them apart (regression
      // 19114: two red 2x4 end to end, fill 0.82 after a push, were rejected, and the red
      // ordered was never picked).
      if (flat && fill >= 0.75 && !DecomposeRow(cfg.family, length, width, 1).empty()) {
        brick.graspable = false;
        brick.note = "touching bricks not split";
        brick.score = std::clamp(fill, 0.0, 1.0) * 0.5 * 0.6;
        ctx.result->bricks.push_back(brick);
        return;
      }
      if (length * width < 0.5 * largest_area * 3) {
        // Smaller than a brick in colour, perhaps not in depth (lighting seed 13022: a blue
        // 2x2 in a dim light measured 13.9 x 11.0 mm from its colour, before dark holes were
        // filled; SimFrames.ABrickPaleAtItsEdgesIsGrownToItsTopInDepth makes the case now).
        if (depth_top && flat && (kind == PartKind::kWhole || kind == PartKind::kSplit)) {
          const cv::Mat grown = GrowInDepth(ctx, part, box, z_top);
          if (cv::countNonZero(grown) > 1.15 * area) {
            const size_t n_bricks = ctx.result->bricks.size();
            const size_t n_rejected = ctx.result->rejected.size();
            AnalysePart(ctx, colour, grown, box, PartKind::kGrownInDepth, contours);
            // One brick of the family, and not one already found (another piece of a split
            // can grow over it).
            auto found_before = [&](const Brick& b) {
              for (size_t i = 0; i < n_bricks; ++i) {
                const Brick& o = ctx.result->bricks[i];
                if (o.colour == b.colour && (o.centre_B - b.centre_B).norm() < 0.5 * b.width)
                  return true;
              }
              return false;
            };
            if (ctx.result->bricks.size() == n_bricks + 1 &&
                !ctx.result->bricks.back().size.empty() &&
                !found_before(ctx.result->bricks.back())) {
              ctx.result->bricks.back().note = "grown in depth";
              return;
            }
            ctx.result->bricks.resize(n_bricks);
            ctx.result->rejected.resize(n_rejected);
          }
        }
        // Something taller along part of its outline, and no larger than a brick of the
        // family: the visible piece of a brick partly under it (lighting seeds 25046, 25074:
        // two thirds of a 2x2 beside a forearm, which no stocked size matches). Reported, not
        // graspable, as the end of a longer one is.
        if (partly_hidden && flat && largest &&
            length <= largest->length * (1 + cfg.size_tolerance) &&
            width <= largest->width * (1 + cfg.size_tolerance)) {
          brick.graspable = false;
          brick.note = kNoteMayContinueHidden;
          brick.score = std::clamp(fill, 0.0, 1.0) * 0.5 * 0.6;
          ctx.result->bricks.push_back(brick);
          return;
        }
        return reject("size " + Mm(length) + " x " + Mm(width) + " mm matches no brick");
      }
      // A clean bar longer than any brick and wider than any brick's width is no row of
      // bricks: a row longer than a brick lies end to end, one brick wide (tools, 100-160 mm
      // by 16-26 mm and taller than a brick, measure 20-26 mm wide here).
      double longest = 0, widest = 0;
      for (const FamilyMember& s : cfg.family)
        longest = std::max(longest, s.length), widest = std::max(widest, s.width);
      if (fill >= kCleanFill && length > 1.3 * longest && width > 1.15 * widest &&
          length > 3 * width) {
        return reject("a bar of " + Mm(length) + " x " + Mm(width) +
                          " mm: longer and wider than a row of bricks (a tool?)",
                      true);
      }
      // Larger than any brick and no row of them, and its top shows no stud: a smooth thing
      // (fresh clutter 28002, 28032, 28063: red and blue tools 16-20 mm wide, too narrow for
      // the bar test above), not touching bricks.
      if (flat && kind != PartKind::kConnected && ShowsNoStuds(ctx, part, own, box))
        return reject(kNoteNoStuds, true);
      brick.graspable = false;
      brick.note = "larger than any brick: touching bricks not split";
      size_factor = 0.5;
    }
  }
  brick.score = std::clamp(fill, 0.0, 1.0) * size_factor * (brick.graspable ? 1.0 : 0.6);
  ctx.result->bricks.push_back(brick);
}

}  // namespace brickkit::perception
