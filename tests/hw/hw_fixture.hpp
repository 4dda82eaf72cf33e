// Shared by the hardware backend tests: the Panda's limits from the URDF, a full-speed joint
// move, a configuration and an arm over the simulated robot.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "brickkit/hw_arm.hpp"
#include "brickkit/panda.hpp"
#include "brickkit/trajectory.hpp"
#include "hw/sim_robot.hpp"
#include "test_util.hpp"

namespace brickkit::testing {

inline const Chain& PandaChain() {
  static const Chain chain = Chain::FromUrdfFile(SourcePath("models/panda/panda.urdf"));
  return chain;
}

inline JointVector Home() { return JointVector(panda::kHomeQ.data()); }

// A full-speed synchronised move from home, about 0.6 s long.
inline JointTrajectory FullSpeedMove() {
  JointVector q1 = Home();
  q1 << 0.9, 0.4, -0.3, -1.9, 0.2, 2.0, 0.1;
  return PlanJointMove(PandaChain(), Home(), q1);
}

inline FrankaConfig TestConfig() {
  FrankaConfig c;
  c.robot_ip = "127.0.0.1";
  c.timeout_margin_s = 0.5;
  return c;
}

// An arm over a simulated robot at the trajectory's start; `robot` points into the arm.
struct SimArm {
  SimRobot* robot = nullptr;
  std::unique_ptr<HwArm> arm;
  std::vector<std::string> log;
};

inline std::unique_ptr<SimArm> MakeSimArm(const JointVector& q0,
                                          const FrankaConfig& config = TestConfig()) {
  auto s = std::make_unique<SimArm>();
  auto robot = std::make_unique<SimRobot>(PandaChain().limits(), q0);
  s->robot = robot.get();
  SimArm* raw = s.get();
  s->arm = std::make_unique<HwArm>(std::move(robot), PandaChain().limits(), config,
                                   [raw](const std::string& line) { raw->log.push_back(line); });
  return s;
}

}  // namespace brickkit::testing
