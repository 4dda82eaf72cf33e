// Ground truth of a simulated cell (sim only): where each brick really is and whether the
// overhead camera really sees it. Read by tests, reports and campaigns, never by the
// controller.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "brickkit/sim_world.hpp"

namespace brickkit {

struct BrickTruth {
  int id = 0;
  std::string colour;
  std::string size;
  Eigen::Vector3d dims = Eigen::Vector3d::Zero();    // length, width, height, m
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // in B, m
  double yaw = 0;                                    // rad in [0, pi)
  double u = 0, v = 0;                               // the top face's centre in the image, pixels
  double visible_fraction = 0;  // share of 3x3 points on the top face the camera sees
  bool visible = false;         // visible_fraction >= kVisibleFraction
  bool in_bin = false;          // inside the bin's walls
};

// A brick counts as visible when at least this share of its top face is seen.
constexpr double kVisibleFraction = 2.0 / 3.0;

// Every brick on the table or in the bin (bricks still waiting to be dropped are left out).
// Visibility is ray-cast from the camera to points on each top face: occlusion by the arm, a
// forearm, other objects or the image border all count.
std::vector<BrickTruth> BrickTruths(const SimWorld& sim);

// The truth file of DESIGN.md: {"camera": {...}, "bricks": [...], "distractors": [...]}.
nlohmann::json TruthJson(const SimWorld& sim);

// Bricks of each colour lying inside the bin.
std::map<std::string, int> BinContents(const SimWorld& sim);

}  // namespace brickkit
