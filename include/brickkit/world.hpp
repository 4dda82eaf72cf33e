// One concrete world drawn from a scene file and a seed: where every brick, distractor,
// light and the camera are. GenerateWorld is a pure function of (spec, seed); WorldToMjcf
// turns the result into the MJCF that the simulator compiles.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "brickkit/brick_family.hpp"
#include "brickkit/scene.hpp"

namespace brickkit {

struct PlacedBrick {
  int id = 0;
  std::string colour;
  BrickSize size;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // centre at spawn, in B, m
  double yaw = 0;                                      // about z, rad
  double drop_time_s = -1;  // >= 0: staged off the table until a person drops it then
  Eigen::Vector2d drop_xy = Eigen::Vector2d::Zero();
  int cluster = -1;  // index of the cluster of touching bricks it belongs to, or -1
  bool staged() const { return drop_time_s >= 0; }
};

// A rigid part of a distractor, in the distractor's frame.
struct Part {
  enum class Shape { kBox, kCylinder } shape = Shape::kBox;
  Eigen::Vector3d half = Eigen::Vector3d::Zero();  // box half sizes; cylinder (r, r, half h)
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  double yaw = 0;
};

struct PlacedDistractor {
  int id = 0;
  std::string kind;  // "brick", "cylinder", "tool", "L", "T"
  std::string colour;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // body origin in B (base at z = 0)
  double yaw = 0;
  std::vector<Part> parts;
  double mass = 0;
};

struct PlacedLight {
  Eigen::Vector3d direction = -Eigen::Vector3d::UnitZ();  // unit, in B
  Eigen::Vector3d diffuse = Eigen::Vector3d::Constant(0.6);
  bool cast_shadow = true;
};

struct Forearm {  // a person's forearm over the table: a capsule from elbow to wrist
  Eigen::Vector3d elbow, wrist;
  double radius = 0.035;
  double leave_time_s = 1e9;  // the person pulls the arm back out of the cell then
};

struct World {
  SceneSpec scene;
  uint64_t seed = 0;
  std::vector<PlacedBrick> bricks;  // the kit bricks (red, blue, ...) including staged ones
  std::vector<PlacedDistractor> distractors;
  std::vector<PlacedLight> lights;
  double ambient = 0.25;
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();  // true camera pose (optical)
  double noise_sigma = 0;                                  // image noise, 8-bit levels
  std::optional<Forearm> forearm;
};

// Draws a world. Throws InputError naming the scene file when the counts cannot be placed
// (too many bricks for the region at the required spacing).
World GenerateWorld(const SceneSpec& spec, uint64_t seed);

// The file name under which the simulator gives MuJoCo the calibration board's image.
inline constexpr const char* kBoardTextureFile = "charuco_board.png";

// The MJCF of a world. The arm is `<include file="panda.xml"/>`: the simulator provides that
// file through MuJoCo's virtual file system.
std::string WorldToMjcf(const World& world);

// sRGB tint of a black body at that temperature, brightest channel 1.
Eigen::Vector3d ColourOfTemperature(double kelvin);

}  // namespace brickkit
