// The simulated cell: a World compiled into a MuJoCo model (through the virtual file system),
// with the arm held in a posture, bricks settled on the table and scheduled drops applied as
// time goes on. Sim-only: the controller never reads this; tests, reports and campaigns do.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "brickkit/camera_model.hpp"
#include "brickkit/world.hpp"

namespace brickkit {

// Compiles an MJCF text through MuJoCo's VFS, with `files` (name -> contents) beside it.
// Throws BackendError with MuJoCo's message (naming `name`) on failure; `warnings`, if given,
// receives every MuJoCo warning raised while compiling.
struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
using ModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;
ModelPtr CompileMjcf(const std::string& name, const std::string& xml,
                     const std::vector<std::pair<std::string, std::string>>& files,
                     std::vector<std::string>* warnings = nullptr);

// Reads a text file; throws InputError naming it.
std::string ReadTextFile(const std::string& path);

class SimWorld {
 public:
  struct BrickState {
    Eigen::Isometry3d pose;    // body frame (centre of the brick body) in B
    Eigen::Vector3d velocity;  // linear, m/s
    Eigen::Vector3d angular;   // rad/s
  };

  // Compiles the world and puts the arm in the scene's posture (not yet settled).
  explicit SimWorld(World world);
  ~SimWorld();
  SimWorld(const SimWorld&) = delete;
  SimWorld& operator=(const SimWorld&) = delete;

  // Steps scene.settle_s with the arm holding its posture, then restarts the clock at 0.
  void Settle();
  // Steps n times, applying the drops whose time has come.
  void Step(int n = 1);

  const World& world() const { return world_; }
  const mjModel* model() const { return model_.get(); }
  mjModel* mutable_model() { return model_.get(); }  // for run-time edits (force ranges)
  mjData* data() { return data_; }
  const mjData* data() const { return data_; }
  double time() const { return data_->time; }

  BrickState brick(int id) const;  // by PlacedBrick::id
  int brick_body(int id) const { return brick_body_[id]; }
  int distractor_body(int id) const { return distractor_body_[id]; }
  bool dropped(int id) const;  // false only for a staged brick still waiting on the shelf
  // Puts a brick at rest at `position` (centre, in B) with `yaw`, and rolled by `roll` about
  // its long axis (pi/2: on its side) (sim-only: faults, tests).
  void MoveBrick(int id, const Eigen::Vector3d& position, double yaw, double roll = 0);

  // Moves the calibration board's face to X_BF (scene.calibration); throws BackendError when
  // the scene has no board.
  void SetBoardPose(const Eigen::Isometry3d& X_BF);

  // Puts the arm at joints q at once, at rest (rendering only: no physics step), and returns
  // the TCP site in B as the model has it.
  Eigen::Isometry3d PlaceArm(const std::array<double, 7>& q);

  int camera_id() const { return camera_id_; }
  CameraModel camera() const;  // intrinsics and X_BC of the overhead camera (the true pose)

  // Arm joint position targets (the servos' ctrl), rad; gripper opening target, m.
  void SetArmTarget(const std::array<double, 7>& q);
  void SetGripperTarget(double width);

  // Name of the MJCF this world compiled from, and its text (for debugging and tests).
  const std::string& mjcf() const { return mjcf_; }
  const std::vector<std::string>& compile_warnings() const { return warnings_; }

 private:
  void ApplyDueDrops();

  World world_;
  std::string mjcf_;
  std::vector<std::string> warnings_;
  ModelPtr model_;
  mjData* data_ = nullptr;
  std::vector<int> brick_body_, brick_qpos_, brick_dof_, distractor_body_;
  std::vector<bool> dropped_;
  bool forearm_gone_ = false;
  std::array<int, 7> arm_qpos_{}, arm_actuator_{};
  int gripper_actuator_ = -1, finger_qpos_[2] = {-1, -1};
  int camera_id_ = -1;
  int board_mocap_ = -1;
};

}  // namespace brickkit
