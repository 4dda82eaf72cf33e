// The cell as the controller knows it: limits and behaviour from config/cell.yaml, and the
// layout (table, bin, placement fence) from the scene file, as calibrated on a real cell.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "brickkit/scene.hpp"

namespace brickkit {

struct CellConfig {
  // Safety: required in the file.
  double grasp_force = 20;          // N
  double max_tcp_speed = 1.7;       // m/s
  double cobot_tcp_speed = 0.25;    // m/s
  double clearance_z = 0.20;        // m, the hover plane
  double hazard_height = 0.07;      // m
  double hazard_min_area = 0.0025;  // m^2
  // Grasp.
  double grasp_speed = 0.1;                             // m/s
  double epsilon_inner = 0.005, epsilon_outer = 0.005;  // m
  int max_attempts = 3;
  // Behaviour.
  std::string strategy = "leftmost";  // or "nearest"
  double wait_s = 8;
  int bin_capacity = 24;
  double min_score = 0.3;
  // New sessions tried after a lost link (ConnectionLost), kReconnectPause apart; 0: stop.
  int reconnect_attempts = 0;
  static constexpr double kReconnectPause = 2.0;  // s

  // Layout (from the scene): where bricks may be picked, and the bin.
  Eigen::Vector2d fence_min{0.25, -0.3}, fence_max{0.7, 0.35};  // m, in B
  Eigen::Vector2d bin_centre{0.45, -0.36};                      // m, in B
  Eigen::Vector2d bin_inner_half{0.074, 0.074};                 // m
  double bin_floor_z = 0.006;                                   // m
  double bin_top_z = 0.06;                                      // m, the walls' top edge
  // Nearer the base's axis than this (m, horizontally), a top-down pick at table height is past
  // the Panda's joint limits (joint 4 folds to its limit). PlanPicks over 7 yaws at y = -0.2 ..
  // 0.3: 0.27 m fails, 0.29 m passes everywhere. Pushed and set-aside bricks stay out of it.
  double reach_min = 0.30;
  // Where the arm rests between kits: out of the overhead camera's view, so that the table
  // and the bin are seen whole (the scene's robot.q; the Panda's usual home otherwise).
  std::vector<double> home_q;
  // The brick sizes the cell holds (cell.yaml's behaviour.stock, or in simulation the scene's;
  // empty: any of the family). Two 1x4 bricks side by side look exactly like a 2x4 from above;
  // only a cell that stocks both must tell them apart before it picks.
  std::vector<std::string> stock;
};

// Reads the limits and behaviour; throws InputError naming the file, line and field. A
// missing safety field is an error, never a default.
CellConfig LoadCellConfig(const std::string& path);

// The layout of the scene's cell: fence = the placement region grown by 3 cm, clipped to the
// table; the bin's inner floor.
void ApplyLayout(const SceneSpec& scene, CellConfig* cell);

}  // namespace brickkit
