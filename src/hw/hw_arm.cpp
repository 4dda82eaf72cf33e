#include "brickkit/hw_arm.hpp"

#include <algorithm>
#include <sstream>

#include "brickkit/limit_checker.hpp"
#include "brickkit/reflex_guard.hpp"

namespace brickkit {
namespace {

ExecutionResult Rejected(const std::string& message) {
  ExecutionResult r;
  r.status = ExecutionResult::Status::kRejected;
  r.message = "rejected before being commanded: " + message;
  return r;
}

}  // namespace

HwArm::HwArm(std::unique_ptr<JointPositionRobot> robot,
             const std::array<JointLimits, kChainDof>& limits, const FrankaConfig& config,
             RecoveryPolicy::Logger logger, RobotFactory reconnect)
    : robot_(std::move(robot)),
      reconnect_(std::move(reconnect)),
      limits_(limits),
      config_(config),
      recovery_(config.automatic_error_recovery, std::move(logger)) {
  ThrowUnless(robot_ != nullptr, "hardware arm: no robot");
}

ArmState HwArm::state() {
  const RobotSnapshot s = robot_->ReadOnce();
  return ArmState{s.q, s.dq, s.time_s};
}

bool HwArm::Reconnect() {
  if (!reconnect_ || !recovery_.MayReconnect("the link to the robot was lost")) return false;
  try {
    std::unique_ptr<JointPositionRobot> robot = reconnect_();
    if (robot == nullptr) throw BackendError("the factory gave no robot");
    robot->AutomaticErrorRecovery();
    robot->ReadOnce();
    robot_ = std::move(robot);
    recovery_.OnReconnect(true, "");
    return true;
  } catch (const std::exception& e) {
    recovery_.OnReconnect(false, e.what());
    return false;
  }
}

ExecutionResult HwArm::Execute(const JointTrajectory& trajectory, const ExecutionMonitor& monitor) {
  if (trajectory.positions.empty()) return Rejected("the trajectory is empty");
  if (std::abs(trajectory.dt - kControlPeriod) > 1e-12) {
    return Rejected("the trajectory is sampled at " + std::to_string(trajectory.dt) +
                    " s, not at 1 kHz");
  }
  const LimitChecker checker(limits_, kControlPeriod);
  if (auto v = checker.Check(trajectory.positions)) {
    return Rejected(std::string(ToString(ReflexFor(v->kind))) + " would trip: " + v->Describe());
  }
  recovery_.BeginCommand();
  stop_requested_ = false;
  while (true) {
    const RobotSnapshot start = robot_->ReadOnce();
    const double offset = (trajectory.positions.front() - start.q_d).cwiseAbs().maxCoeff();
    if (offset > config_.start_tolerance) {
      std::ostringstream m;
      m << "the trajectory starts " << offset << " rad from the robot's joints (at most "
        << config_.start_tolerance << " rad)";
      return Rejected(m.str());
    }
    try {
      return Stream(trajectory, monitor);
    } catch (const RobotControlError& e) {
      if (recovery_.OnError(e.kind(), "Execute", e.what()) == RecoveryAction::kFail) {
        throw BackendError(std::string("franka arm: ") + ToString(e.kind()) + ": " + e.what() +
                           (e.kind() == RobotErrorKind::kCollision
                                ? " (collisions need a person: clear the cell, then recover)"
                                : ""));
      }
      robot_->AutomaticErrorRecovery();
      // Retry only from where the trajectory starts; elsewhere the controller must re-plan.
      const RobotSnapshot now = robot_->ReadOnce();
      const double off = (trajectory.positions.front() - now.q_d).cwiseAbs().maxCoeff();
      if (off > config_.start_tolerance) {
        std::ostringstream m;
        m << "franka arm: " << e.what() << "; recovered automatically, but the arm stopped " << off
          << " rad from the trajectory's start: re-plan from the current joints";
        throw BackendError(m.str());
      }
    }
  }
}

ExecutionResult HwArm::Stream(const JointTrajectory& trajectory, const ExecutionMonitor& monitor) {
  const RobotSnapshot start = robot_->ReadOnce();
  TrajectoryStreamer streamer(trajectory, limits_, start.q_d);
  ReflexGuard own_guard(limits_);  // brickkit's own check, before a command leaves
  own_guard.Reset(start.q_d);
  const double deadline = trajectory.duration() + config_.timeout_margin_s;
  bool timed_out = false, stopped = false;
  double max_error = 0;

  robot_->Control([&](const RobotSnapshot& s, double period_s) {
    max_error = std::max(max_error, (s.q_d - s.q).cwiseAbs().maxCoeff());
    if (!streamer.stopping()) {
      if (stop_requested_ || (monitor && !monitor(ArmState{s.q, s.dq, s.time_s}))) {
        stopped = true;
        streamer.RequestStop();
      } else if (streamer.elapsed_s() + period_s > deadline) {
        timed_out = true;
        streamer.RequestStop();
      }
    }
    const JointCommand c = streamer.Step(period_s);
    // Lost cycles are the robot's to count; brickkit checks its commands 1 ms apart.
    if (auto event = own_guard.OnCommand(kControlPeriod, c.q)) {
      throw BackendError("franka arm: streamer bug, own reflex guard refused command " +
                         std::to_string(streamer.commands()) + ": " + event->Describe());
    }
    return c;
  });

  if (timed_out) {
    std::ostringstream m;
    m << "franka arm: the motion did not finish within its duration " << trajectory.duration()
      << " s + " << config_.timeout_margin_s << " s (brought to rest after " << streamer.elapsed_s()
      << " s)";
    throw BackendError(m.str());
  }
  ExecutionResult r;
  r.samples_commanded = streamer.commands();
  r.max_joint_error = max_error;
  if (stopped) {
    r.status = ExecutionResult::Status::kStopped;
    r.message = "stopped on request after " + std::to_string(streamer.elapsed_s()) + " s";
  }
  return r;
}

}  // namespace brickkit
