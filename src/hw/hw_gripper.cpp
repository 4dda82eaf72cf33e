#include "brickkit/hw_gripper.hpp"

#include <cmath>
#include <iostream>

#include "brickkit/errors.hpp"

namespace brickkit {

HwGripper::HwGripper(std::unique_ptr<GripperPort> port, const FrankaConfig& config, Logger logger,
                     PortFactory reconnect)
    : port_(std::move(port)),
      reconnect_(std::move(reconnect)),
      config_(config),
      logger_(std::move(logger)) {
  ThrowUnless(port_ != nullptr, "hardware gripper: no hand");
}

void HwGripper::Log(const std::string& line) {
  if (logger_) {
    logger_(line);
  } else {
    std::cerr << "brickkit: franka gripper: " << line << "\n";
  }
}

bool HwGripper::Move(double width, double speed) {
  const double max_width = port_->ReadOnce().max_width;
  ThrowUnless(std::isfinite(width) && width >= 0 && width <= max_width,
              "gripper move: width " + std::to_string(width) + " m is outside [0, " +
                  std::to_string(max_width) + "] m");
  ThrowUnless(std::isfinite(speed) && speed > 0 && speed <= 0.2,
              "gripper move: speed " + std::to_string(speed) + " m/s is outside (0, 0.2] m/s");
  return port_->Move(width, speed);
}

bool HwGripper::Grasp(double width, double speed, double force, double epsilon_inner,
                      double epsilon_outer) {
  const GraspRequest request{width, speed, force, epsilon_inner, epsilon_outer};
  ValidateGraspRequest(request, port_->ReadOnce().max_width, 0.2, config_.max_grasp_force);
  const bool verdict = port_->Grasp(width, speed, force, epsilon_inner, epsilon_outer);
  const GripperReading after = port_->ReadOnce();
  // The hand reports no force; the rule is checked on the opening alone (force <= requested is
  // the hand's own force control).
  const GraspOutcome rule = EvaluateGrasp(request, after.width, force);
  if (rule.success != verdict) {
    ++disagreements_;
    Log("grasp at " + std::to_string(width) + " m: the hand says " + (verdict ? "true" : "false") +
        " but the epsilon rule says " + (rule.success ? "true" : "false (" + rule.reason + ")"));
  }
  return verdict;
}

bool HwGripper::GraspWithDefaults(double width) {
  return Grasp(width, config_.gripper_speed, config_.grasp_force, config_.epsilon_inner,
               config_.epsilon_outer);
}

GripperState HwGripper::state() {
  const GripperReading r = port_->ReadOnce();
  GripperState s;
  s.width = r.width;
  s.max_width = r.max_width;
  s.is_grasped = r.is_grasped;
  s.time_s = r.time_s;
  return s;
}

bool HwGripper::Reconnect() {
  if (!reconnect_) return false;
  try {
    std::unique_ptr<GripperPort> port = reconnect_();
    if (port == nullptr) throw BackendError("the factory gave no hand");
    port->ReadOnce();
    port_ = std::move(port);
    Log("reconnected to the hand");
    return true;
  } catch (const std::exception& e) {
    Log(std::string("reconnect failed: ") + e.what());
    return false;
  }
}

void HwGripper::Stop() {
  if (!port_->Stop()) throw BackendError("franka gripper: stop was not acknowledged");
}

}  // namespace brickkit
