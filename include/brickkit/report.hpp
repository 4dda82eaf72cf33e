// The run report of DESIGN.md: what was asked, what the bin holds, how each pick went.
#pragma once

#include <array>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "brickkit/order.hpp"

namespace brickkit {

struct PickRecord {
  std::string colour;
  int attempts = 0;
  std::string outcome;               // "placed", "missed", "dropped", "slipped", "gave_up",
                                     // "put_back" (it came up with more than one brick)
  std::string size;                  // the brick family member perception matched ("2x4"), or empty
  std::array<double, 3> target_B{};  // m, the grasp point in the base frame
  // perceive and plan: computing time (wall, s); the motion phases: backend clock (s).
  std::map<std::string, double> phases_s;
  // s on the backend's clock, from the pick's first image to the end of its release (or of the
  // attempt): in simulation, computing takes no sim time; on the arm, it is all real time.
  double cycle_s = 0;
};

struct Report {
  Order order;
  bool fulfilled = false;
  Order delivered;                 // what the bin holds, as the controller saw it
  std::optional<Order> bin_truth;  // what the bin holds, from the simulator (sim only)
  std::vector<PickRecord> picks;
  double sim_time_s = 0, wall_time_s = 0, mean_cycle_s = 0;
  int limit_violations = 0;
  int protective_stops = 0;
  int pushes = 0;      // touching bricks pushed apart so that perception can tell them apart
  int set_aside = 0;   // bricks taken off a pile with a needed brick in it, put down on free table
  int reconnects = 0;  // lost links to the robot, reconnected and resumed
  std::vector<std::string> errors;
  std::vector<std::string> warnings;  // sensor anomalies noticed on the control side (camera)
  Order shortfall;                    // bricks still missing when the run ended
  std::string stop_reason;
  nlohmann::json meta;  // scene, seed, backend, speed, strategy
};

nlohmann::json ToJson(const Report& report);

}  // namespace brickkit
