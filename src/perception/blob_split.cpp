#include "perception/blob_split.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "perception/small_morph.hpp"

namespace brickkit::perception {

namespace {

constexpr double kMinDefectDepthPx = 1.0;  // shallowest concavity worth a cut, pixels

// Luminance (b + 2g + r) / 4 of the patch.
void Luminance(const cv::Mat& bgr, cv::Mat& lum) {
  lum.create(bgr.size(), CV_8U);
  for (int y = 0; y < bgr.rows; ++y) {
    const uint8_t* p = bgr.ptr<uint8_t>(y);
    uint8_t* q = lum.ptr<uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x, p += 3) q[x] = (p[0] + 2 * p[1] + p[2] + 2) >> 2;
  }
}

// Offsets (dx, dy) within kReach pixels, nearest first by the chamfer distance that OpenCV's
// distanceTransform measures DIST_L2 with labels by (5 x 5 mask: 1 to a side neighbour, 1.4 to
// a diagonal one, 2.1969 a knight's move away); equal ones in raster order.
constexpr int kReach = 32;
const std::vector<cv::Point>& NearestFirst() {
  static const std::vector<cv::Point> offsets = [] {
    constexpr int n = 2 * kReach + 1;
    constexpr float kSide = 1.0f, kDiag = 1.4f, kKnight = 2.1969f;
    struct Step {
      int dy, dx;
      float w;
    };
    // The raster pass's mask; the backward pass uses it mirrored.
    constexpr Step kBefore[8] = {{-2, -1, kKnight}, {-2, 1, kKnight}, {-1, -2, kKnight},
                                 {-1, -1, kDiag},   {-1, 0, kSide},   {-1, 1, kDiag},
                                 {-1, 2, kKnight},  {0, -1, kSide}};
    std::vector<float> d(n * n, 1e9f);
    d[kReach * n + kReach] = 0;
    for (int pass = 0; pass < 2; ++pass) {
      const int sign = pass == 0 ? 1 : -1;
      for (int k = 0; k < n * n; ++k) {
        const int i = pass == 0 ? k : n * n - 1 - k, y = i / n, x = i % n;
        for (const Step& s : kBefore) {
          const int v = y + sign * s.dy, u = x + sign * s.dx;
          if (v >= 0 && u >= 0 && v < n && u < n) d[i] = std::min(d[i], d[v * n + u] + s.w);
        }
      }
    }
    std::vector<int> order(n * n);
    for (int i = 0; i < n * n; ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return d[a] < d[b]; });
    std::vector<cv::Point> out;
    for (int i : order)
      if (d[i] <= kReach) out.emplace_back(i % n - kReach, i / n - kReach);
    return out;
  }();
  return offsets;
}

// Parts of blob: every blob pixel goes to the nearest 8-connected component of seeds (0/255)
// whose outline encloses at least 0.3 min_part_area (by Pick's theorem: pixels less half its
// edge pixels, less one), by the distance above; parts of fewer than min_part_area pixels
// are dropped; fewer than two parts: none. Seeds cover most of the blob (a cut leaves a line
// of pixels out): the nearest seed of each other pixel is looked for around it, nearest first.
// That halved this function's instructions against cv::distanceTransform's labelled
// transform of the whole box (113 -> 54 M, callgrind, clutter seeds 16000-16009), with the
// same detections on every kept frame (480 rendered frames, with and without depth, and the
// five photographs). The work is done in the blob's bounding box (its corner at even
// coordinates, so that the labelling's 2 x 2 blocks fall as in the whole patch and number the
// seeds alike); the parts are the patch's size.
std::vector<cv::Mat> GrowParts(const cv::Mat& patch_blob, const cv::Mat& patch_seeds,
                               double min_part_area, SplitBuffers& b) {
  cv::Rect roi = cv::boundingRect(patch_blob);
  if (roi.empty()) return {};
  roi.width += roi.x & 1, roi.height += roi.y & 1;
  roi.x &= ~1, roi.y &= ~1;
  const cv::Mat blob = patch_blob(roi), seeds = patch_seeds(roi);
  const int n = cv::connectedComponents(seeds, b.labels, 8, CV_32S);
  if (n < 3) return {};  // the background and at most one component
  std::vector<int> pixels(n, 0), edge(n, 0);
  const int rows = seeds.rows, cols = seeds.cols;
  for (int y = 0; y < rows; ++y) {
    const int* l = b.labels.ptr<int>(y);
    const int* up = y > 0 ? b.labels.ptr<int>(y - 1) : nullptr;
    const int* down = y + 1 < rows ? b.labels.ptr<int>(y + 1) : nullptr;
    for (int x = 0; x < cols; ++x) {
      if (!l[x]) continue;
      ++pixels[l[x]];
      const bool inner =
          up && down && x > 0 && x + 1 < cols && up[x] && down[x] && l[x - 1] && l[x + 1];
      if (!inner) ++edge[l[x]];
    }
  }
  // Kept components, renumbered 1, 2, ... (0: none, or one too small to seed a part).
  std::vector<int> kept_id(n, 0);
  int kept = 0;
  for (int i = 1; i < n; ++i)
    if (pixels[i] - 0.5 * edge[i] - 1 >= 0.3 * min_part_area) kept_id[i] = ++kept;
  if (kept < 2) return {};
  for (int y = 0; y < rows; ++y) {
    int* l = b.labels.ptr<int>(y);
    for (int x = 0; x < cols; ++x) l[x] = kept_id[l[x]];
  }
  // The blob's pixels without a label take their nearest labelled pixel's. The labels they
  // take are written apart, so that they do not seed their neighbours. The parts' pixels are
  // counted on the way.
  const std::vector<cv::Point>& around = NearestFirst();
  std::vector<int> count(kept + 1, 0);
  b.taken.clear();
  for (int y = 0; y < rows; ++y) {
    const uint8_t* m = blob.ptr<uint8_t>(y);
    const int* l = b.labels.ptr<int>(y);
    for (int x = 0; x < cols; ++x) {
      if (!m[x]) continue;
      if (l[x]) {
        ++count[l[x]];
        continue;
      }
      int found = 0;
      for (const cv::Point& o : around) {
        const int u = x + o.x, v = y + o.y;
        if (u < 0 || v < 0 || u >= cols || v >= rows) continue;
        if ((found = b.labels.ptr<int>(v)[u]) != 0) break;
      }
      if (!found) {  // farther than kReach: the nearest by straight distance
        double nearest = 1e18;
        for (int v = 0; v < rows; ++v)
          for (int u = 0; u < cols; ++u) {
            const int k = b.labels.ptr<int>(v)[u];
            const double d = double(u - x) * (u - x) + double(v - y) * (v - y);
            if (k && d < nearest) nearest = d, found = k;
          }
      }
      b.taken.push_back({x, y, found});
      ++count[found];
    }
  }
  for (const cv::Point3i& t : b.taken) b.labels.ptr<int>(t.y)[t.x] = t.z;
  // Last-found first, as cv::findContours lists a mask's outlines; all written in one pass.
  std::vector<cv::Mat> parts;
  std::vector<int> part_of(kept + 1, -1);
  for (int id = kept; id >= 1; --id) {
    if (count[id] < min_part_area) continue;
    part_of[id] = int(parts.size());
    parts.push_back(cv::Mat::zeros(patch_blob.size(), CV_8U));
  }
  if (parts.size() < 2) return {};
  std::vector<uint8_t*> out(parts.size());
  for (int y = 0; y < rows; ++y) {
    const uint8_t* m = blob.ptr<uint8_t>(y);
    const int* l = b.labels.ptr<int>(y);
    for (size_t i = 0; i < parts.size(); ++i) out[i] = parts[i].ptr<uint8_t>(roi.y + y) + roi.x;
    for (int x = 0; x < cols; ++x) {
      const int i = m[x] ? part_of[l[x]] : -1;
      if (i >= 0) out[i][x] = 255;
    }
  }
  return parts;
}

// The fill of a part that is one run of pixels in each of a band of rows, each run touching
// the one above (8-connected), found without tracing its outline: the part is one piece, and
// the hull of its outline, so its rectangle, is that of its runs' ends (the fills agree with
// the traced ones to 1e-9 on every such part of the kept clutter frames 16000-16039). Nothing
// for any other part. ends: scratch.
std::optional<double> FillOfRuns(const cv::Mat& part, std::vector<cv::Point>& ends) {
  ends.clear();
  int count = 0, prev_first = 0, prev_last = -2, last_row = -2;
  for (int y = 0; y < part.rows; ++y) {
    const uint8_t* m = part.ptr<uint8_t>(y);
    // The row's set pixels (0 or 255 each) eight at a time: their count, first and last (the
    // first pixel is the word's low byte).
    static_assert(std::endian::native == std::endian::little);
    int first = -1, last = -1, n = 0, x = 0;
    for (; x + 8 <= part.cols; x += 8) {
      uint64_t word;
      std::memcpy(&word, m + x, 8);
      if (!word) continue;
      // The bytes' low bits summed into the top byte (one multiply, not a popcount call).
      n += int(((word & 0x0101010101010101ull) * 0x0101010101010101ull) >> 56);
      if (first < 0) first = x + std::countr_zero(word) / 8;
      last = x + 7 - std::countl_zero(word) / 8;
    }
    for (; x < part.cols; ++x) {
      if (!m[x]) continue;
      ++n;
      if (first < 0) first = x;
      last = x;
    }
    if (first < 0) continue;
    // One run touching the row above's (8-connected), or the part is traced.
    if (n != last - first + 1 ||
        (last_row >= 0 && (last_row != y - 1 || first > prev_last + 1 || last < prev_first - 1)))
      return std::nullopt;
    count += n;
    ends.emplace_back(first, y), ends.emplace_back(last, y);
    prev_first = first, prev_last = last, last_row = y;
  }
  if (ends.empty()) return 0.0;
  const cv::RotatedRect r = cv::minAreaRect(ends);
  return count / std::max(1.0, (r.size.width + 1.0) * (r.size.height + 1.0));
}

}  // namespace

double RectFill(const cv::Mat& part, std::vector<std::vector<cv::Point>>& contours,
                cv::RotatedRect* rect) {
  if (!rect) {
    contours.resize(1);  // its first entry holds the runs' ends
    if (const std::optional<double> fill = FillOfRuns(part, contours[0])) return *fill;
  }
  cv::findContours(part, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  if (contours.empty()) return 0;
  size_t largest = 0;
  for (size_t i = 1; i < contours.size(); ++i) {
    if (contours[i].size() > contours[largest].size()) largest = i;
  }
  const cv::RotatedRect r = cv::minAreaRect(contours[largest]);
  if (rect) *rect = r;
  return cv::countNonZero(part) / std::max(1.0, (r.size.width + 1.0) * (r.size.height + 1.0));
}

namespace {

// A chord of kChord outline points: |dx|, |dy| <= kChord (each step is to an 8-neighbour),
// so the few there are have their angle (times four), length and direction in a table.
constexpr int kChord = 4;
struct Chord {
  double angle4 = 0, length = 0, x4 = 0, y4 = 0;  // x4, y4: length-weighted cos, sin of angle4
};
const Chord& ChordOf(const cv::Point& d) {
  static const std::vector<Chord> table = [] {
    std::vector<Chord> t((2 * kChord + 1) * (2 * kChord + 1));
    for (int dy = -kChord; dy <= kChord; ++dy)
      for (int dx = -kChord; dx <= kChord; ++dx) {
        Chord& c = t[(dy + kChord) * (2 * kChord + 1) + dx + kChord];
        c.angle4 = 4 * std::atan2(double(dy), double(dx));
        c.length = std::hypot(double(dx), double(dy));
        c.x4 = c.length * std::cos(c.angle4), c.y4 = c.length * std::sin(c.angle4);
      }
    return t;
  }();
  return table[(d.y + kChord) * (2 * kChord + 1) + d.x + kChord];
}

}  // namespace

double EdgeYawDeg(const std::vector<cv::Point>& outline) {
  constexpr double kBand = 4 * 12.0 * CV_PI / 180;  // chords kept: within 12 deg of the mean
  const int n = int(outline.size());
  if (n < 2 * kChord) return 0;
  std::vector<const Chord*> chords(n);
  double sx = 0, sy = 0;
  for (int i = 0; i < n; ++i) {
    const cv::Point d = outline[(i + kChord) % n] - outline[i];
    if (std::abs(d.x) > kChord || std::abs(d.y) > kChord) return 0;  // not a traced outline
    chords[i] = &ChordOf(d);
    sx += chords[i]->x4, sy += chords[i]->y4;
  }
  double mean = std::atan2(sy, sx);
  for (int pass = 0; pass < 2; ++pass) {
    sx = sy = 0;
    for (const Chord* c : chords) {
      if (std::abs(std::remainder(c->angle4 - mean, 2 * CV_PI)) >= kBand) continue;
      sx += c->x4, sy += c->y4;
    }
    if (sx != 0 || sy != 0) mean = std::atan2(sy, sx);
  }
  return std::remainder(mean / 4 * 180 / CV_PI, 90.0);
}

std::vector<cv::Mat> CutAlongSeams(const cv::Mat& blob, const cv::Mat& bgr, double min_part_area,
                                   SplitBuffers& b) {
  // Seams: thin structures darker than their surroundings on both sides. A shadow edge is a
  // step, not a valley, so the black-hat (closing minus image) does not fire on it; stud rims
  // are circles, so the straight-segment search below ignores them.
  const double side = std::sqrt(std::max(1.0, double(cv::countNonZero(blob))));
  Luminance(bgr, b.lum);
  const int k = std::clamp(static_cast<int>(side * 0.06) | 1, 5, 11);
  const double mean_lum = cv::mean(b.lum, blob)[0];
  const double seam_depth = std::max(10.0, 0.14 * mean_lum);
  Erode(blob, b.part, RowKernel::Rect(7, 7));
  // Seam pixels lie in the 7 x 7 erosion, and the closing at a pixel is at most the brightest
  // pixel of the kernel's k x k square around it. Without an eroded pixel that much darker
  // than the brightest of those squares, no pixel passes the black-hat's threshold and there
  // is no seam: the filter is not run (a blob of one flat colour with anti-aliased edges).
  if (cv::countNonZero(b.part) == 0) return {};
  Dilate(b.part, b.core, RowKernel::Rect(k, k));
  double brightest = 0, darkest_inner = 255;
  cv::minMaxLoc(b.lum, nullptr, &brightest, nullptr, nullptr, b.core);
  cv::minMaxLoc(b.lum, &darkest_inner, nullptr, nullptr, nullptr, b.part);
  if (darkest_inner >= brightest - seam_depth) return {};
  BlackHat(b.lum, b.blackhat, RowKernel::Ellipse(k));
  cv::threshold(b.blackhat, b.core, seam_depth, 255, cv::THRESH_BINARY);
  cv::bitwise_and(b.core, b.part, b.core);
  // A seam between bricks runs along a whole brick side; arcs of stud rims are shorter than
  // a stud. Without a camera the brick size is unknown: take a share of the blob's width.
  double min_seam = std::max(8.0, 0.45 * std::sqrt(min_part_area * 2.0));
  // Hough's threshold below is at least 0.7 of this min_seam: fewer seam pixels, no line.
  if (cv::countNonZero(b.core) < static_cast<int>(0.7 * min_seam)) return {};
  cv::findContours(blob, b.contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  if (!b.contours.empty()) {
    // The blob's own outline, not a speck beside it (a part grown from seeds can hold both).
    size_t largest = 0;
    for (size_t i = 1; i < b.contours.size(); ++i) {
      if (b.contours[i].size() > b.contours[largest].size()) largest = i;
    }
    const cv::RotatedRect r = cv::minAreaRect(b.contours[largest]);
    min_seam = std::max(min_seam, 0.4 * std::min(r.size.width, r.size.height));
  }
  std::vector<cv::Vec4i> lines;
  cv::HoughLinesP(b.core, lines, 1, CV_PI / 180, static_cast<int>(0.7 * min_seam), min_seam, 3);
  if (lines.empty()) return {};
  // A seam crosses its part from boundary to boundary: follow each segment's line through the
  // blob and keep the line whose chord is most covered by seam pixels.
  Dilate(b.core, b.core, RowKernel::Rect(3, 3));
  double best_cover = 0.6;
  cv::Point2f best_p, best_q;
  for (const cv::Vec4i& l : lines) {
    const cv::Point2f p0(l[0], l[1]), p1(l[2], l[3]);
    const float n = float(cv::norm(p1 - p0));
    if (n < 1) continue;
    const cv::Point2f d = (p1 - p0) / n, mid = 0.5f * (p0 + p1);
    float ends[2] = {0, 0};
    int on = 0, total = 0;
    for (int dir = 0; dir < 2; ++dir) {
      const float sign = dir == 0 ? 1.0f : -1.0f;
      for (float t = dir == 0 ? 0.0f : 1.0f;; t += 1.0f) {
        const cv::Point q(cvRound(mid.x + sign * t * d.x), cvRound(mid.y + sign * t * d.y));
        if (q.x < 0 || q.y < 0 || q.x >= blob.cols || q.y >= blob.rows || !blob.at<uint8_t>(q)) {
          ends[dir] = sign * t;
          break;
        }
        ++total;
        if (b.core.at<uint8_t>(q)) ++on;
      }
    }
    const double cover = total > 0 ? double(on) / total : 0;
    if (total >= min_seam && cover > best_cover) {
      best_cover = cover;
      best_p = mid + d * (ends[1] - 1.0f);
      best_q = mid + d * (ends[0] + 1.0f);
    }
  }
  if (best_cover <= 0.6) return {};
  blob.copyTo(b.seeds);
  cv::line(b.seeds, best_p, best_q, 0, 3);
  std::vector<cv::Mat> parts = GrowParts(blob, b.seeds, min_part_area, b);
  for (const cv::Mat& part : parts) {
    if (RectFill(part, b.contours) < 0.7) return {};
  }
  return parts;
}

std::vector<cv::Mat> SplitAtNecks(const cv::Mat& blob, double min_part_area, SplitBuffers& b) {
  cv::distanceTransform(blob, b.dist, cv::DIST_L2, 3);
  double max_dist = 0;
  cv::minMaxLoc(b.dist, nullptr, &max_dist);
  cv::threshold(b.dist, b.core, std::max(1.5, 0.5 * max_dist), 255, cv::THRESH_BINARY);
  b.core.convertTo(b.seeds, CV_8U);
  return GrowParts(blob, b.seeds, min_part_area, b);
}

// Cuts of a concave blob (L, T, offset bricks): a straight cut from each deep concavity
// along either axis of the blob's rectangle, or the distance transform's necks; the
// candidate whose worst part is the most rectangular wins if it beats the blob itself.
std::vector<cv::Mat> CutConcavities(const cv::Mat& blob, double min_part_area, SplitBuffers& b) {
  cv::findContours(blob, b.contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  if (b.contours.empty()) return {};
  size_t largest = 0;
  for (size_t i = 1; i < b.contours.size(); ++i) {
    if (b.contours[i].size() > b.contours[largest].size()) largest = i;
  }
  const std::vector<cv::Point> contour = b.contours[largest];
  const double own_fill = RectFill(blob, b.contours);
  if (own_fill >= 0.9 || contour.size() < 8) return {};
  std::vector<int> hull;
  cv::convexHull(contour, hull, false, false);
  std::vector<cv::Vec4i> defects;
  if (hull.size() > 3) {
    // OpenCV refuses contours that touch themselves ("convex hull indices are not
    // monotonous"); such a blob is then not split at concave corners, only by the other cues.
    try {
      cv::convexityDefects(contour, hull, defects);
    } catch (const cv::Exception&) {
      defects.clear();
    }
  }
  // Staircase edges of a small rotated brick dent the contour by up to a pixel: not a
  // concavity between bricks.
  const double min_depth =
      std::max(kMinDefectDepthPx, 0.04 * std::sqrt(double(cv::countNonZero(blob))));
  // Without a concave corner a blob has no neck either (the distance transform of a convex
  // region has one peak region): nothing to cut.
  bool concave = false;
  for (const cv::Vec4i& d : defects) concave = concave || d[3] / 256.0 >= min_depth;
  if (!concave) return {};
  const cv::RotatedRect rect = cv::minAreaRect(contour);
  const double reach = rect.size.width + rect.size.height;
  // Cuts run along the outline's edges, which the bricks' sides make, rather than along its
  // rectangle, which a staircase of bricks turns (kept clutter frames 16000-21039: false
  // detections 74 -> 58 from colour and 52 -> 36 with depth, recall +3 and +2 bricks; unseen
  // 24000-24079: recall 0.914 -> 0.923, precision 0.960 -> 0.968 from colour).
  const double a = EdgeYawDeg(contour) * CV_PI / 180.0;
  const cv::Point2f axes[2] = {{float(std::cos(a)), float(std::sin(a))},
                               {float(-std::sin(a)), float(std::cos(a))}};

  std::vector<cv::Mat> best;
  double best_score = own_fill + 0.08;
  // A candidate is measured part by part until one part is no fuller than the best so far.
  auto consider = [&](std::vector<cv::Mat> parts) {
    if (parts.size() < 2) return;
    double worst = 1;
    for (const cv::Mat& p : parts) {
      worst = std::min(worst, RectFill(p, b.contours));
      if (worst <= best_score) return;
    }
    best_score = worst, best = std::move(parts);
  };
  for (const cv::Vec4i& d : defects) {
    if (d[3] / 256.0 < min_depth) continue;
    const cv::Point2f p = contour[d[2]];
    for (const cv::Point2f& axis : axes) {
      blob.copyTo(b.seeds);  // into the buffer of the last candidate's, of the same size
      cv::line(b.seeds, p - axis * float(reach), p + axis * float(reach), 0, 2);
      consider(GrowParts(blob, b.seeds, min_part_area, b));
    }
  }
  consider(SplitAtNecks(blob, min_part_area, b));
  return best;
}

namespace {

void SplitRecursively(const cv::Mat& blob, const cv::Mat& bgr, double min_part_area,
                      SplitBuffers& b, const SplitCheck& keep_split, int depth, int levels,
                      std::vector<cv::Mat>& out) {
  std::vector<cv::Mat> parts;
  // A seam is a line a few pixels wide: only blobs tens of pixels across can show one.
  const bool seams_visible = !bgr.empty() && std::min(blob.rows, blob.cols) >= 40;
  if (depth < levels) {
    if (seams_visible) parts = CutAlongSeams(blob, bgr, min_part_area, b);
    if (parts.empty()) parts = CutConcavities(blob, min_part_area, b);
  }
  if (!parts.empty() && keep_split && !keep_split(blob, parts)) parts.clear();
  if (parts.empty()) {
    out.push_back(blob);
    return;
  }
  for (const cv::Mat& p : parts)
    SplitRecursively(p, bgr, min_part_area, b, keep_split, depth + 1, levels, out);
}

}  // namespace

std::vector<cv::Mat> SplitBlob(const cv::Mat& blob, const cv::Mat& bgr, double min_part_area,
                               SplitBuffers& b, const SplitCheck& keep_split, int levels) {
  std::vector<cv::Mat> out;
  SplitRecursively(blob.clone(), bgr, min_part_area, b, keep_split, 0, levels, out);
  return out;
}

}  // namespace brickkit::perception
