// A model of the Panda's motion-generator reflexes, without libfranka: every commanded joint
// sample is checked against the joint limits with the LimitChecker (the robot's "violation" and
// "discontinuity" reflexes), and lost control cycles are counted (up to 19 in a row are
// tolerated; the 20th in a row is a protective stop, communication_constraints_violation).
// The hardware arm runs it on its own commands before they leave; the test harness runs it as
// the simulated robot's reflexes.
#pragma once

#include <array>
#include <optional>
#include <string>

#include "brickkit/kinematics.hpp"
#include "brickkit/limit_checker.hpp"

namespace brickkit {

// Consecutive lost cycles the robot tolerates; one more is a protective stop.
inline constexpr int kMaxLostCyclesInARow = 19;

// Counts lost 1 kHz cycles, either as the client sees them (from libfranka's `period`, the time
// since the previous callback) or as the robot sees them (cycle by cycle).
class LostCycleCounter {
 public:
  // Client view: `period_s` of one callback (s); the first callback of a motion has period 0.
  // Returns the number of cycles lost just before this callback (period / 1 ms - 1, rounded).
  int Observe(double period_s);
  // Robot view: a cycle passed without a command / a command arrived.
  void Lose();
  void Receive() { lost_in_a_row_ = 0; }
  void Reset();

  int lost_in_a_row() const { return lost_in_a_row_; }    // cycles, in the latest streak
  int worst_in_a_row() const { return worst_in_a_row_; }  // cycles, since Reset
  int total_lost() const { return total_lost_; }          // cycles, since Reset
  // True once more than kMaxLostCyclesInARow cycles were lost in a row.
  bool protective_stop() const { return worst_in_a_row_ > kMaxLostCyclesInARow; }

 private:
  int lost_in_a_row_ = 0;
  int worst_in_a_row_ = 0;
  int total_lost_ = 0;
};

// The reflexes, named as libfranka's franka::Errors fields.
enum class Reflex {
  kJointPositionLimitsViolation,       // joint_motion_generator_position_limits_violation
  kJointVelocityLimitsViolation,       // joint_motion_generator_velocity_limits_violation
  kJointVelocityDiscontinuity,         // joint_motion_generator_velocity_discontinuity (accel.)
  kJointAccelerationDiscontinuity,     // joint_motion_generator_acceleration_discontinuity (jerk)
  kCommunicationConstraintsViolation,  // communication_constraints_violation (lost cycles)
};
const char* ToString(Reflex reflex);
Reflex ReflexFor(LimitKind kind);

struct ReflexEvent {
  Reflex reflex = Reflex::kJointPositionLimitsViolation;
  std::optional<LimitViolation> violation;  // for the limit reflexes
  int lost_in_a_row = 0;                    // for communication_constraints_violation, cycles
  std::string Describe() const;
};

class ReflexGuard {
 public:
  // Commands are checked as 1 kHz samples (consecutive commands 1 ms apart, the stricter view
  // when cycles were lost). `tolerance`: relative slack on every bound.
  explicit ReflexGuard(const std::array<JointLimits, kChainDof>& limits, double tolerance = 1e-6);

  // At rest at q (rad), before the first command of a motion.
  void Reset(const JointVector& q);
  // Client view, one callback: `period_s` since the previous one (s), `q` the command (rad).
  // The first event stops the motion; later calls return it again.
  std::optional<ReflexEvent> OnCommand(double period_s, const JointVector& q);
  // Robot view: a cycle without a command; a received command `q` (rad).
  std::optional<ReflexEvent> OnLostCycle();
  std::optional<ReflexEvent> OnReceived(const JointVector& q);

  const LostCycleCounter& lost_cycles() const { return lost_; }
  const LimitChecker& checker() const { return checker_; }

 private:
  std::optional<ReflexEvent> CheckLost();
  LimitChecker checker_;
  LostCycleCounter lost_;
  std::optional<ReflexEvent> tripped_;
};

}  // namespace brickkit
