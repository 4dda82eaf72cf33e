// A fake backend that mirrors commands into state at once, as ros2_control's mock hardware
// does: for fast controller tests that need no physics. The arm jumps along the commanded
// samples (after the same limit check as the real ones), the gripper closes onto an object of a
// configured width or onto nothing, and the camera replays given frames.
#pragma once

#include <deque>
#include <optional>

#include "brickkit/arm.hpp"
#include "brickkit/camera.hpp"
#include "brickkit/gripper.hpp"
#include "brickkit/kinematics.hpp"
#include "brickkit/limit_checker.hpp"

namespace brickkit {

class FakeArm : public Arm {
 public:
  FakeArm(const Chain& chain, const JointVector& q0);
  ArmState state() override { return state_; }
  ExecutionResult Execute(const JointTrajectory& trajectory,
                          const ExecutionMonitor& monitor = nullptr) override;
  void Stop() override { state_.dq.setZero(); }

 private:
  LimitChecker checker_;
  ArmState state_;
};

class FakeGripper : public Gripper {
 public:
  // The next grasp closes onto an object of this width (m), or onto nothing.
  void set_object_width(std::optional<double> width) { object_ = width; }
  bool Move(double width, double speed) override;
  bool Grasp(double width, double speed, double force, double epsilon_inner = 0.005,
             double epsilon_outer = 0.005) override;
  GripperState state() override;
  void Stop() override { window_.reset(); }

 private:
  double width_ = 0.08, time_ = 0;
  std::optional<double> object_;
  std::optional<std::pair<double, double>> window_;
};

class FakeCamera : public Camera {
 public:
  explicit FakeCamera(CameraModel model) : model_(std::move(model)) {}
  // Frames to hand out in order; the last one repeats. Without any, Capture throws.
  void Push(const cv::Mat& bgr) { frames_.push_back(bgr); }
  Frame Capture() override;
  const CameraModel& model() const override { return model_; }

 private:
  CameraModel model_;
  std::deque<cv::Mat> frames_;
  double time_ = 0;
};

}  // namespace brickkit
