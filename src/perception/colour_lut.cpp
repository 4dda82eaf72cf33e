#include "perception/colour_lut.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <opencv2/core.hpp>

namespace brickkit::perception {

HueChroma ToHueChroma(double r, double g, double b) {
  HueChroma out;
  out.value = std::max({r, g, b});
  const double norm = std::sqrt(r * r + g * g + b * b);
  if (norm <= 1e-12) return out;
  // Components of the unit vector across the grey axis (opponent colour plane).
  const double x = (r - 0.5 * (g + b)) / norm;
  const double y = (std::sqrt(3.0) / 2.0) * (g - b) / norm;
  out.hue_deg = std::atan2(y, x) * 180.0 / M_PI;
  const double cos_grey = std::clamp((r + g + b) / (std::sqrt(3.0) * norm), -1.0, 1.0);
  out.chroma_deg = std::acos(cos_grey) * 180.0 / M_PI;
  return out;
}

namespace {

int Classify(const std::vector<ColourClass>& classes, const std::vector<double>& ref_hues, double r,
             double g, double b) {
  const HueChroma p = ToHueChroma(r, g, b);
  int best = 0;
  double best_distance = 1e9;
  for (size_t i = 0; i < classes.size(); ++i) {
    const ColourClass& c = classes[i];
    if (p.value < c.min_value || p.chroma_deg < c.min_chroma_deg) continue;
    if (p.value < c.dark_value && p.chroma_deg < c.dark_min_chroma_deg) continue;
    double d = std::abs(p.hue_deg - ref_hues[i]);
    if (d > 180) d = 360 - d;
    if (d <= c.hue_tolerance_deg && d < best_distance) {
      best_distance = d;
      best = static_cast<int>(i) + 1;
    }
  }
  return best;
}

std::vector<double> RefHues(const std::vector<ColourClass>& classes) {
  std::vector<double> hues;
  for (const ColourClass& c : classes)
    hues.push_back(ToHueChroma(c.rgb.x(), c.rgb.y(), c.rgb.z()).hue_deg);
  return hues;
}

}  // namespace

int ClassifyRgb(const std::vector<ColourClass>& classes, double r, double g, double b) {
  return Classify(classes, RefHues(classes), r, g, b);
}

namespace {

size_t HashClasses(const std::vector<ColourClass>& classes) {
  size_t h = classes.size();
  auto mix = [&h](double v) { h = h * 1000003u ^ std::hash<double>()(v); };
  for (const ColourClass& c : classes) {
    mix(c.rgb.x()), mix(c.rgb.y()), mix(c.rgb.z());
    mix(c.hue_tolerance_deg), mix(c.min_chroma_deg), mix(c.min_value);
    mix(c.dark_value), mix(c.dark_min_chroma_deg), mix(c.core_min_chroma_deg);
  }
  return h;
}

}  // namespace

namespace {

// The classes' tests in the form the table build evaluates for every cell: cosines instead of
// angles (no atan2 or acos per cell), the same decisions as Classify.
struct FastClass {
  float cos_min_chroma, cos_dark_min_chroma, cos_core_min_chroma, cos_hue_tolerance;
  float ref_x, ref_y;  // unit vector of the reference hue in the opponent plane
  float min_value, dark_value;
};

std::vector<FastClass> FastClasses(const std::vector<ColourClass>& classes,
                                   const std::vector<double>& ref_hues) {
  const double rad = M_PI / 180.0;
  std::vector<FastClass> out;
  for (size_t i = 0; i < classes.size(); ++i) {
    const ColourClass& c = classes[i];
    out.push_back({float(std::cos(c.min_chroma_deg * rad)),
                   float(std::cos(c.dark_min_chroma_deg * rad)),
                   float(std::cos(c.core_min_chroma_deg * rad)),
                   float(std::cos(std::min(180.0, c.hue_tolerance_deg) * rad)),
                   float(std::cos(ref_hues[i] * rad)), float(std::sin(ref_hues[i] * rad)),
                   float(c.min_value), float(c.dark_value)});
  }
  return out;
}

}  // namespace

void ColourLut::Build(const std::vector<ColourClass>& classes,
                      const std::array<float, 3>& gains_rgb) {
  const size_t hash = HashClasses(classes);
  ++calls_;
  int oldest = 0;
  for (int k = 0; k < kTables; ++k) {
    Table& t = tables_[k];
    if (t.last_used > 0 && t.gains == gains_rgb && t.classes_hash == hash) {
      t.last_used = calls_;
      current_ = k;
      return;
    }
    if (t.last_used < tables_[oldest].last_used) oldest = k;
  }
  Table& t = tables_[oldest];
  Fill(t, classes, gains_rgb);
  t.gains = gains_rgb;
  t.classes_hash = hash;
  t.last_used = calls_;
  current_ = oldest;
  ++builds_;
}

namespace {

// The planes are compiled for AVX2 too (BRICKKIT_AVX2_CLONES): eight cells an instruction,
// not four. Not FMA: the same roundings, so the same table (300 tables of seeded gains, the
// SSE2 build against the AVX2 one: every label, core and opponent cell equal).
constexpr int kLevels = ColourLut::kLevels, kBits = ColourLut::kBits;
using Levels = std::array<std::array<float, kLevels>, 3>;

BRICKKIT_AVX2_CLONES void FillRows(const Levels& level, const std::vector<FastClass>& fast,
                                   float cos_deep, uint8_t* labels, uint8_t* cores,
                                   uint8_t* opponents) {
  // One plane of cells (qb fixed, every qg and qr: 1024 cells) at a time, in float, without
  // branches or divisions, so that the compiler evaluates eight cells per instruction with
  // AVX2 (four without): the build is redone whenever a new light comes. Cell by cell in
  // double it took 0.42-0.58 ms; a row of 32 cells at a time in double 0.10 ms; this 0.04 ms
  // (brickkit_bench's BM_ColourLutBuild). The tests of angles are made on their cosines times
  // the vectors' lengths: cos_grey <= c is sum / sqrt(3) <= c * norm. Against the double
  // build, over 300 tables of random gains: every class label and core the same, and the
  // opponent value 1 apart on 1.7% of cells, at exact ties of its rounding (255 * opp ending
  // in .5, as the gains' 1/32 steps make it).
  constexpr int kPlane = kLevels * kLevels;
  std::array<float, kPlane> r_of, g_of;  // the same for every plane
  for (int i = 0; i < kPlane; ++i) r_of[i] = level[0][i % kLevels], g_of[i] = level[1][i / kLevels];
  std::array<float, kPlane> grey, norm, value, opponent, hx, hy, hue_len, best_dot;
  // The winner so far: its number (a whole number; float keeps the loops' lanes) and the
  // cosine of its core_min_chroma_deg.
  std::array<float, kPlane> label, core_cos;
  std::array<int32_t, kPlane> label_int, core_int, opponent_int;
  const float sqrt3_2 = std::sqrt(3.0f) / 2.0f, inv_sqrt3 = 1.0f / std::sqrt(3.0f);
  for (int qb = 0; qb < kLevels; ++qb) {
    const float b = level[2][qb];
    for (int i = 0; i < kPlane; ++i) {
      const float r = r_of[i], g = g_of[i];
      // As ToHueChroma: the opponent components; the grey axis's component over sqrt(3).
      const float x = r - 0.5f * (g + b), y = sqrt3_2 * (g - b);
      const float opp = std::sqrt(x * x + y * y);
      norm[i] = std::sqrt(r * r + g * g + b * b);
      grey[i] = (r + g + b) * inv_sqrt3;
      value[i] = std::max(r, std::max(g, b));
      // The hue's vector and its length; a grey has hue 0 (atan2(0, 0)).
      const bool chromatic = opp > 0;
      hx[i] = chromatic ? x : 1.0f;
      hy[i] = chromatic ? y : 0.0f;
      hue_len[i] = chromatic ? opp : 1.0f;
      opponent[i] = opp;
      label[i] = 0, core_cos[i] = 0;
      best_dot[i] = -1e30f;
    }
    for (size_t k = 0; k < fast.size(); ++k) {
      // Copies: the loop then keeps them in registers.
      const FastClass c = fast[k];
      const float number = float(k + 1);
      for (int i = 0; i < kPlane; ++i) {
        // The hue's cosine to the class's, times hue_len (the same for every class).
        const float dot = hx[i] * c.ref_x + hy[i] * c.ref_y;
        // & and |, not && and ||: no branch to break the loop's vectorisation.
        const bool takes =
            (value[i] >= c.min_value) & (grey[i] <= c.cos_min_chroma * norm[i]) &
            ((value[i] >= c.dark_value) | (grey[i] <= c.cos_dark_min_chroma * norm[i])) &
            (dot >= c.cos_hue_tolerance * hue_len[i]) & (dot > best_dot[i]);
        // Read before the selects: a load inside a ?: is one the vectoriser will not make.
        const float was_dot = best_dot[i], was_label = label[i], was_cos = core_cos[i];
        best_dot[i] = takes ? dot : was_dot;
        label[i] = takes ? number : was_label;
        core_cos[i] = takes ? c.cos_core_min_chroma : was_cos;
      }
    }
    // The winner's core, and every value as a whole number: in two steps (to 32 bits, then
    // to 8) so that both loops vectorise.
    for (int i = 0; i < kPlane; ++i) {
      const bool core_ok = (label[i] > 0) & (grey[i] <= core_cos[i] * norm[i]);
      const bool deep = grey[i] <= cos_deep * norm[i];
      label_int[i] = static_cast<int32_t>(label[i]);
      core_int[i] = core_ok ? (deep ? 2 : 1) : 0;
      opponent_int[i] = static_cast<int32_t>(std::min(255.0f, 255.0f * opponent[i] + 0.5f));
    }
    const int plane = qb << (2 * kBits);
    for (int i = 0; i < kPlane; ++i) {
      labels[plane + i] = static_cast<uint8_t>(label_int[i]);
      cores[plane + i] = static_cast<uint8_t>(core_int[i]);
      opponents[plane + i] = static_cast<uint8_t>(opponent_int[i]);
    }
  }
}

}  // namespace

void ColourLut::Fill(Table& t, const std::vector<ColourClass>& classes,
                     const std::array<float, 3>& gains_rgb) {
  // FillRows writes every cell: no clearing first.
  t.labels.resize(size_t{1} << (3 * kBits));
  t.opponent.resize(size_t{1} << (3 * kBits));
  t.core.resize(size_t{1} << (3 * kBits));
  const double step = 256.0 / ColourLut::kLevels;
  const std::vector<FastClass> fast = FastClasses(classes, RefHues(classes));
  // The centre of each quantisation level, scaled to [0, 1] and white-balanced per channel.
  // Clipped like a sensor: a blown-out highlight stays white after the gains.
  Levels level{};  // r, g, b
  for (int c = 0; c < 3; ++c) {
    for (int q = 0; q < kLevels; ++q)
      level[c][q] = float(std::min(1.0, (q + 0.5) * step / 255.0 * gains_rgb[c]));
  }
  FillRows(level, fast, float(std::cos(ColourLut::kDeepChromaDeg * M_PI / 180.0)), t.labels.data(),
           t.core.data(), t.opponent.data());
}

// The table colour: per-channel medians of the brighter half of a sparse sample of the crop.
// Returned as gains that map it to white, quantised so that the table LUT can be reused.
std::array<float, 3> WhiteBalanceGains(const cv::Mat& crop, std::vector<int>& sums) {
  const int step = std::max(2, std::min(crop.cols, crop.rows) / 64);
  sums.clear();
  for (int y = step / 2; y < crop.rows; y += step) {
    const uint8_t* p = crop.ptr<uint8_t>(y);
    for (int x = step / 2; x < crop.cols; x += step) {
      sums.push_back(p[3 * x] + p[3 * x + 1] + p[3 * x + 2]);
    }
  }
  if (sums.size() < 16) return {1, 1, 1};
  std::vector<int> sorted = sums;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const int threshold = sorted[sorted.size() / 2];
  int hist[3][256] = {};
  int n = 0;
  for (int y = step / 2; y < crop.rows; y += step) {
    const uint8_t* p = crop.ptr<uint8_t>(y);
    for (int x = step / 2; x < crop.cols; x += step) {
      const uint8_t* q = p + 3 * x;
      if (q[0] + q[1] + q[2] < threshold) continue;
      ++hist[0][q[0]], ++hist[1][q[1]], ++hist[2][q[2]], ++n;
    }
  }
  std::array<float, 3> gains{};  // r, g, b
  for (int c = 0; c < 3; ++c) {
    int acc = 0, median = 255;
    for (int i = 0; i < 256; ++i) {
      acc += hist[c][i];
      if (2 * acc >= n) {
        median = std::max(i, 1);
        break;
      }
    }
    const float g = std::clamp(255.0f / median, 1.0f, 4.0f);
    gains[2 - c] = std::round(g * 32.0f) / 32.0f;
  }
  return gains;
}

}  // namespace brickkit::perception
