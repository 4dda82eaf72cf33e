#include "brickkit/reflex_guard.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "brickkit/trajectory.hpp"

namespace brickkit {

int LostCycleCounter::Observe(double period_s) {
  // The first callback (period 0) and a regular one (1 ms) lose nothing.
  const long cycles = std::lround(period_s / kControlPeriod);
  const int lost = static_cast<int>(std::max(0L, cycles - 1));
  Receive();  // one period spans all the cycles lost in a row before this callback
  for (int i = 0; i < lost; ++i) Lose();
  return lost;
}

void LostCycleCounter::Lose() {
  ++lost_in_a_row_;
  ++total_lost_;
  worst_in_a_row_ = std::max(worst_in_a_row_, lost_in_a_row_);
}

void LostCycleCounter::Reset() { *this = LostCycleCounter(); }

const char* ToString(Reflex reflex) {
  switch (reflex) {
    case Reflex::kJointPositionLimitsViolation:
      return "joint_motion_generator_position_limits_violation";
    case Reflex::kJointVelocityLimitsViolation:
      return "joint_motion_generator_velocity_limits_violation";
    case Reflex::kJointVelocityDiscontinuity:
      return "joint_motion_generator_velocity_discontinuity";
    case Reflex::kJointAccelerationDiscontinuity:
      return "joint_motion_generator_acceleration_discontinuity";
    case Reflex::kCommunicationConstraintsViolation:
      return "communication_constraints_violation";
  }
  return "?";
}

Reflex ReflexFor(LimitKind kind) {
  switch (kind) {
    case LimitKind::kPosition:
      return Reflex::kJointPositionLimitsViolation;
    case LimitKind::kVelocity:
      return Reflex::kJointVelocityLimitsViolation;
    case LimitKind::kAcceleration:
      return Reflex::kJointVelocityDiscontinuity;
    case LimitKind::kJerk:
      return Reflex::kJointAccelerationDiscontinuity;
  }
  return Reflex::kJointPositionLimitsViolation;
}

std::string ReflexEvent::Describe() const {
  std::ostringstream s;
  s << ToString(reflex);
  if (violation) s << ": " << violation->Describe();
  if (reflex == Reflex::kCommunicationConstraintsViolation) {
    s << ": " << lost_in_a_row << " control cycles lost in a row (at most " << kMaxLostCyclesInARow
      << " tolerated)";
  }
  return s.str();
}

ReflexGuard::ReflexGuard(const std::array<JointLimits, kChainDof>& limits, double tolerance)
    : checker_(limits, kControlPeriod, tolerance) {}

void ReflexGuard::Reset(const JointVector& q) {
  checker_.Reset(q);
  lost_.Reset();
  tripped_.reset();
}

std::optional<ReflexEvent> ReflexGuard::CheckLost() {
  if (!tripped_ && lost_.protective_stop()) {
    ReflexEvent e;
    e.reflex = Reflex::kCommunicationConstraintsViolation;
    e.lost_in_a_row = lost_.worst_in_a_row();
    tripped_ = e;
  }
  return tripped_;
}

std::optional<ReflexEvent> ReflexGuard::OnLostCycle() {
  if (tripped_) return tripped_;
  lost_.Lose();
  return CheckLost();
}

std::optional<ReflexEvent> ReflexGuard::OnCommand(double period_s, const JointVector& q) {
  if (tripped_) return tripped_;
  lost_.Observe(period_s);
  if (CheckLost()) return tripped_;
  return OnReceived(q);
}

std::optional<ReflexEvent> ReflexGuard::OnReceived(const JointVector& q) {
  if (tripped_) return tripped_;
  lost_.Receive();
  if (auto v = checker_.Push(q)) {
    ReflexEvent e;
    e.reflex = ReflexFor(v->kind);
    e.violation = v;
    tripped_ = e;
  }
  return tripped_;
}

}  // namespace brickkit
