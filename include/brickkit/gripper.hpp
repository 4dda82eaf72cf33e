// The gripper seam, with libfranka's semantics (franka::Gripper) in every backend.
#pragma once

namespace brickkit {

struct GripperState {
  double width = 0;         // current opening, m
  double max_width = 0.08;  // m
  bool is_grasped = false;  // true after a successful grasp while the object is still held
  double time_s = 0;
};

class Gripper {
 public:
  virtual ~Gripper() = default;
  // Moves the fingers to `width` (m) at `speed` (m/s). True when the width was reached.
  virtual bool Move(double width, double speed) = 0;
  // Closes at `speed` with at most `force` (N) until the fingers stop. True only if they stop
  // with width - epsilon_inner <= opening <= width + epsilon_outer; a grasp on nothing is false.
  virtual bool Grasp(double width, double speed, double force, double epsilon_inner = 0.005,
                     double epsilon_outer = 0.005) = 0;
  virtual GripperState state() = 0;
  // Stops the fingers where they are (and releases the grasp force).
  virtual void Stop() = 0;
  // After a ConnectionLost: opens the link to the hand again. True if it answers; the fingers
  // keep what they held. A backend that cannot reconnect returns false.
  virtual bool Reconnect() { return false; }
};

}  // namespace brickkit
