// FrankaGripper: HwGripper over libfranka's franka::Gripper. Compiled only with
// BRICKKIT_WITH_FRANKA. NOT COMPILED OR RUN HERE (libfranka unavailable); it follows libfranka's
// documented API (move, grasp with epsilon_inner/epsilon_outer, stop, readOnce).
#pragma once

#include <franka/gripper.h>

#include "brickkit/hw_gripper.hpp"

namespace brickkit {

class LibfrankaHand : public GripperPort {
 public:
  explicit LibfrankaHand(const std::string& robot_ip) : gripper_(robot_ip) {}
  bool Move(double width, double speed) override;
  bool Grasp(double width, double speed, double force, double epsilon_inner,
             double epsilon_outer) override;
  bool Stop() override;
  GripperReading ReadOnce() override;

 private:
  franka::Gripper gripper_;
};

class FrankaGripper : public HwGripper {
 public:
  explicit FrankaGripper(const FrankaConfig& config)
      : HwGripper(std::make_unique<LibfrankaHand>(config.robot_ip), config, nullptr,
                  [ip = config.robot_ip] { return std::make_unique<LibfrankaHand>(ip); }) {}
};

}  // namespace brickkit
