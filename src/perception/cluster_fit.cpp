#include "perception/cluster_fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "perception/blob_split.hpp"

namespace brickkit::perception {

namespace {

constexpr int kBeam = 8;          // states kept after each placement
constexpr int kMaxBricks = 3;     // clusters of up to three bricks
constexpr double kAccept = 0.12;  // largest unexplained share of the blob's area
// The same for a pair told from the one brick a part was read as (pairs_only): two bricks make
// a small blob, whose pixel edges are a larger share of it (clutter 17002, 19016: two 2x2 side
// by side, 5.1 and 3.7 mm apart along the seam, fitted leaving 12.7% and 13.9%, the one brick
// 26-27%). Kept clutter frames 16000-21039: 2324/3, 2322/2 -> 2327/3, 2325/2; fresh 29000-29079
// 780/1, 781/0 -> 781/1, 782/0; 24000-26079 and 28000-28079 the same.
constexpr double kAcceptPair = 0.14;
constexpr double kAmbiguous = 0.02;      // another fit this close (share of the area): ambiguous
constexpr double kPerBrick = 0.03;       // cost of one more brick, share of the blob's area
constexpr double kBetterThanOne = 0.05;  // how much less a fit must cost than one brick's
// A fit that would be accepted with another fit this much further off than kAmbiguous asks
// is clear: the searches left (the pad of side faces, the other turns) are not made.
constexpr double kClear = 0.02;
// Bricks under this many pixels wide are searched once more, a pixel wider, when no fit is
// accepted: see the pass loop in FitCluster.
constexpr int kNarrowPx = 6;

struct Placed {
  cv::Rect r;          // in the rotated canvas
  int member = 0;      // family index
  cv::Point2f centre;  // in the part's frame
};

// Whether two placed bricks are one: the same member at the same place (3 px).
bool PlacedAlike(const Placed& a, const Placed& b) {
  return a.member == b.member && cv::norm(a.centre - b.centre) < 3.0;
}

// Whether two fits are one decomposition: their bricks placed alike, one for one.
bool SameFit(const std::vector<Placed>& a, const std::vector<Placed>& b) {
  if (a.size() != b.size()) return false;
  std::vector<bool> used(b.size(), false);
  for (const Placed& p : a) {
    bool found = false;
    for (size_t j = 0; j < b.size() && !found; ++j) {
      if (!used[j] && PlacedAlike(b[j], p)) used[j] = found = true;
    }
    if (!found) return false;
  }
  return true;
}

struct State {
  std::vector<Placed> rects;
  cv::Mat value;         // CV_8U: 1 on blob pixels not yet covered, 0 elsewhere
  double cost = 0;       // pixels missed + wrongly covered + covered twice
  double uncovered = 0;  // blob pixels not yet covered (missed so far)
};

// A state with one more rectangle, before the beam keeps it or not.
struct Candidate {
  Placed placed;
  double cost = 0;
  int parent = 0;   // index of the state it adds to
  int covered = 0;  // blob pixels it covers that were not covered yet
};

// The placement of a w x h rectangle in the window that gains most (uncovered blob
// pixels it covers less the other pixels it covers), the first in raster order, among those
// covering more than at_least uncovered pixels; its gain, or no gain. sum: the integral image
// (CV_32S) of the window's value.
// Each row is first reduced to its largest count (GCC vectorises that loop at -O3) and
// searched for it only when it beats the best. A row whose band of h rows holds no more
// uncovered pixels than the best count cannot beat it and is skipped, as is a size larger
// than twice the pixels left (no placement of it gains): the result is the same.
constexpr int kNoGain = -1 << 30;
int BestPlacement(const cv::Mat& sum, int w, int h, int at_least, cv::Rect* best) {
  const int cols = sum.cols - 1, rows = sum.rows - 1;
  if (w > cols || h > rows || 2 * sum.at<int>(rows, cols) <= w * h) return kNoGain;
  int best_count = std::max(-1, at_least), first = best_count;
  const int x_end = cols - w;  // last x, inclusive
  for (int y = 0; y + h <= rows; ++y) {
    const int* top = sum.ptr<int>(y);
    const int* bottom = sum.ptr<int>(y + h);
    if (std::min(w * h, bottom[cols] - top[cols]) <= best_count) continue;
    int row_best = -1;
    for (int x = 0; x <= x_end; ++x) {
      row_best = std::max(row_best, bottom[x + w] - bottom[x] - top[x + w] + top[x]);
    }
    if (row_best <= best_count) continue;
    best_count = row_best;
    for (int x = 0; x <= x_end; ++x) {
      if (bottom[x + w] - bottom[x] - top[x + w] + top[x] == row_best) {
        *best = cv::Rect(x, y, w, h);
        break;
      }
    }
  }
  return best_count == first ? kNoGain : 2 * best_count - w * h;
}

}  // namespace

namespace {
// Whether two placed rectangles make one: side by side along a shared side whose ends are
// within a pixel of each other's, with at most a pixel's gap or overlap between them.
bool MergeIntoOne(const cv::Rect& a, const cv::Rect& b) {
  auto near = [](int p, int q) { return std::abs(p - q) <= 1; };
  const bool rows_alike = near(a.y, b.y) && near(a.br().y, b.br().y);
  const bool cols_alike = near(a.x, b.x) && near(a.br().x, b.br().x);
  const bool side_by_side_x = near(a.br().x, b.x) || near(b.br().x, a.x);
  const bool side_by_side_y = near(a.br().y, b.y) || near(b.br().y, a.y);
  return (rows_alike && side_by_side_x) || (cols_alike && side_by_side_y);
}
}  // namespace

bool MakeOneRectangle(const std::vector<FittedBrick>& fitted) {
  std::vector<cv::Rect> rects;
  for (const FittedBrick& f : fitted) rects.push_back(f.placed);
  // Merge pairs that make one rectangle until none does.
  for (bool merged = true; merged && rects.size() > 1;) {
    merged = false;
    for (size_t i = 0; i < rects.size() && !merged; ++i) {
      for (size_t j = i + 1; j < rects.size() && !merged; ++j) {
        if (!MergeIntoOne(rects[i], rects[j])) continue;
        rects[i] |= rects[j];
        rects.erase(rects.begin() + long(j));
        merged = true;
      }
    }
  }
  return rects.size() == 1;
}

std::vector<FittedBrick> FitCluster(const cv::Mat& part, double px_per_m,
                                    const std::vector<FamilyMember>& family, bool pairs_only) {
  const int max_bricks = pairs_only ? 2 : kMaxBricks;
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(part, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  if (contours.empty() || family.empty() || px_per_m <= 0) return {};
  size_t largest = 0;
  for (size_t i = 1; i < contours.size(); ++i) {
    if (contours[i].size() > contours[largest].size()) largest = i;
  }
  const cv::RotatedRect rect = cv::minAreaRect(contours[largest]);
  const double area = cv::countNonZero(part);
  if (area < 20) return {};
  std::vector<Placed> best;
  cv::Mat best_turn;
  double best_cost = 1e18, best_single = 1e18;
  double other_cost = 1e18;  // the best fit of another decomposition
  cv::Mat first_sum, sum;
  std::vector<Candidate> candidates;
  std::vector<double> kept_costs;  // the kBeam cheapest candidates' costs, ascending
  // The fits of two bricks or more within kAmbiguous of the best so far when found (the best
  // only gets cheaper: the others can be no nearer the final best).
  // Fixed-size, so that keeping one allocates nothing.
  struct Fit {
    double cost = 0;
    std::array<Placed, kMaxBricks> rects;
    size_t n = 0;
  };
  std::vector<Fit> fits;
  // Whether the best fit so far explains the blob (two bricks or more, within kAccept, clearly
  // better than one brick), and whether it is accepted as well: with another fit at least
  // margin further off than kAmbiguous asks.
  auto good = [&] {
    return best.size() >= 2 &&
           best_cost - kPerBrick * best.size() <= (pairs_only ? kAcceptPair : kAccept) &&
           best_cost <= best_single - kBetterThanOne;
  };
  auto accepted = [&](double margin) {
    return good() && other_cost >= best_cost + kAmbiguous + margin;
  };
  // Brick sides in pixels, the top faces' (length, width); whether any brick is narrow.
  std::vector<cv::Size> top_px;
  bool narrow = false;
  for (const FamilyMember& m : family) {
    top_px.emplace_back(std::max(2, int(std::lround(m.length * px_per_m))),
                        std::max(2, int(std::lround(m.width * px_per_m))));
    narrow = narrow || top_px.back().height < kNarrowPx;
  }
  // Bricks of a cluster share their yaw, and the sides of the blob's outline run along it; the
  // rectangle of a staircase of them is turned from it. So the fit is tried at the yaw of the
  // outline's edges and a degree either side of it. Against five turns of the rectangle,
  // 2.5 deg apart, on the kept clutter frames (seeds 16000-21039): recall 0.911 -> 0.926 from
  // colour and 0.907 -> 0.923 with depth, precision no lower, the mean of the six sets' yaw
  // p95 2.80 -> 2.31 and 2.59 -> 2.33 deg; and three searches instead of five.
  // The turns either side, and the pad below, are searched only while no clear fit is found
  // (kClear). Against searching them always, on the same frames: matched bricks 2216 -> 2217
  // from colour and 2207 -> 2210 with depth, false detections 32 -> 33 and 31 -> 31, the mean
  // yaw p95 2.36 -> 2.30 and 2.33 -> 2.29 deg; Detect 9% fewer instructions (callgrind).
  const double edge_turn = std::remainder(EdgeYawDeg(contours[largest]) - rect.angle, 90.0);
  for (const double turn_deg : {edge_turn, edge_turn - 1.0, edge_turn + 1.0}) {
    // The canvas: the part turned by the trial yaw, so that its bricks' sides run along the
    // axes.
    const int side = int(std::ceil(std::hypot(part.cols, part.rows))) + 4;
    cv::Mat turn = cv::getRotationMatrix2D(rect.center, rect.angle + turn_deg, 1.0);
    turn.at<double>(0, 2) += 0.5 * side - rect.center.x;
    turn.at<double>(1, 2) += 0.5 * side - rect.center.y;
    cv::Mat canvas;
    cv::warpAffine(part, canvas, turn, {side, side}, cv::INTER_NEAREST, cv::BORDER_CONSTANT, 0);
    const cv::Rect extent = cv::boundingRect(canvas);
    const double canvas_area = cv::countNonZero(canvas);
    if (extent.area() == 0) continue;
    // Rectangles are placed within a pixel of the extent: the search runs on that window.
    const cv::Rect window =
        cv::Rect(extent.x - 1, extent.y - 1, extent.width + 2, extent.height + 2) &
        cv::Rect(0, 0, side, side);
    cv::Mat value;
    cv::threshold(canvas(window), value, 0, 1, cv::THRESH_BINARY);
    cv::integral(value, first_sum, CV_32S);  // every search's first placement is made on it
    cv::Mat back;
    cv::invertAffineTransform(turn, back);
    // Side faces widen a brick's image by up to a pixel here: pass 1 pads every side by one.
    // A pad of 2 won 2 of 391 fits (clutter seeds 16000-18039) and its searches were a third
    // of the fit's instructions; without it, recall, precision and pose errors were the same
    // on dev seeds 100-139 and on 16000-20039, and clutter 21000-21039 matched 3 bricks more:
    // it is not searched.
    // A narrow brick's width is rounded further from its image than a wide one's, and a pixel
    // is a fifth of it: a 1x4 is 5.19 px wide here, searched as 5, and its image spans 6 to 7
    // px where its edges or side faces show (clutter 21003: a 2x3, a 1x4 and a 2x2 end to end,
    // fitted leaving 13.2% of the blob along the 1x4's sides). The pad of pass 1 widens the
    // wide bricks too, past their images. So when no fit is accepted, pass 2 searches again
    // with only the bricks under kNarrowPx a pixel wider. Kept clutter frames 16000-21039,
    // matched / false from colour, then depth: 2327/3, 2325/2 -> 2333/3, 2331/2; 24000-24079
    // 770/4, 769/1 -> 771/4, 769/1; 25000-25079 773/2, 770/3 -> 778/2, 775/3; 26000-26079
    // 783/3, 778/1 -> 784/3, 779/1; 28000-28079 780/5 -> 782/5 in both; 29000-29079 781/1,
    // 782/0 -> 782/1, 783/0. With depth 24068's 2x2 and 26043's 2x4 and 1x4 were lost.
    for (int pass = 0; pass < 3; ++pass) {
      if (pass == 1 && (pairs_only || accepted(kClear))) continue;
      if (pass == 2 && (!narrow || accepted(0.0))) continue;
      const int pad = pass == 1 ? 1 : 0;
      for (int along = 0; along < 2; ++along) {
        // Brick sides in pixels: the top face plus the side faces seen (pad, or pass 2's pixel
        // across a narrow brick).
        std::vector<cv::Size> sizes;
        for (const cv::Size& top : top_px) {
          const int l = top.width + pad;
          int w = top.height + pad;
          if (pass == 2 && w < kNarrowPx) ++w;
          sizes.push_back(along ? cv::Size(w, l) : cv::Size(l, w));
        }
        std::vector<State> states(1);
        states[0].value = value;
        states[0].cost = canvas_area;
        states[0].uncovered = canvas_area;
        for (int n = 1; n <= max_bricks; ++n) {
          // Every state's best placement of every size; the kBeam cheapest become states.
          // Once kBeam candidates are in hand, a placement is looked for only if it can cost less
          // than the kBeamth cheapest: it would be cut otherwise (the sort is stable, so one of
          // equal cost comes after those already found).
          candidates.clear();
          kept_costs.clear();
          for (size_t si = 0; si < states.size(); ++si) {
            const State& st = states[si];
            // A fit of the last placement matters only if it could be the best or another
            // as good as the best (within kAmbiguous). One more brick lowers the cost by at
            // most the pixels left uncovered, so a state whose wrongly and doubly covered
            // pixels already cost more than that bound has no such fit: its placements are
            // not searched. The result is the same: were one of its fits among the beam's
            // kBeam cheapest, whatever takes that place costs more still; were none, the
            // beam keeps the same fits. (Callgrind, clutter seeds 16000-16009: the cluster
            // fit's instructions -9%; detections equal on every kept frame.)
            if (n == max_bricks && best_cost < 1e17) {
              const double floor = (st.cost - st.uncovered) / canvas_area + kPerBrick * max_bricks;
              if (floor >= best_cost + kAmbiguous) continue;
            }
            if (n > 1) cv::integral(st.value, sum, CV_32S);
            const cv::Mat& st_sum = n > 1 ? sum : first_sum;
            for (size_t mi = 0; mi < sizes.size(); ++mi) {
              const cv::Size& sz = sizes[mi];
              // cost = st.cost - (2 count - w h) < cut  <=>  2 count > st.cost - cut + w h.
              int at_least = -1;
              if (kept_costs.size() == size_t(kBeam)) {
                const double bound =
                    std::floor(0.5 * (st.cost - kept_costs.back() + sz.width * sz.height));
                at_least = int(std::clamp(bound, -1.0, 1e9));
              }
              cv::Rect r;
              const int gain = BestPlacement(st_sum, sz.width, sz.height, at_least, &r);
              if (gain <= 0) continue;
              r += window.tl();  // in the canvas
              const double cu = r.x + 0.5 * (r.width - 1), cv_ = r.y + 0.5 * (r.height - 1);
              const double* bk = back.ptr<double>(0);
              const Placed placed{r, int(mi),
                                  cv::Point2f(float(bk[0] * cu + bk[1] * cv_ + bk[2]),
                                              float(bk[3] * cu + bk[4] * cv_ + bk[5]))};
              candidates.push_back(
                  {placed, st.cost - gain, int(si), (gain + sz.width * sz.height) / 2});
              kept_costs.insert(
                  std::upper_bound(kept_costs.begin(), kept_costs.end(), st.cost - gain),
                  st.cost - gain);
              if (kept_costs.size() > size_t(kBeam)) kept_costs.pop_back();
            }
          }
          std::stable_sort(candidates.begin(), candidates.end(),
                           [](const Candidate& x, const Candidate& y) { return x.cost < y.cost; });
          if (candidates.size() > size_t(kBeam)) candidates.resize(kBeam);
          std::vector<State> next(candidates.size());
          for (size_t i = 0; i < candidates.size(); ++i) {
            const Candidate& c = candidates[i];
            const State& parent = states[c.parent];
            next[i].rects = parent.rects;
            next[i].rects.push_back(c.placed);
            next[i].cost = c.cost;
            if (n == max_bricks) continue;  // the last placement's states are not searched from
            next[i].uncovered = parent.uncovered - c.covered;
            next[i].value = parent.value.clone();
            // Row by row: Mat::setTo on a small rectangle cost ten times the writes.
            const cv::Rect cover = c.placed.r - window.tl();
            for (int y = cover.y; y < cover.y + cover.height; ++y)
              std::memset(next[i].value.ptr<uint8_t>(y) + cover.x, 0, size_t(cover.width));
          }
          for (const State& st : next) {
            const double c = (st.cost + kPerBrick * canvas_area * n) / canvas_area;
            if (n == 1) best_single = std::min(best_single, c);
            if (n < 2) continue;
            if (c < best_cost + kAmbiguous) {  // n <= kMaxBricks rects
              Fit f{c, {}, st.rects.size()};
              std::copy(st.rects.begin(), st.rects.end(), f.rects.begin());
              fits.push_back(f);
            }
            if (c < best_cost) {
              if (!best.empty() && !SameFit(best, st.rects))
                other_cost = std::min(other_cost, best_cost);
              best_cost = c, best = st.rects, best_turn = turn;
            } else if (!SameFit(best, st.rects)) {
              other_cost = std::min(other_cost, c);
            }
          }
          // No fit of two bricks or more costs less than their kPerBrick each: once one brick
          // explains the blob within that (and kBetterThanOne) of it, none can be good().
          if (n == 1 && best_single < 2 * kPerBrick + kBetterThanOne) return {};
          states = std::move(next);
          if (states.empty()) break;
        }
      }
    }
    if (accepted(kClear)) break;
  }
  // Ambiguous (another decomposition explains the blob about as well: bricks of other sizes or
  // in another order): only the bricks that every fit within kAmbiguous of the best places
  // alike (member and centre within 3 px) are fitted; the rest of the blob is one part, of
  // touching bricks. (Clutter 16027: a 2x3 and a 2x2 end to end with a 1x4 along them; the
  // two orders of the first two fit as well, the 1x4 is the same in both.) None such, or the
  // fit is no good: no fit; the blob stays one of touching bricks. Against no fit for any
  // ambiguous blob, kept clutter frames 16000-21039, matched / false from colour, then with
  // depth: 2239/24, 2231/22 -> 2243/22, 2235/21; at four samples a pixel 2252/25, 2239/19 ->
  // 2261/23, 2249/18; unseen 24000-24079 739/9, 738/9 -> 743/9, 742/9, its centre p95 5.76,
  // 6.51 -> 4.67, 5.87 mm. The lighting frames' detections are the same.
  std::vector<bool> common(best.size(), true);
  if (!accepted(0.0)) {
    if (!good()) return {};
    for (const Fit& f : fits) {
      if (f.cost >= best_cost + kAmbiguous) continue;
      for (size_t i = 0; i < best.size(); ++i) {
        bool placed_alike = false;
        for (size_t k = 0; k < f.n && !placed_alike; ++k)
          placed_alike = PlacedAlike(f.rects[k], best[i]);
        common[i] = common[i] && placed_alike;
      }
    }
    const auto n_common = std::count(common.begin(), common.end(), true);
    if (n_common == 0 || n_common == static_cast<long>(best.size())) return {};
  }
  const cv::Mat turn = best_turn;
  // Each part pixel goes to the rectangle it lies in, or the nearest one (side faces, edges).
  std::vector<FittedBrick> out(best.size());
  for (size_t i = 0; i < best.size(); ++i) {
    out[i].mask = cv::Mat::zeros(part.size(), CV_8U);
    out[i].placed = best[i].r;
  }
  const double* t = turn.ptr<double>(0);
  for (int y = 0; y < part.rows; ++y) {
    const uint8_t* in = part.ptr<uint8_t>(y);
    for (int x = 0; x < part.cols; ++x) {
      if (!in[x]) continue;
      const double u = t[0] * x + t[1] * y + t[2], v = t[3] * x + t[4] * y + t[5];
      // A pixel inside two rectangles (they overlap where a pixel's worth of sides were
      // searched) goes to the one it lies deeper in: its distance from the centre over the
      // side, the larger of the two axes'. (It went to the first placed: clutter 26043's two
      // 1x4 side by side, searched 6 px wide, overlapped by a column, and the second, 4 px
      // wide with depth, matched no brick.) Against the first placed, matched from colour,
      // then depth: kept clutter frames 16000-21039 2333, 2331 -> 2334, 2332, 26000-26079 784,
      // 779 -> 784, 781, the rest and the false detections the same, none lost. Centre p95
      // lower on 12 of the 20 sets and modes of 16000-28079, higher on none (17000-17039 from
      // colour 3.73 -> 3.55 mm, 18000-18039 1.81 -> 1.26); yaw p95 lower on 10, higher on 3
      // (18000-18039 with depth 1.60 -> 1.76 deg; 21000-21039 1.67 -> 1.70, 1.71 -> 1.80);
      // lighting the same.
      // Outside every rectangle, the nearest one (its squared distance, > 0); inside one, the
      // one it lies deepest in (its depth less 1, < 0).
      size_t owner = 0;
      double nearest = 1e18;
      for (size_t i = 0; i < best.size(); ++i) {
        const cv::Rect& r = best[i].r;
        const double du = std::max({r.x - 0.5 - u, 0.0, u - (r.x + r.width - 0.5)});
        const double dv = std::max({r.y - 0.5 - v, 0.0, v - (r.y + r.height - 0.5)});
        const double d = du > 0 || dv > 0
                             ? du * du + dv * dv
                             : std::max(std::abs(u - (r.x + 0.5 * (r.width - 1))) / r.width,
                                        std::abs(v - (r.y + 0.5 * (r.height - 1))) / r.height) -
                                   1.0;
        if (d < nearest) nearest = d, owner = i;
      }
      out[owner].mask.at<uint8_t>(y, x) = 255;
    }
  }
  for (const FittedBrick& f : out) {
    if (cv::countNonZero(f.mask) < 0.3 * area / best.size()) return {};
  }
  if (std::find(common.begin(), common.end(), false) == common.end()) return out;
  // The bricks the fits agree on, and the rest as one part.
  std::vector<FittedBrick> agreed;
  FittedBrick rest;
  rest.mask = cv::Mat::zeros(part.size(), CV_8U);
  rest.certain = false;
  for (size_t i = 0; i < out.size(); ++i) {
    if (common[i]) {
      agreed.push_back(out[i]);
    } else {
      rest.mask |= out[i].mask;
    }
  }
  agreed.push_back(rest);
  return agreed;
}

}  // namespace brickkit::perception
