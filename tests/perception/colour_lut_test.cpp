// The colour table against the per-colour classification it tabulates: every cell of the
// table, for the default classes, a class with a dark threshold and a core, and a set of
// white-balance gains, holds what ClassifyRgb and ToHueChroma say of the cell's centre, and
// its opponent value.
#include "perception/colour_lut.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace brickkit::perception {
namespace {

TEST(ColourLut, EveryCellIsTheClassificationOfItsCentre) {
  std::vector<ColourClass> classes = DefaultPerceptionConfig().colours;
  ColourClass green;
  green.name = "green";
  green.rgb = {0.1, 0.8, 0.2};
  green.hue_tolerance_deg = 25;
  green.min_chroma_deg = 8;
  green.dark_value = 0.6;
  green.dark_min_chroma_deg = 20;
  green.core_min_chroma_deg = 18;
  classes.push_back(green);
  const std::vector<std::array<float, 3>> gains = {
      {1, 1, 1}, {1.25f, 1.0f, 1.5f}, {2.0f, 1.03125f, 1.0f}, {1.0f, 3.5f, 1.21875f}};
  const double step = 256.0 / ColourLut::kLevels;
  for (const auto& g : gains) {
    ColourLut lut;
    lut.Build(classes, g);
    int wrong_label = 0, wrong_core = 0, wrong_opponent = 0, labelled = 0, deep = 0;
    for (int qb = 0; qb < ColourLut::kLevels; ++qb) {
      for (int qg = 0; qg < ColourLut::kLevels; ++qg) {
        for (int qr = 0; qr < ColourLut::kLevels; ++qr) {
          const double r = std::min(1.0, (qr + 0.5) * step / 255.0 * g[0]);
          const double gg = std::min(1.0, (qg + 0.5) * step / 255.0 * g[1]);
          const double b = std::min(1.0, (qb + 0.5) * step / 255.0 * g[2]);
          const int index =
              ColourLut::Index(uint8_t(qb * step), uint8_t(qg * step), uint8_t(qr * step));
          const int want = ClassifyRgb(classes, r, gg, b);
          const double chroma = ToHueChroma(r, gg, b).chroma_deg;
          const bool core = want > 0 && chroma >= classes[want - 1].core_min_chroma_deg;
          const int core_level = core ? (chroma >= ColourLut::kDeepChromaDeg ? 2 : 1) : 0;
          // The opponent value: the length across the grey axis, 255 = 1, rounded (a tie
          // may go either way: the build is in float).
          const double x = r - 0.5 * (gg + b), y = std::sqrt(3.0) / 2.0 * (gg - b);
          const double opponent = std::min(255.0, 255.0 * std::hypot(x, y));
          wrong_opponent += std::abs(lut.opponent()[index] - opponent) > 0.5 + 1e-3;
          wrong_label += lut.data()[index] != want;
          wrong_core += lut.core()[index] != core_level;
          deep += core_level == 2;
          labelled += want > 0;
        }
      }
    }
    EXPECT_EQ(wrong_label, 0) << "gains " << g[0] << " " << g[1] << " " << g[2];
    EXPECT_EQ(wrong_core, 0) << "gains " << g[0] << " " << g[1] << " " << g[2];
    EXPECT_EQ(wrong_opponent, 0) << "gains " << g[0] << " " << g[1] << " " << g[2];
    EXPECT_GT(labelled, 500);  // the classes do take colours
    EXPECT_GT(deep, 100);
    EXPECT_LT(deep, labelled);
  }
}

// The tables of the last few lights are kept: going back to one is no build and gives the table
// a fresh build gives; a light beyond the kept ones is built again.
TEST(ColourLut, KeepsTheTablesOfRecentLights) {
  const std::vector<ColourClass> classes = DefaultPerceptionConfig().colours;
  const size_t cells = size_t{1} << (3 * ColourLut::kBits);
  auto gains = [](int k) { return std::array<float, 3>{1.0f + k / 32.0f, 1.25f, 1.5f}; };
  auto contents = [cells](const ColourLut& lut) {
    std::vector<uint8_t> all(3 * cells);
    std::copy_n(lut.data(), cells, all.begin());
    std::copy_n(lut.core(), cells, all.begin() + cells);
    std::copy_n(lut.opponent(), cells, all.begin() + 2 * cells);
    return all;
  };
  ColourLut lut;
  lut.Build(classes, gains(0));
  const std::vector<uint8_t> first = contents(lut);
  for (int k = 1; k < ColourLut::kTables; ++k) lut.Build(classes, gains(k));
  EXPECT_NE(contents(lut), first);  // another light gives another table
  lut.Build(classes, gains(0));
  EXPECT_EQ(lut.builds(), ColourLut::kTables);
  EXPECT_EQ(contents(lut), first);
  // gains(1) is now the least recently used: one more light replaces it.
  lut.Build(classes, gains(ColourLut::kTables));
  lut.Build(classes, gains(0));
  EXPECT_EQ(lut.builds(), ColourLut::kTables + 1);
  lut.Build(classes, gains(1));
  EXPECT_EQ(lut.builds(), ColourLut::kTables + 2);
  ColourLut fresh;
  fresh.Build(classes, gains(1));
  EXPECT_EQ(contents(lut), contents(fresh));
  // Other classes under the same light are another table.
  std::vector<ColourClass> narrower = classes;
  narrower[0].hue_tolerance_deg -= 5;
  lut.Build(narrower, gains(1));
  EXPECT_EQ(lut.builds(), ColourLut::kTables + 3);
  EXPECT_NE(contents(lut), contents(fresh));
}

}  // namespace
}  // namespace brickkit::perception
