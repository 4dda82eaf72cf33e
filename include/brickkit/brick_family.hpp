// The LEGO brick family the cell knows: standard geometry, 8 mm stud pitch.
#pragma once

#include <string>
#include <vector>

namespace brickkit {

struct BrickSize {
  std::string name;   // "2x4": studs across x studs along
  int studs_w = 0;    // studs across the short side
  int studs_l = 0;    // studs along the long side (studs_l >= studs_w)
  double length = 0;  // m, (8 studs_l - 0.2) mm
  double width = 0;   // m, (8 studs_w - 0.2) mm
  double height = 0;  // m, body without studs (9.6 mm)
  double mass = 0;    // kg, scaled from 2.3 g for a 2x4 by stud count
};

constexpr double kStudPitch = 0.008;     // m
constexpr double kBrickHeight = 0.0096;  // m, without studs
constexpr double kStudHeight = 0.0017;   // m
constexpr double kStudRadius = 0.0024;   // m

// 1x2, 2x2, 1x4, 2x3, 2x4, 2x6.
const std::vector<BrickSize>& BrickFamily();

// The family member of that name; throws InputError listing the known names otherwise.
const BrickSize& BrickSizeByName(const std::string& name);

}  // namespace brickkit
