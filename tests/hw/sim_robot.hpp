// The test harness of the hardware backend: a simulated Panda behind the JointPositionRobot port
// with libfranka's callback contract (one callback per received 1 kHz cycle, `period` = time
// since the previous callback, 0 on the first). It integrates the commanded positions (the
// measured joints follow q_d with a first-order lag), drops cycles on a schedule, runs the
// robot's reflexes (ReflexGuard: limits on every received command, 20 lost cycles in a row is
// a protective stop) and can inject errors at chosen cycles.
#pragma once

#include <functional>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "brickkit/hw_arm.hpp"
#include "brickkit/hw_gripper.hpp"
#include "brickkit/reflex_guard.hpp"

namespace brickkit::testing {

struct InjectedError {
  long cycle = 0;  // robot cycle of the motion (0: the first callback's cycle)
  RobotErrorKind kind = RobotErrorKind::kReflex;
  int times = 1;  // in how many motions it strikes
};

class SimRobot : public JointPositionRobot {
 public:
  struct Received {
    double time_s;  // robot time since the motion started, s
    JointVector q;  // the command, rad
    bool finished;
  };

  SimRobot(const std::array<JointLimits, kChainDof>& limits, const JointVector& q0)
      : guard_(limits), q_(q0), q_d_(q0) {}

  // Which robot cycles of a motion get no callback (the command is lost).
  std::function<bool(long cycle)> drop = nullptr;
  std::vector<InjectedError> errors;
  long lose_link_at = -1;  // the cycle of a motion at which the network link drops (-1: never)
  double lag = 0.3;        // fraction of (q_d - q) the measured joints close per cycle
  long max_cycles = 200000;

  RobotSnapshot ReadOnce() override {
    if (link_lost_) throw ConnectionLost("sim robot: no connection");
    return Snapshot();
  }

  void Control(const Callback& callback) override {
    if (link_lost_) throw ConnectionLost("sim robot: no connection");
    if (in_error_) throw RobotControlError(error_kind_, "robot is in reflex mode: recover first");
    ++motions_;
    guard_.Reset(q_d_);
    received_.clear();
    double since_last = 0;
    for (long cycle = 0; cycle < max_cycles; ++cycle) {
      if (cycle > 0) Integrate();
      for (InjectedError& e : errors) {
        if (e.cycle == cycle && e.times > 0) {
          --e.times;
          Fail(e.kind,
               std::string("injected ") + ToString(e.kind) + " at cycle " + std::to_string(cycle));
        }
      }
      if (cycle == lose_link_at) {  // the robot stops itself (a communication reflex)
        link_lost_ = in_error_ = true;
        error_kind_ = RobotErrorKind::kCommunication;
        dq_.setZero();
        throw ConnectionLost("sim robot: network link lost at cycle " + std::to_string(cycle));
      }
      const bool dropped = cycle > 0 && drop && drop(cycle);
      if (dropped) {
        since_last += kControlPeriod;
        if (auto ev = guard_.OnLostCycle()) Fail(RobotErrorKind::kCommunication, ev->Describe());
        continue;
      }
      const double period = cycle == 0 ? 0.0 : since_last + kControlPeriod;
      since_last = 0;
      const JointCommand c = callback(Snapshot(), period);
      received_.push_back({cycle * kControlPeriod, c.q, c.motion_finished});
      if (auto ev = guard_.OnReceived(c.q)) Fail(RobotErrorKind::kReflex, ev->Describe());
      q_d_ = c.q;
      if (c.motion_finished) return;
    }
    throw std::runtime_error("sim robot: motion did not finish within max_cycles");
  }

  void AutomaticErrorRecovery() override {
    in_error_ = false;
    ++recoveries_;
  }

  const std::vector<Received>& received() const { return received_; }
  const ReflexGuard& guard() const { return guard_; }
  int recoveries() const { return recoveries_; }
  int motions() const { return motions_; }
  const JointVector& q_d() const { return q_d_; }
  const JointVector& q() const { return q_; }

 private:
  RobotSnapshot Snapshot() const {
    RobotSnapshot s;
    s.q = q_;
    s.dq = dq_;
    s.q_d = q_d_;
    s.time_s = time_s_;
    return s;
  }
  void Integrate() {
    const JointVector q_next = q_ + lag * (q_d_ - q_);
    dq_ = (q_next - q_) / kControlPeriod;
    q_ = q_next;
    time_s_ += kControlPeriod;
  }
  [[noreturn]] void Fail(RobotErrorKind kind, const std::string& message) {
    in_error_ = true;
    error_kind_ = kind;
    dq_.setZero();
    throw RobotControlError(kind, message);
  }

  ReflexGuard guard_;
  JointVector q_, q_d_, dq_ = JointVector::Zero();
  double time_s_ = 0;
  bool in_error_ = false, link_lost_ = false;
  RobotErrorKind error_kind_ = RobotErrorKind::kOther;
  int recoveries_ = 0, motions_ = 0;
  std::vector<Received> received_;
};

// A simulated Franka Hand: closes on an object of a given width (or on nothing) and gives the
// hand's verdict by the epsilon rule.
class SimHand : public GripperPort {
 public:
  std::optional<double> object_width;  // m; nullopt: nothing between the fingers
  bool lie = false;                    // report the opposite verdict (a faulty hand)

  bool Move(double width, double /*speed*/) override {
    width_ = object_width ? std::max(width, *object_width) : width;
    grasped_ = false;
    return width_ == width;
  }
  bool Grasp(double width, double speed, double force, double eps_in, double eps_out) override {
    width_ = object_width.value_or(0.0);
    const bool ok = EvaluateGrasp({width, speed, force, eps_in, eps_out}, width_, force).success;
    grasped_ = ok;
    return lie ? !ok : ok;
  }
  bool Stop() override { return true; }
  GripperReading ReadOnce() override { return {width_, 0.08, grasped_, 0}; }

 private:
  double width_ = 0.08;
  bool grasped_ = false;
};

}  // namespace brickkit::testing
