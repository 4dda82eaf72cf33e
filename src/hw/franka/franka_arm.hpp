// FrankaArm: HwArm over libfranka's franka::Robot. Compiled only with BRICKKIT_WITH_FRANKA.
// NOT COMPILED OR RUN IN THIS REPOSITORY'S CI: libfranka is not packaged for Debian 12 and was
// not available where this was written; it follows libfranka's documented API (Robot::control
// with a JointPositions callback, setCollisionBehavior, automaticErrorRecovery, readOnce).
#pragma once

#include <franka/robot.h>

#include <array>
#include <memory>

#include "brickkit/hw_arm.hpp"

namespace brickkit {

// The port: franka::Robot behind JointPositionRobot.
class LibfrankaRobot : public JointPositionRobot {
 public:
  explicit LibfrankaRobot(const FrankaConfig& config);
  RobotSnapshot ReadOnce() override;
  void Control(const Callback& callback) override;
  void AutomaticErrorRecovery() override;

 private:
  FrankaConfig config_;
  franka::Robot robot_;
};

class FrankaArm : public HwArm {
 public:
  FrankaArm(const FrankaConfig& config, const std::array<JointLimits, kChainDof>& limits);
};

}  // namespace brickkit
