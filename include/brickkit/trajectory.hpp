// Jerk-limited trajectories sampled at 1 kHz: synchronised joint moves (one normalised
// double-S profile shared by all joints, near time-optimal under every joint's velocity,
// acceleration and jerk limit and a TCP speed cap) and straight vertical Cartesian moves at
// constant orientation. Every generated trajectory passes the LimitChecker.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "brickkit/kinematics.hpp"

namespace brickkit {

inline constexpr double kControlPeriod = 0.001;  // s (1 kHz)

// Joint positions (rad) at t = k * dt, k = 0..n-1; at rest at the first and last sample.
struct JointTrajectory {
  double dt = kControlPeriod;
  std::vector<JointVector> positions;

  double duration() const {
    return positions.empty() ? 0.0 : dt * static_cast<double>(positions.size() - 1);
  }
};

// A move of a pick with its phase name ("approach", "descend", "lift", "transfer", "home").
struct TrajectorySegment {
  std::string phase;
  JointTrajectory trajectory;
};

// Rest-to-rest double-S (7-phase, jerk-limited) profile of a scalar from 0 to `distance`,
// time-optimal under |v| <= velocity, |a| <= acceleration, |j| <= jerk.
class DoubleSProfile {
 public:
  DoubleSProfile(double distance, double velocity, double acceleration, double jerk);
  double duration() const { return duration_; }
  // Position, velocity and acceleration at time t (clamped to [0, duration]).
  void Evaluate(double t, double* s, double* v = nullptr, double* a = nullptr) const;

 private:
  double distance_, jerk_;
  double tj_ = 0, ta_ = 0, tv_ = 0, duration_ = 0;
  double boundaries_[8] = {};  // phase start times
  double start_s_[7] = {}, start_v_[7] = {}, start_a_[7] = {}, phase_jerk_[7] = {};
};

// How fast the moves may go.
struct MotionOptions {
  // Time scale in (0, 1]: joint limits become velocity*s, acceleration*s^2, jerk*s^3.
  double speed_scale = 1.0;
  // Cobot mode: the TCP at most 0.25 m/s (panda::kCobotTcpSpeed), else 1.7 m/s.
  bool cobot = false;
  // Fraction of each limit the planner uses, a margin against rounding and sampling.
  double limit_margin = 0.98;
};

// Synchronised joint move q0 -> q1 (both within limits). Throws InputError on bad input.
JointTrajectory PlanJointMove(const Chain& chain, const JointVector& q0, const JointVector& q1,
                              const MotionOptions& options = {});

// Straight TCP line from FK(q0) by `dz` metres along B's z, at constant orientation; q found by
// exact IK at each 1 kHz sample from the previous one. The Cartesian profile is slowed until the
// joint stream passes the LimitChecker. Returns false (and leaves *out empty) if a sample has
// no IK solution within the limits.
bool PlanVerticalMove(const Chain& chain, const JointVector& q0, double dz,
                      const MotionOptions& options, JointTrajectory* out);

// The same for a straight TCP line of any direction: FK(q0) moved by `delta` (m, in B).
bool PlanStraightMove(const Chain& chain, const JointVector& q0, const Eigen::Vector3d& delta,
                      const MotionOptions& options, JointTrajectory* out);

}  // namespace brickkit
