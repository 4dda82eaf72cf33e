// Pixel colour classification through a lookup table: the unit-RGB-vector tests of the colour
// classes are evaluated once per quantised colour (5 bits per channel), so classifying a pixel
// is one table read.
#pragma once

#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "brickkit/perception.hpp"

// x86-64 with GCC: a function so marked is compiled for AVX2 too, and that version is chosen
// at load time where the CPU has it (the colour table's build, the coarse labels' sums).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define BRICKKIT_AVX2_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define BRICKKIT_AVX2_CLONES
#endif

namespace brickkit::perception {

// Hue (deg, (-180, 180]), chroma (deg, angle between the unit RGB vector and the grey axis)
// and value (max channel) of an RGB triple.
struct HueChroma {
  double hue_deg = 0, chroma_deg = 0, value = 0;
};
HueChroma ToHueChroma(double r, double g, double b);

// Index of the class (1-based) the colour rgb (already white-balanced, white = 1) belongs to,
// or 0 for none. The nearest hue wins when several classes accept the colour.
int ClassifyRgb(const std::vector<ColourClass>& classes, double r, double g, double b);

// Gains (r, g, b) that map the table's colour to white: per-channel medians of the brighter
// half of a sparse sample of the crop (8-bit BGR), quantised to 1/32 so that LUTs are reused.
std::array<float, 3> WhiteBalanceGains(const cv::Mat& crop, std::vector<int>& scratch);

class ColourLut {
 public:
  static constexpr int kBits = 5;
  static constexpr int kLevels = 1 << kBits;

  // Makes the table for these classes and per-channel gains (r, g, b) current: one of the last
  // kTables built if it was built for the same ones, otherwise a new build in place of the
  // least recently used.
  void Build(const std::vector<ColourClass>& classes, const std::array<float, 3>& gains_rgb);
  // In a run the gains step between two or three neighbouring values as the arm comes into
  // and leaves the view (the median of the crop's brighter half moves by one 1/32 step):
  // 1 to 9 changes in 25-28 frames on lighting and regression seeds 24002-24004. Kept, those
  // tables cost no rebuild; a new light still does.
  static constexpr int kTables = 4;
  // Builds done so far (not tables reused).
  int builds() const { return builds_; }

  static int Index(uint8_t b, uint8_t g, uint8_t r) {
    return ((b >> (8 - kBits)) << (2 * kBits)) | ((g >> (8 - kBits)) << kBits) | (r >> (8 - kBits));
  }
  uint8_t operator()(uint8_t b, uint8_t g, uint8_t r) const {
    return tables_[current_].labels[Index(b, g, r)];
  }
  const uint8_t* data() const { return tables_[current_].labels.data(); }
  // Per quantised colour: the length of its (white-balanced) RGB vector's component across
  // the grey axis, 255 = 1. It is linear in the mixing fraction when a pixel mixes a colour
  // with white or grey, so the ratio to a brick's interior value is the pixel's coverage.
  const uint8_t* opponent() const { return tables_[current_].opponent.data(); }
  // Per quantised colour: 1 when it is in a class and at least its core_min_chroma_deg, 2 when
  // also at least kDeepChromaDeg (a brick's own colour, not a tinted grey).
  const uint8_t* core() const { return tables_[current_].core.data(); }
  // Rendered and real bricks read 30-55 deg of chroma, dim ones too; greys tinted by a
  // coloured light's balance 8-15 (a bin wall, lighting seed 15008).
  static constexpr double kDeepChromaDeg = 20.0;

 private:
  struct Table {
    std::vector<uint8_t> labels, opponent, core;
    std::array<float, 3> gains{-1, -1, -1};
    size_t classes_hash = 0;
    uint64_t last_used = 0;  // the Build call that last made it current; 0: never built
  };
  static void Fill(Table& t, const std::vector<ColourClass>& classes,
                   const std::array<float, 3>& gains_rgb);

  std::array<Table, kTables> tables_;
  int current_ = 0;
  uint64_t calls_ = 0;
  int builds_ = 0;
};

}  // namespace brickkit::perception
