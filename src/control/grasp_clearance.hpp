// Room for the fingers of a top-down grasp, seen in the camera's depth image.
//
// The Franka Hand's pads are 18 mm along the grasped brick's side, 10 mm thick and reach 9 mm
// below the TCP; a grasp opens them `opening` apart and lowers them to about 8 mm below the
// brick's top, i.e. a couple of millimetres above the table. Anything standing higher than
// that where a pad comes down (a neighbour in a cluster, a tool, a cylinder) is hit by the
// finger and the grasp misses or shoves the cluster. This looks before the arm goes.
#pragma once

#include <Eigen/Geometry>
#include <optional>

#include "brickkit/frame.hpp"

namespace brickkit {

struct FingerFootprint {
  double pad_length = 0.018;     // m, along the grasped side
  double pad_thickness = 0.010;  // m, in the closing direction
  double margin = 0.002;         // m, added around each pad (the pose's error)
};

// The height in B of the highest surface that the depth image shows under either pad of a
// grasp centred at `centre` (x, y in B) whose fingers close along the direction yaw + pi/2,
// opened `opening` apart. The table top is z = 0. nullopt when the frame has no depth or no
// part of a pad is in the image.
std::optional<double> HighestUnderPads(const Frame& frame, const Eigen::Vector2d& centre,
                                       double yaw, double opening,
                                       const FingerFootprint& pads = {});

// The height in B of the highest surface the depth image shows within `radius` of `centre`
// (x, y in B); nullopt as above. Bricks stand at most a few centimetres; much higher is the
// arm between the camera and the table.
std::optional<double> HighestWithin(const Frame& frame, const Eigen::Vector2d& centre,
                                    double radius);

// How far past `front` (x, y in B), along the unit vector `dir`, the depth image shows
// something higher than `above` standing in a corridor `half_width` to either side of the
// line, without a gap longer than `gap` (m): the far edge of what a push from `front` along
// `dir` would shove ahead of it (a brick touching the pushed one, and any touching that).
// 0 when nothing stands there; nullopt without depth. Looks at most `limit` ahead.
std::optional<double> ShovedAhead(const Frame& frame, const Eigen::Vector2d& front,
                                  const Eigen::Vector2d& dir, double half_width, double gap,
                                  double above, double limit = 0.15);

}  // namespace brickkit
