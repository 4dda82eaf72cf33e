// A scene file (YAML): the cell (table, robot, bin, camera, lights, shadow casters) and the
// rules that generate bricks and distractors, with randomisation ranges. A SceneSpec is a
// const description; GenerateWorld (world.hpp) turns it and a seed into one concrete world.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

namespace brickkit {

using Range = std::array<double, 2>;  // [lo, hi], drawn uniformly

struct TableSpec {
  Eigen::Vector2d centre{0.45, 0.0};  // table top centre in B (x, y), m; the top is at z = 0
  Eigen::Vector2d size{1.1, 1.3};     // m
  double thickness = 0.04;            // m
  std::string colour = "white";
};

struct RobotSpec {
  std::string model = "models/panda/panda.xml";  // relative to the project root
  std::vector<double> q;  // initial arm joints (7), rad; the posture images are taken in
};

struct BinSpec {
  Eigen::Vector2d centre{0.45, -0.34};     // in B, m
  Eigen::Vector3d size{0.16, 0.16, 0.06};  // outer length (x), width (y), height, m
  double wall = 0.006;                     // wall and floor thickness, m
  std::string colour = "light_grey";
};

struct CameraSpec {
  Eigen::Vector3d position{0.45, 0.0, 0.95};  // in B, m
  Eigen::Vector3d look_at{0.45, 0.0, 0.0};    // in B, m
  double fovy_deg = 42;
  int width = 640, height = 480;
  double jitter_position = 0;   // each axis uniform in [-j, j], m
  double jitter_angle_deg = 0;  // each rotation axis uniform in [-j, j], deg
  Range noise_sigma{0, 0};      // Gaussian image noise, 8-bit levels
  // Samples per pixel side: the image is rendered this many times larger and each pixel is
  // the mean of its block, as a sensor's pixel integrates the light over its area (1: one
  // sample at the pixel's centre). 1..8.
  int supersample = 1;
};

struct LightSpec {
  Range count{1, 1};
  Range intensity{0.6, 0.6};    // total diffuse level, shared equally by the lights
  Range elevation_deg{70, 70};  // angle of the light direction above the table plane
  Range azimuth_deg{0, 360};
  Range temperature_k{5500, 5500};  // colour temperature
  Range ambient{0.25, 0.25};
  bool shadows = true;
};

struct ShadowSpec {
  bool pole = true;                 // the camera's vertical support pole and boom
  double forearm_probability = 0;   // a person's forearm reaching over the table
  Range forearm_leave_s{1.0, 4.0};  // when it is pulled back out (sim time after settling)
};

struct BrickGroup {
  std::string colour;
  Range count{0, 0};
  std::vector<std::string> sizes;  // drawn uniformly; names of the brick family
  int line = 0;                    // where it was given, for messages
};

struct ClusterSpec {
  Range count{0, 0};  // clusters of touching bricks
  Range size{2, 3};   // bricks per cluster
  bool same_colour = true;
};

struct DistractorSpec {
  std::vector<std::string> brick_colours;  // bricks of other colours
  Range bricks{0, 0};
  Range cylinders{0, 0};
  Range tools{0, 0};
  Range shapes{0, 0};  // connected bricks forming L or T
  std::vector<std::string> shape_colours{"red", "blue"};
};

struct BrickEvent {  // a person drops a brick onto the table at a given time
  double time_s = 0;
  std::string colour;
  std::string size = "2x4";
  Eigen::Vector2d xy{0.5, 0};
  double yaw_deg = 0;
  int line = 0;
};

// A ChArUco board for `brickkit calibrate` (scenes/calibration.yaml): one pose per view, the
// board's printed face centred at each (x along its columns, z out of the face), in B.
struct CalibrationSpec {
  std::string board;                     // board file (see charuco_board.hpp); empty: none
  std::vector<Eigen::Isometry3d> poses;  // X_BF of the face in each view
  double thickness = 0.004;              // of the board, m
  // Views with the board held by the gripper: the face's pose in the TCP frame (a bracket of
  // known shape) and where the face is wanted in each view (the arm is put there by IK).
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Isometry3d> held_poses;
  int line = 0;
};

struct SceneSpec {
  std::string file;  // where it was read from
  std::string name;
  std::string family;  // campaign family
  double timestep = 0.002;
  double settle_s = 0.4;
  TableSpec table;
  RobotSpec robot;
  BinSpec bin;
  CameraSpec camera;
  LightSpec lights;
  ShadowSpec shadows;
  Range region_x{0.3, 0.65}, region_y{-0.2, 0.3};  // where bricks are placed, in B
  double min_gap = 0.03;                           // m between the bounding circles of placed units
  std::vector<BrickGroup> bricks;
  int bricks_line = 0;  // where the bricks were given, for messages
  ClusterSpec clusters;
  DistractorSpec distractors;
  std::vector<BrickEvent> events;
  CalibrationSpec calibration;
};

// Reads and validates a scene file. Throws InputError "file:line: ..." on a syntax error, an
// unknown field, a bad value, a region or event outside the table, or impossible counts.
SceneSpec LoadSceneSpec(const std::string& path);

// The brick sizes the scene may put on the table (its groups' and its events'), each once, in
// the order first named: the cell's stock in simulation.
std::vector<std::string> SceneBrickSizes(const SceneSpec& scene);

}  // namespace brickkit
