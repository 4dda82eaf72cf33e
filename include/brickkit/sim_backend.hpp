// The simulation backend: one MuJoCo cell behind the Arm, Gripper and Camera seams, plus the
// sim-only TruthSource. Time passes only when the controller acts (moves, grasps); the camera
// renders only at capture.
#pragma once

#include <functional>
#include <memory>

#include "brickkit/arm.hpp"
#include "brickkit/camera.hpp"
#include "brickkit/gripper.hpp"
#include "brickkit/kinematics.hpp"
#include "brickkit/offscreen_renderer.hpp"
#include "brickkit/sim_world.hpp"
#include "brickkit/truth_source.hpp"

namespace brickkit {

class SimCell {
 public:
  // Compiles and settles the world. `chain` (from the URDF) measures TCP tracking error.
  SimCell(World world, Chain chain);
  ~SimCell();
  SimCell(const SimCell&) = delete;
  SimCell& operator=(const SimCell&) = delete;

  Arm& arm();
  Gripper& gripper();
  Camera& camera();
  TruthSource& truth();

  SimWorld& world() { return world_; }
  const Chain& chain() const { return chain_; }

  // Lets `seconds` of sim time pass with the arm holding its last command.
  void Wait(double seconds);
  // One physics step with the arm servoing to (q, dq, ddq): a computed-torque feedforward
  // (the real Panda compensates gravity itself) plus the position servos of the model.
  void StepTowards(const JointVector& q, const JointVector& dq, const JointVector& ddq);
  JointVector MeasuredQ() const;
  JointVector MeasuredDq() const;
  double GripperWidth() const;  // sum of the finger joints, m
  double GripperSpeed() const;  // m/s
  // The TCP site in B.
  Eigen::Vector3d TcpPosition() const;
  // Friction of both finger pads (sliding coefficient); faults lower it to make a brick slip.
  void SetPadFriction(double mu);
  double pad_friction() const;
  // The id of the brick touched by both finger pads, or -1.
  int HeldBrick() const;

  // Called after every physics step (video recording).
  void set_step_observer(std::function<void()> observer) { observer_ = std::move(observer); }
  const std::function<void()>& step_observer() const { return observer_; }

  // Frames captured so far (seeds the image noise of each frame).
  uint64_t frames_captured() const { return frames_; }

 private:
  friend class SimArm;
  friend class SimGripper;
  friend class SimCamera;
  SimWorld world_;
  Chain chain_;
  std::unique_ptr<OffscreenRenderer> renderer_;
  std::unique_ptr<Arm> arm_;
  std::unique_ptr<Gripper> gripper_;
  std::unique_ptr<Camera> camera_;
  std::unique_ptr<TruthSource> truth_;
  JointVector hold_q_ = JointVector::Zero();
  std::array<int, 7> arm_dof_{};
  std::array<int, 2> pad_geoms_{-1, -1};
  int tcp_site_ = -1;
  uint64_t frames_ = 0;
  double last_capture_s_ = 0;  // sim time of the last frame
  std::function<void()> observer_;
};

}  // namespace brickkit
