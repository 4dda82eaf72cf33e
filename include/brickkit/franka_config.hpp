// The hardware backend's configuration file (config/franka.yaml): the robot's address, the
// collision thresholds handed to setCollisionBehavior, gripper defaults, motion timeouts and
// the camera. Loading validates every field; errors name the file, line and field.
#pragma once

#include <array>
#include <string>

namespace brickkit {

// Thresholds of franka::Robot::setCollisionBehavior (the same for the acceleration and the
// nominal phase). Above a lower threshold the robot reports contact; above an upper threshold
// it stops with a collision reflex.
struct CollisionThresholds {
  std::array<double, 7> lower_torque{};  // joint torque, Nm, J1..J7
  std::array<double, 7> upper_torque{};  // joint torque, Nm, J1..J7
  std::array<double, 6> lower_force{};   // Cartesian wrench at the stiffness frame K: N (x, y,
                                         // z), Nm (about x, y, z)
  std::array<double, 6> upper_force{};   // as lower_force
};

struct FrankaConfig {
  std::string source;            // the file it was read from (for messages)
  std::string robot_ip;          // FCI address or hostname of the robot (and of its hand)
  bool realtime_enforce = true;  // franka::RealtimeConfig::kEnforce, else kIgnore
  CollisionThresholds collision;

  double grasp_force = 20;       // default grasp force, N
  double max_grasp_force = 70;   // largest force a command may ask for, N
  double gripper_speed = 0.1;    // default finger speed, m/s
  double epsilon_inner = 0.005;  // default grasp tolerance below the width, m
  double epsilon_outer = 0.005;  // default grasp tolerance above the width, m

  double timeout_margin_s = 1.0;   // a motion fails if not done by duration + margin, s
  double start_tolerance = 0.005;  // largest |q_d - first sample| accepted, rad (any joint)
  bool limit_rate = false;         // libfranka's own rate limiter (the streamer limits already)
  double cutoff_frequency = 1000;  // libfranka's command low-pass, Hz (1000: off)
  bool automatic_error_recovery = true;  // the recovery policy may run (never after collisions)

  std::string camera_source;  // device index, stream URL, video file or image folder
  std::string camera_file;    // CAMERA.yaml (intrinsics and X_BC); relative to this file
};

// Reads and validates; throws InputError "file:line: field 'x.y': problem".
FrankaConfig LoadFrankaConfig(const std::string& path);

}  // namespace brickkit
