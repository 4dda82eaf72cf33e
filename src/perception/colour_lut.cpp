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
  double cos_min_chroma, cos_dark_min_chroma, cos_core_min_chroma, cos_hue_tolerance;
  double ref_x, ref_y;  // unit vector of the reference hue in the opponent plane
  double min_value, dark_value;
};

std::vector<FastClass> FastClasses(const std::vector<ColourClass>& classes,
                                   const std::vector<double>& ref_hues) {
  const double rad = M_PI / 180.0;
  std::vector<FastClass> out;
  for (size_t i = 0; i < classes.size(); ++i) {
    const ColourClass& c = classes[i];
    out.push_back({std::cos(c.min_chroma_deg * rad), std::cos(c.dark_min_chroma_deg * rad),
                   std::cos(c.core_min_chroma_deg * rad),
                   std::cos(std::min(180.0, c.hue_tolerance_deg) * rad),
                   std::cos(ref_hues[i] * rad), std::sin(ref_hues[i] * rad), c.min_value,
                   c.dark_value});
  }
  return out;
}

}  // namespace

void ColourLut::Build(const std::vector<ColourClass>& classes,
                      const std::array<float, 3>& gains_rgb) {
  const size_t hash = HashClasses(classes);
  if (!table_.empty() && gains_rgb == gains_ && hash == classes_hash_) return;
  table_.assign(size_t{1} << (3 * kBits), 0);
  opponent_.assign(size_t{1} << (3 * kBits), 0);
  core_.assign(size_t{1} << (3 * kBits), 0);
  const double step = 256.0 / kLevels;
  const std::vector<FastClass> fast = FastClasses(classes, RefHues(classes));
  const double cos_deep = std::cos(kDeepChromaDeg * M_PI / 180.0);
  // The centre of each quantisation level, scaled to [0, 1] and white-balanced per channel.
  // Clipped like a sensor: a blown-out highlight stays white after the gains.
  std::array<std::array<double, kLevels>, 3> level{};  // r, g, b
  for (int c = 0; c < 3; ++c) {
    for (int q = 0; q < kLevels; ++q)
      level[c][q] = std::min(1.0, (q + 0.5) * step / 255.0 * gains_rgb[c]);
  }
  // One row of cells (qb, qg fixed, every qr) at a time, without branches or divisions, so
  // that the compiler evaluates two cells per instruction: the build is redone whenever the
  // light changes (0.42-0.58 ms cell by cell, 0.22 ms so, 200 builds timed alone). The
  // tests of angles are made on their cosines times the vectors' lengths: cos_grey <= c is
  // sum / sqrt(3) <= c * norm. The decisions are those of the cell-by-cell build: detections
  // compared equal on 320 rendered frames and the five photographs.
  std::array<double, kLevels> grey, norm, value, opponent, hx, hy, hue_len, best_dot;
  std::array<int, kLevels> label, core;
  const double sqrt3_2 = std::sqrt(3.0) / 2.0, inv_sqrt3 = 1.0 / std::sqrt(3.0);
  for (int qb = 0; qb < kLevels; ++qb) {
    for (int qg = 0; qg < kLevels; ++qg) {
      const double g = level[1][qg], b = level[2][qb];
      for (int qr = 0; qr < kLevels; ++qr) {
        const double r = level[0][qr];
        // As ToHueChroma: the opponent components; the grey axis's component over sqrt(3).
        const double x = r - 0.5 * (g + b), y = sqrt3_2 * (g - b);
        const double opp = std::sqrt(x * x + y * y);
        norm[qr] = std::sqrt(r * r + g * g + b * b);
        grey[qr] = (r + g + b) * inv_sqrt3;
        value[qr] = std::max(r, std::max(g, b));
        // The hue's vector and its length; a grey has hue 0 (atan2(0, 0)).
        const bool chromatic = opp > 0;
        hx[qr] = chromatic ? x : 1.0;
        hy[qr] = chromatic ? y : 0.0;
        hue_len[qr] = chromatic ? opp : 1.0;
        opponent[qr] = opp;
        label[qr] = 0, core[qr] = 0;
        best_dot[qr] = -1e30;
      }
      for (size_t i = 0; i < fast.size(); ++i) {
        // Copies: the loop then keeps them in registers.
        const FastClass c = fast[i];
        for (int qr = 0; qr < kLevels; ++qr) {
          // The hue's cosine to the class's, times hue_len (the same for every class).
          const double dot = hx[qr] * c.ref_x + hy[qr] * c.ref_y;
          // & and |, not && and ||: no branch to break the loop's vectorisation.
          const bool takes =
              (value[qr] >= c.min_value) & (grey[qr] <= c.cos_min_chroma * norm[qr]) &
              ((value[qr] >= c.dark_value) | (grey[qr] <= c.cos_dark_min_chroma * norm[qr])) &
              (dot >= c.cos_hue_tolerance * hue_len[qr]) & (dot > best_dot[qr]);
          best_dot[qr] = takes ? dot : best_dot[qr];
          label[qr] = takes ? int(i) + 1 : label[qr];
          const int own_core = grey[qr] > c.cos_core_min_chroma * norm[qr] ? 0
                               : grey[qr] > cos_deep * norm[qr]            ? 1
                                                                           : 2;
          core[qr] = takes ? own_core : core[qr];
        }
      }
      const int row = (qb << (2 * kBits)) | (qg << kBits);
      for (int qr = 0; qr < kLevels; ++qr) {
        table_[row + qr] = static_cast<uint8_t>(label[qr]);
        core_[row + qr] = static_cast<uint8_t>(core[qr]);
        opponent_[row + qr] = static_cast<uint8_t>(std::min(255.0, 255.0 * opponent[qr] + 0.5));
      }
    }
  }
  gains_ = gains_rgb;
  classes_hash_ = hash;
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
