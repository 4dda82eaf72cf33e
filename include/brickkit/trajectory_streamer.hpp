// Turns a 1 kHz JointTrajectory into the per-cycle commands of a joint-position motion
// generator, with libfranka's callback contract: each call gets the `period` elapsed since the
// previous one (0 on the first call, 1 ms normally, k ms when k - 1 cycles were lost). The
// streamer stays on the trajectory's timeline (the target is the trajectory at the accumulated
// time, not at the call count). When the target cannot be commanded without breaking a joint
// velocity, acceleration or jerk limit (after lost cycles), it tracks the target with a
// jerk-limited filter, as the robot's rate limiter would, and returns to commanding the
// trajectory's samples exactly once that is within the limits again. It ends with
// motion_finished at rest (zero velocity and acceleration) at the last sample, or wherever a
// requested stop brought the arm to rest. No libfranka here.
#pragma once

#include <array>
#include <cstddef>

#include "brickkit/kinematics.hpp"
#include "brickkit/trajectory.hpp"

namespace brickkit {

// One command of a joint-position motion generator (franka::JointPositions).
struct JointCommand {
  JointVector q = JointVector::Zero();  // commanded joint positions, rad
  bool motion_finished = false;         // the last command of the motion
};

struct StreamerOptions {
  // Fraction of every velocity, acceleration and jerk limit the catch-up filter may use (the
  // rest is margin for the filter's discretisation).
  double tracker_margin = 0.9;
  double position_gain = 25;   // catch-up filter: position error -> velocity, 1/s
  double velocity_gain = 150;  // catch-up filter: velocity error -> acceleration, 1/s
};

class TrajectoryStreamer {
 public:
  // `trajectory`: at kControlPeriod, at least one sample. `start`: the robot's commanded joints
  // when the motion starts (q_d, rad); the filter absorbs a small offset to the first sample.
  TrajectoryStreamer(const JointTrajectory& trajectory,
                     const std::array<JointLimits, kChainDof>& limits, const JointVector& start,
                     const StreamerOptions& options = {});

  // One callback; `period_s` (s) is libfranka's period. After motion_finished was returned,
  // further calls repeat the final command.
  JointCommand Step(double period_s);

  // Brings the arm to rest as fast as the limits allow, off the trajectory; the motion then
  // finishes wherever it stopped.
  void RequestStop() { stopping_ = true; }

  double elapsed_s() const { return elapsed_s_; }  // time on the trajectory's timeline, s
  double duration_s() const { return trajectory_.duration(); }
  bool stopping() const { return stopping_; }
  bool finished() const { return finished_; }
  bool on_trajectory() const { return on_trajectory_; }        // last command was a sample itself
  std::size_t commands() const { return commands_; }           // commands returned so far
  std::size_t filtered_commands() const { return filtered_; }  // of them, by the filter
  // Largest |command - trajectory at the same time| over the motion, rad (any joint).
  double max_lag() const { return max_lag_; }

  // The trajectory's position at time t (s), linear between samples, held after the end.
  JointVector Sample(double t) const;

 private:
  bool CanFollow(double t) const;
  JointVector Filter(const JointVector& target, const JointVector& target_v,
                     const JointVector& target_a) const;
  JointCommand Emit(const JointVector& q);

  const JointTrajectory& trajectory_;
  std::array<JointLimits, kChainDof> limits_;
  StreamerOptions options_;
  // The previous command and its backward differences (as the robot computes them, 1 ms apart).
  JointVector q_, v_ = JointVector::Zero(), a_ = JointVector::Zero();  // rad, rad/s, rad/s^2
  double elapsed_s_ = 0;
  bool started_ = false, stopping_ = false, finished_ = false, on_trajectory_ = false;
  std::size_t commands_ = 0, filtered_ = 0;
  double max_lag_ = 0;
};

}  // namespace brickkit
