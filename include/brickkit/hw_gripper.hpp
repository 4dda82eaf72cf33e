// The hardware gripper without libfranka: argument checks, defaults from the configuration and
// a cross-check of the hand's grasp verdict against the epsilon rule, written against a port
// that imitates franka::Gripper (move, grasp, stop, readOnce). FrankaGripper plugs libfranka
// into the port (src/hw/franka/); the tests plug in a simulated hand.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "brickkit/franka_config.hpp"
#include "brickkit/grasp_rule.hpp"
#include "brickkit/gripper.hpp"

namespace brickkit {

// franka::GripperState, the fields brickkit reads.
struct GripperReading {
  double width = 0;         // finger opening, m
  double max_width = 0.08;  // opening after homing, m
  bool is_grasped = false;  // the hand holds an object within the last grasp's epsilons
  double time_s = 0;        // hand clock, s
};

class GripperPort {
 public:
  virtual ~GripperPort() = default;
  virtual bool Move(double width, double speed) = 0;  // m, m/s
  virtual bool Grasp(double width, double speed, double force, double epsilon_inner,
                     double epsilon_outer) = 0;  // m, m/s, N, m, m: the hand's verdict
  virtual bool Stop() = 0;
  virtual GripperReading ReadOnce() = 0;
};

class HwGripper : public Gripper {
 public:
  using Logger = std::function<void(const std::string&)>;
  // Opens a new session with the hand (a new franka::Gripper); throws if it cannot.
  using PortFactory = std::function<std::unique_ptr<GripperPort>()>;
  // `reconnect`: how Reconnect opens a new session (nullptr: the hand cannot reconnect).
  HwGripper(std::unique_ptr<GripperPort> port, const FrankaConfig& config, Logger logger = nullptr,
            PortFactory reconnect = nullptr);

  bool Move(double width, double speed) override;
  // The hand decides (its verdict is returned); when the opening it then reports disagrees with
  // the epsilon rule, the disagreement is logged.
  bool Grasp(double width, double speed, double force, double epsilon_inner = 0.005,
             double epsilon_outer = 0.005) override;
  // Grasp with the configured speed, force and epsilons.
  bool GraspWithDefaults(double width);
  GripperState state() override;
  void Stop() override;
  // A new session (the factory) and one read; false, logged, if that fails.
  bool Reconnect() override;

  int disagreements() const { return disagreements_; }  // hand verdict vs rule, since start

 private:
  void Log(const std::string& line);
  std::unique_ptr<GripperPort> port_;
  PortFactory reconnect_;
  FrankaConfig config_;
  Logger logger_;
  int disagreements_ = 0;
};

}  // namespace brickkit
