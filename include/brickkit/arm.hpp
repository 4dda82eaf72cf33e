// The arm seam: what the controller may ask of any arm backend (simulation, the real Panda
// through libfranka, a fake, a fault-injecting wrapper).
#pragma once

#include <functional>
#include <string>

#include "brickkit/kinematics.hpp"
#include "brickkit/trajectory.hpp"

namespace brickkit {

struct ArmState {
  JointVector q = JointVector::Zero();   // measured joint positions, rad
  JointVector dq = JointVector::Zero();  // measured joint velocities, rad/s
  double time_s = 0;                     // backend clock (sim time in simulation), s
};

// How a trajectory ended. Expected outcomes are values; a lost connection or a broken
// backend is a BackendError.
struct ExecutionResult {
  enum class Status {
    kCompleted,  // every sample was commanded and the arm came to rest at the last one
    kStopped,    // the caller's monitor asked to stop; the arm was brought to rest
    kRejected,   // the stream broke a limit the robot's reflexes check (see message)
  };
  Status status = Status::kCompleted;
  std::size_t samples_commanded = 0;
  double max_joint_error = 0;  // max |q_commanded - q_measured| over the run, rad
  double max_tcp_error = 0;    // max TCP position tracking error, m (0 if not measured)
  std::string message;
  bool ok() const { return status == Status::kCompleted; }
};

// Called by Execute at the control rate with the latest state; returning false stops the arm
// (a protective stop: the controller's hazard monitor uses it).
using ExecutionMonitor = std::function<bool(const ArmState&)>;

class Arm {
 public:
  virtual ~Arm() = default;
  virtual ArmState state() = 0;
  // Streams a 1 kHz joint trajectory that starts at the current joints and is within limits
  // (checked again here); blocks until it ends.
  virtual ExecutionResult Execute(const JointTrajectory& trajectory,
                                  const ExecutionMonitor& monitor = nullptr) = 0;
  // Brings the arm to rest where it is.
  virtual void Stop() = 0;
  // After a ConnectionLost: opens the link again and clears the robot's errors. True if the arm
  // answers and is ready for a new trajectory (it stays where it stopped). A backend that cannot
  // reconnect returns false.
  virtual bool Reconnect() { return false; }
};

}  // namespace brickkit
