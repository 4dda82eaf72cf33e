// NOT COMPILED HERE (no libfranka on the development machine); see franka_arm.hpp.
#include "hw/franka/franka_arm.hpp"

#include <franka/exception.h>
#include <franka/robot_state.h>

#include <algorithm>

namespace brickkit {
namespace {

JointVector ToVector(const std::array<double, 7>& a) { return JointVector(a.data()); }

RobotSnapshot ToSnapshot(const franka::RobotState& s) {
  RobotSnapshot r;
  r.q = ToVector(s.q);
  r.dq = ToVector(s.dq);
  r.q_d = ToVector(s.q_d);
  r.time_s = s.time.toSec();
  return r;
}

// Collision reflexes are the joint/Cartesian reflex errors (thresholds of setCollisionBehavior).
RobotErrorKind Classify(const franka::Errors& e) {
  if (e.joint_reflex || e.cartesian_reflex) return RobotErrorKind::kCollision;
  if (e.communication_constraints_violation) return RobotErrorKind::kCommunication;
  if (e.joint_motion_generator_position_limits_violation ||
      e.joint_motion_generator_velocity_limits_violation ||
      e.joint_motion_generator_velocity_discontinuity ||
      e.joint_motion_generator_acceleration_discontinuity ||
      e.joint_position_motion_generator_start_pose_invalid || e.joint_position_limits_violation ||
      e.joint_velocity_violation) {
    return RobotErrorKind::kReflex;
  }
  return RobotErrorKind::kOther;
}

}  // namespace

LibfrankaRobot::LibfrankaRobot(const FrankaConfig& config)
    : config_(config),
      robot_(config.robot_ip, config.realtime_enforce ? franka::RealtimeConfig::kEnforce
                                                      : franka::RealtimeConfig::kIgnore) {
  const CollisionThresholds& t = config.collision;
  robot_.setCollisionBehavior(t.lower_torque, t.upper_torque, t.lower_force, t.upper_force);
}

RobotSnapshot LibfrankaRobot::ReadOnce() {
  try {
    return ToSnapshot(robot_.readOnce());
  } catch (const franka::NetworkException& e) {
    throw ConnectionLost(std::string("franka arm: readOnce: network: ") + e.what());
  } catch (const franka::Exception& e) {
    throw BackendError(std::string("franka arm: readOnce: ") + e.what());
  }
}

void LibfrankaRobot::Control(const Callback& callback) {
  try {
    robot_.control(
        [&](const franka::RobotState& state, franka::Duration period) -> franka::JointPositions {
          const JointCommand c = callback(ToSnapshot(state), period.toSec());
          std::array<double, 7> q{};
          std::copy(c.q.data(), c.q.data() + 7, q.begin());
          franka::JointPositions out(q);
          return c.motion_finished ? franka::MotionFinished(out) : out;
        },
        franka::ControllerMode::kJointImpedance, config_.limit_rate, config_.cutoff_frequency);
  } catch (const franka::ControlException& e) {
    RobotErrorKind kind = RobotErrorKind::kOther;
    try {
      kind = Classify(robot_.readOnce().last_motion_errors);
    } catch (const franka::Exception&) {
    }
    throw RobotControlError(kind, e.what());
  } catch (const franka::NetworkException& e) {
    throw ConnectionLost(std::string("franka arm: network: ") + e.what());
  }
}

void LibfrankaRobot::AutomaticErrorRecovery() {
  try {
    robot_.automaticErrorRecovery();
  } catch (const franka::Exception& e) {
    throw BackendError(std::string("franka arm: automatic error recovery failed: ") + e.what());
  }
}

FrankaArm::FrankaArm(const FrankaConfig& config, const std::array<JointLimits, kChainDof>& limits)
    : HwArm(std::make_unique<LibfrankaRobot>(config), limits, config, nullptr,
            [config] { return std::make_unique<LibfrankaRobot>(config); }) {}

}  // namespace brickkit
