#include "perception/seam_cut.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace brickkit::perception {

namespace {

// A line is read kLine either side of its place (the minimum there: a top's rectangle puts it
// to a fraction of a pixel); its sides from kSideNear to kSideFar off it, inside the studs'
// rings beside a stud gap. Set on the kept clutter frames 16000-21039.
constexpr double kLine = 0.0005;                         // m
constexpr double kSideNear = 0.0016, kSideFar = 0.0032;  // m
// A family brick is cut where a line dips kMinDip, and more than any other line by kMargin
// and by kZ standard errors. The errors come from the spread along the lines: the sensor's
// noise and, at one sample a pixel, the aliasing of the studs' shading, which under the
// lighting family's low lights makes a stud-gap line dip as a seam does. Kept frames
// 16000-21039 (with the rows' choice, geometry.cpp), false detections from colour / with
// depth, and clutter's matched from colour, for kZ 1, 1.5, 2, 2.5:
//   lighting at 4 samples a pixel: 22/8, 19/4, 19/3, 18/3 (without cuts 18/3)
//   lighting at 1 sample a pixel:  38/20, 25/6, 23/4, 22/1 (21/1)
//   clutter matched at 4 samples: 2253, 2248, 2246, 2242 (2236); at 1: 2245, 2240, 2231, 2228
// (before the cut line's own dip was held to kZ errors as well: that took 2232/29 -> 2229/28
// from colour at one sample, 2245/28 -> 2244/28 at four, lighting's 23/4 -> 21/2 at one).
constexpr double kMinDip = 0.04, kMargin = 0.04, kZ = 2.0;
// Lines are sampled every kStep px (bilinear). Against 0.5 px: the same detections on the kept
// frames but for a few either way (clutter matched 2231 -> 2232 from colour, 2246 -> 2245
// at four samples), a third fewer samples; at 1 px one of the rows in Seams.* is misread.
constexpr double kStep = 0.75;

// Chroma of a BGR pixel: the length of its colour off the grey axis.
float Chroma(const uint8_t* p) {
  const float b = p[0], g = p[1], r = p[2];
  const float u = r - 0.5f * (g + b), v = 0.8660254f * (g - b);
  return std::sqrt(u * u + v * v);
}

// The chroma of the pixels of a region of the image (each pixel's once, for the many samples
// between them).
struct ChromaPatch {
  cv::Point origin;
  cv::Mat_<float> c;
  ChromaPatch(const cv::Mat& bgr, const cv::Rect& region) : origin(region.tl()) {
    c.create(region.height, region.width);
    for (int y = 0; y < region.height; ++y) {
      const uint8_t* p = bgr.ptr<uint8_t>(region.y + y) + 3 * region.x;
      float* o = c[y];
      for (int x = 0; x < region.width; ++x, p += 3) o[x] = Chroma(p);
    }
  }
  // Bilinear chroma at image point (x, y); -1 off the region.
  double At(double x, double y) const {
    x -= origin.x, y -= origin.y;
    if (x < 0 || y < 0 || x >= c.cols - 1 || y >= c.rows - 1) return -1;
    const int x0 = int(x), y0 = int(y);
    const double fx = x - x0, fy = y - y0;
    const float* a = c[y0];
    const float* b = c[y0 + 1];
    return (1 - fy) * ((1 - fx) * a[x0] + fx * a[x0 + 1]) +
           fy * ((1 - fx) * b[x0] + fx * b[x0 + 1]);
  }
};

// The top in pixels with its axes: a point at t along its length and s across it.
struct Frame {
  cv::Point2d c, along, across;
  double half_l = 0, half_w = 0;
  explicit Frame(const TopInImage& t)
      : c(t.centre), along(t.along), across(t.across), half_l(t.half_l), half_w(t.half_w) {}
  cv::Point2d At(double t, double s) const { return c + t * along + s * across; }
};

// Mean chroma along the line at `at` (dir 0: a line across the length, at t = at; 1: across
// the width, at s = at), `inset` pixels in from the top's sides; -1 when no sample is on the
// image. se: the mean's standard error, a pixel of the line taken as one sample.
double MeanOnLine(const ChromaPatch& chroma, const Frame& top, int dir, double at, double inset,
                  double* se = nullptr) {
  const double reach = (dir == 0 ? top.half_w : top.half_l) - inset;
  double sum = 0, sum2 = 0;
  int n = 0;
  for (double s = -reach; s <= reach + 1e-9; s += kStep) {
    const cv::Point2d p = dir == 0 ? top.At(at, s) : top.At(s, at);
    const double c = chroma.At(p.x, p.y);
    if (c >= 0) sum += c, sum2 += c * c, ++n;
  }
  if (n == 0) return -1;
  const double mean = sum / n;
  if (se) *se = std::sqrt(std::max(0.0, sum2 / n - mean * mean) / std::max(1.0, kStep * n));
  return mean;
}

LineDip Dip(const ChromaPatch& chroma, const Frame& top, int dir, double at, double px_per_m) {
  const double inset = std::max(1.5, 0.0012 * px_per_m);
  const double line = kLine * px_per_m, near = kSideNear * px_per_m, far = kSideFar * px_per_m;
  double on = 1e30, on_se = 0;
  for (double d = -line; d <= line + 1e-9; d += 0.25) {
    double se = 0;
    const double v = MeanOnLine(chroma, top, dir, at + d, inset, &se);
    if (v < 0) return {};
    if (v < on) on = v, on_se = se;
  }
  double sides[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    int n = 0;
    for (double d = near; d <= far + 1e-9; d += 0.5) {
      const double v = MeanOnLine(chroma, top, dir, at + (k ? d : -d), inset);
      if (v >= 0) sides[k] += v, ++n;
    }
    if (n == 0) return {};
    sides[k] /= n;
  }
  const double level = 0.5 * (sides[0] + sides[1]);
  if (level <= 0) return {};
  return {(std::min(sides[0], sides[1]) - on) / level, on_se / level};
}

bool InFamily(const std::vector<FamilyMember>& family, const std::string& name) {
  return std::any_of(family.begin(), family.end(),
                     [&](const FamilyMember& m) { return m.name == name; });
}

std::string SizeName(int a, int b) {
  return std::to_string(std::min(a, b)) + "x" + std::to_string(std::max(a, b));
}

}  // namespace

cv::Point2d ImageDirection(const CameraModel& camera, const Eigen::Vector3d& p_B,
                           const Eigen::Vector2d& dir_B, const cv::Point2d& fallback) {
  const Eigen::Vector3d step(0.01 * dir_B.x(), 0.01 * dir_B.y(), 0);  // 1 cm
  const auto p = camera.Project(p_B), q = camera.Project(p_B + step);
  if (!p || !q) return fallback;
  const cv::Point2d d(q->x() - p->x(), q->y() - p->y());
  const double n = std::hypot(d.x, d.y);
  return n > 0 ? d / n : fallback;
}

TopInImage TopOf(const Brick& b, double px_per_m, const CameraModel* camera) {
  TopInImage t;
  t.centre = {b.u, b.v};
  const double a = b.angle_deg * CV_PI / 180.0;
  t.along = {std::cos(a), std::sin(a)};
  t.across = {-std::sin(a), std::cos(a)};
  if (camera && b.has_pose) {
    const Eigen::Vector2d d(std::cos(b.yaw), std::sin(b.yaw));
    t.along = ImageDirection(*camera, b.centre_B, d, t.along);
    t.across = ImageDirection(*camera, b.centre_B, {-d.y(), d.x()}, t.across);
  }
  const bool measured = b.has_pose && px_per_m > 0 && b.length > 0;
  t.half_l = 0.5 * (measured ? b.length * px_per_m : b.length_px);
  t.half_w = 0.5 * (measured ? b.width * px_per_m : b.width_px);
  return t;
}

std::vector<LineDip> StripLineDips(const cv::Mat& bgr, const TopInImage& t, int dir, int n,
                                   double px_per_m) {
  if (bgr.type() != CV_8UC3 || n < 2 || px_per_m <= 0) return {};
  const Frame top(t);
  // Every sample lies within the top, or up to kLine + kSideFar past a line.
  const double reach = (kLine + kSideFar) * px_per_m + 2;
  const double hx = std::abs(t.along.x) * t.half_l + std::abs(t.across.x) * t.half_w + reach;
  const double hy = std::abs(t.along.y) * t.half_l + std::abs(t.across.y) * t.half_w + reach;
  const cv::Rect region =
      cv::Rect(
          cv::Point(int(std::floor(t.centre.x - hx)), int(std::floor(t.centre.y - hy))),
          cv::Point(int(std::ceil(t.centre.x + hx)) + 1, int(std::ceil(t.centre.y + hy)) + 1)) &
      cv::Rect(0, 0, bgr.cols, bgr.rows);
  if (region.width < 2 || region.height < 2) return {};
  const ChromaPatch chroma(bgr, region);
  const double half = dir == 0 ? t.half_l : t.half_w;
  std::vector<LineDip> dips;
  for (int k = 1; k < n; ++k) {
    dips.push_back(Dip(chroma, top, dir, -half + 2 * half * k / n, px_per_m));
    if (std::isnan(dips.back().dip)) return {};
  }
  return dips;
}

double SeamScore(const std::vector<LineDip>& dips, const std::vector<int>& cuts, double* se) {
  double on = 1e9, on_se = 0, off = -1e9, off_se = 0;
  for (size_t i = 0; i < dips.size(); ++i) {
    const bool cut = std::find(cuts.begin(), cuts.end(), int(i + 1)) != cuts.end();
    if (cut && dips[i].dip < on) on = dips[i].dip, on_se = dips[i].se;
    if (!cut && dips[i].dip > off) off = dips[i].dip, off_se = dips[i].se;
  }
  if (off < -1e8) off = 0, off_se = 0;
  if (se) *se = std::hypot(on_se, off_se);
  return on - off;
}

std::optional<std::pair<int, int>> StudsOf(const std::string& name) {
  int w = 0, l = 0, used = 0;
  if (std::sscanf(name.c_str(), "%dx%d%n", &w, &l, &used) != 2 || used != int(name.size()) ||
      w < 1 || l < w)
    return std::nullopt;
  return std::make_pair(w, l);
}

std::optional<SeamCut> FindFamilySeam(const cv::Mat& bgr, const Brick& b, double px_per_m,
                                      const std::vector<FamilyMember>& family) {
  const std::optional<std::pair<int, int>> studs = StudsOf(b.size);
  if (!studs) return std::nullopt;
  // Only cuts across the length: a line is read against the other lines of its direction
  // (the light falls along one direction's stud gaps and across the other's, and shades them
  // unlike), and a width has one line at most. Not a cut one stud from an end, and not a
  // brick one stud wide: on the kept clutter frames those cuts were all false (every cut of
  // a 1x4 into two 1x2, which that scene does not hold; the false detections 72 -> 55 from
  // colour, none found fewer, without cuts next to an end).
  const auto [studs_w, n] = *studs;
  if (n < 4 || studs_w < 2) return std::nullopt;
  const TopInImage top = TopOf(b, px_per_m);
  const std::vector<LineDip> dips = StripLineDips(bgr, top, 0, n, px_per_m);
  if (dips.empty()) return std::nullopt;
  std::optional<SeamCut> best;
  double best_se = 0;
  for (int k = 2; k + 2 <= n; ++k) {
    const std::string first = SizeName(studs_w, k), second = SizeName(studs_w, n - k);
    if (!InFamily(family, first) || !InFamily(family, second)) continue;
    double se = 0;
    const double score = SeamScore(dips, {k}, &se);
    // The line itself a valley by kZ standard errors too: the other lines can be brighter
    // than their sides (demo1 seed 1, a red 2x4 square to the pixels, read with depth: its
    // lines -0.089, 0.065 +- 0.046, -0.065 would cut it, scoring 0.13 at 2.3 errors).
    const double dip = dips[k - 1].dip;
    if (dip < std::max(kMinDip, kZ * dips[k - 1].se) || (best && score <= best->score)) continue;
    const Frame f(top);
    const double at = -top.half_l + 2 * top.half_l * k / n, reach = 2 * (top.half_l + top.half_w);
    best = SeamCut{f.At(at, -reach), f.At(at, reach), first, second, score};
    best_se = se;
  }
  if (!best || best->score < kMargin || best->score < kZ * best_se) return std::nullopt;
  return best;
}

}  // namespace brickkit::perception
