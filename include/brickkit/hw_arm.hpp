// The hardware arm without libfranka: everything FrankaArm does, written against a small port
// that imitates franka::Robot (readOnce, a 1 kHz joint-position control loop with the
// (state, period) callback, automaticErrorRecovery). FrankaArm plugs libfranka into the port
// (src/hw/franka/); the tests plug in a simulated robot.
#pragma once

#include <array>
#include <atomic>
#include <functional>
#include <memory>
#include <string>

#include "brickkit/arm.hpp"
#include "brickkit/errors.hpp"
#include "brickkit/franka_config.hpp"
#include "brickkit/recovery_policy.hpp"
#include "brickkit/trajectory_streamer.hpp"

namespace brickkit {

// What the robot reports each cycle (franka::RobotState, the fields brickkit reads).
struct RobotSnapshot {
  JointVector q = JointVector::Zero();    // measured joint positions, rad
  JointVector dq = JointVector::Zero();   // measured joint velocities, rad/s
  JointVector q_d = JointVector::Zero();  // last commanded joint positions, rad
  double time_s = 0;                      // robot clock, s
};

// The robot stopped a motion (franka::ControlException, classified).
class RobotControlError : public BackendError {
 public:
  RobotControlError(RobotErrorKind kind, const std::string& message)
      : BackendError(message), kind_(kind) {}
  RobotErrorKind kind() const { return kind_; }

 private:
  RobotErrorKind kind_;
};

class JointPositionRobot {
 public:
  // Called once per received cycle with the state and the time since the previous call (s; 0 on
  // the first call).
  using Callback = std::function<JointCommand(const RobotSnapshot&, double period_s)>;
  virtual ~JointPositionRobot() = default;
  virtual RobotSnapshot ReadOnce() = 0;
  // Runs the loop until a command has motion_finished. Throws RobotControlError when the robot
  // stops the motion; exceptions thrown by the callback stop the motion and propagate.
  virtual void Control(const Callback& callback) = 0;
  virtual void AutomaticErrorRecovery() = 0;
};

class HwArm : public Arm {
 public:
  // Opens a new session with the robot (a new franka::Robot); throws BackendError if it cannot.
  using RobotFactory = std::function<std::unique_ptr<JointPositionRobot>()>;

  // `reconnect`: how Reconnect opens a new session (nullptr: the arm cannot reconnect).
  HwArm(std::unique_ptr<JointPositionRobot> robot, const std::array<JointLimits, kChainDof>& limits,
        const FrankaConfig& config, RecoveryPolicy::Logger logger = nullptr,
        RobotFactory reconnect = nullptr);

  ArmState state() override;
  // Rejects (before anything is commanded) a trajectory that is not at 1 kHz, does not start at
  // the robot's joints or breaks a limit; streams it otherwise. A collision or an error after
  // the one automatic recovery is a BackendError, as is a motion that does not finish within
  // duration + config.timeout_margin_s.
  ExecutionResult Execute(const JointTrajectory& trajectory,
                          const ExecutionMonitor& monitor = nullptr) override;
  // Asks a running Execute (another thread) to bring the arm to rest; it returns kStopped.
  void Stop() override { stop_requested_ = true; }
  // A new session (the factory), then automatic error recovery (the lost link left the robot in
  // a communication reflex) and one read. False, logged, if any of it fails.
  bool Reconnect() override;

  const RecoveryPolicy& recovery() const { return recovery_; }
  JointPositionRobot& robot() { return *robot_; }

 private:
  ExecutionResult Stream(const JointTrajectory& trajectory, const ExecutionMonitor& monitor);

  std::unique_ptr<JointPositionRobot> robot_;
  RobotFactory reconnect_;
  std::array<JointLimits, kChainDof> limits_;
  FrankaConfig config_;
  RecoveryPolicy recovery_;
  std::atomic<bool> stop_requested_{false};
};

}  // namespace brickkit
