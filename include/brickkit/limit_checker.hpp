// Validates a 1 kHz joint position stream against position, velocity, acceleration and jerk
// limits: the checks the Panda's reflexes make. Velocities, accelerations and jerks are the
// backward differences of the positions; the arm is at rest before the first sample and holds
// the last one afterwards.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "brickkit/kinematics.hpp"

namespace brickkit {

enum class LimitKind { kPosition, kVelocity, kAcceleration, kJerk };
const char* ToString(LimitKind kind);

struct LimitViolation {
  int joint = 0;           // 0-based (joint 1 is 0)
  std::size_t sample = 0;  // index of the sample where the limit was first exceeded
  LimitKind kind = LimitKind::kPosition;
  double value = 0;  // the offending value (rad, rad/s, rad/s^2, rad/s^3)
  double limit = 0;  // the bound it broke
  std::string Describe() const;
};

class LimitChecker {
 public:
  // `tolerance`: relative slack on every bound (for rounding), e.g. 1e-6.
  explicit LimitChecker(const std::array<JointLimits, kChainDof>& limits, double dt = 0.001,
                        double tolerance = 1e-6);

  // The first violation in the stream (samples at dt), including the stop after the last sample.
  std::optional<LimitViolation> Check(const std::vector<JointVector>& samples) const;

  // Streaming use at 1 kHz: Reset at rest at q, then Push each commanded sample.
  void Reset(const JointVector& q);
  std::optional<LimitViolation> Push(const JointVector& q);

  // Largest |v|, |a|, |j| per joint since Reset, as fractions of the limits.
  const JointVector& peak_velocity_ratio() const { return peak_v_; }
  const JointVector& peak_acceleration_ratio() const { return peak_a_; }
  const JointVector& peak_jerk_ratio() const { return peak_j_; }

 private:
  std::array<JointLimits, kChainDof> limits_;
  double dt_;
  double tolerance_;
  std::size_t count_ = 0;
  JointVector q_prev_ = JointVector::Zero();
  JointVector v_prev_ = JointVector::Zero();
  JointVector a_prev_ = JointVector::Zero();
  JointVector peak_v_ = JointVector::Zero();
  JointVector peak_a_ = JointVector::Zero();
  JointVector peak_j_ = JointVector::Zero();
};

}  // namespace brickkit
