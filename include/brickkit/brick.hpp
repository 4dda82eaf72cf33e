// A brick as perception reports it: colour, pose in the image and, with a calibrated camera,
// in the robot base frame B.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

namespace brickkit {

// Brick::note of a part that something taller (an arm, a hand) borders on a side past which
// a longer brick could go on: perhaps the visible end of a brick whose centre is elsewhere.
// Such a brick is not graspable, and the controller does not push it either.
inline constexpr char kNoteMayContinueHidden[] =
    "partly under something taller, may continue there: not graspable";

struct Brick {
  std::string colour;  // colour class name from the perception config ("red", "blue", ...)

  // Image measurements (pixels of the full input image).
  double u = 0, v = 0;                 // centre of the top face, pixels
  double length_px = 0, width_px = 0;  // sides of the fitted rectangle, length_px >= width_px
  double angle_deg = 0;                // direction of the long side in the image, [0, 180)
  std::array<Eigen::Vector2d, 4> corners_px{};  // fitted rectangle, pixels

  double score = 0;  // confidence in [0, 1]
  // Mean squared error of the outline fit's predicted pixel coverage along the blob's edge
  // (0: every edge pixel as the fitted rectangle predicts); -1 when no outline was fitted.
  double outline_error = -1;
  bool graspable = true;  // false for connected shapes with no graspable sub-rectangle
  std::string note;       // how it was found ("split", "l-shape", ...); empty for plain bricks

  // World measurements, valid when has_pose (a camera model was given).
  bool has_pose = false;
  Eigen::Vector3d centre_B = Eigen::Vector3d::Zero();  // centre of the top face in B, m
  double yaw = 0;                                      // long axis about B's z, rad, in [0, pi)
  double length = 0, width = 0;                        // top face sides, m, length >= width
  std::string size;  // matched family member ("2x4"), empty if none matched
};

}  // namespace brickkit
