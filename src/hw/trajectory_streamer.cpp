#include "brickkit/trajectory_streamer.hpp"

#include <algorithm>
#include <cmath>

#include "brickkit/errors.hpp"

namespace brickkit {
namespace {

constexpr double kDt = kControlPeriod;
// Relative slack when a sample is commanded as it is (the LimitChecker's default tolerance).
constexpr double kSlack = 1 + 1e-6;
// At rest enough to hold still without breaking any jerk limit (rad/s, rad/s^2): the first
// hold gives |a| <= 1e-3 / dt = 1 rad/s^2 and |j| <= (1 + 1.5) / dt = 2500 rad/s^3, the second
// |j| <= 1000 rad/s^3, below every joint's jerk limit (3750 rad/s^3 at least).
constexpr double kRestVelocity = 1e-3;
constexpr double kRestAcceleration = 1.5;

double Sign(double x) { return x < 0 ? -1.0 : 1.0; }

}  // namespace

TrajectoryStreamer::TrajectoryStreamer(const JointTrajectory& trajectory,
                                       const std::array<JointLimits, kChainDof>& limits,
                                       const JointVector& start, const StreamerOptions& options)
    : trajectory_(trajectory), limits_(limits), options_(options), q_(start) {
  ThrowUnless(!trajectory.positions.empty(), "trajectory streamer: empty trajectory");
  ThrowUnless(std::abs(trajectory.dt - kControlPeriod) < 1e-12,
              "trajectory streamer: trajectory must be sampled at 1 kHz");
  ThrowUnless(options.tracker_margin > 0 && options.tracker_margin <= 1,
              "trajectory streamer: tracker_margin must be in (0, 1]");
}

JointVector TrajectoryStreamer::Sample(double t) const {
  const auto& p = trajectory_.positions;
  if (t <= 0) return p.front();
  const double x = t / trajectory_.dt;
  const auto k = static_cast<std::size_t>(std::floor(x + 1e-9));
  if (k + 1 >= p.size()) return p.back();
  const double f = std::max(0.0, x - static_cast<double>(k));
  if (f < 1e-9) return p[k];
  return p[k] + f * (p[k + 1] - p[k]);
}

// Whether the trajectory can be commanded as it is from now on: its samples at t, t + dt and
// t + 2 dt, commanded after the previous command, stay within every limit. After three of its
// own samples the command's velocity and acceleration are the trajectory's, which passed the
// LimitChecker, so a switch that passes this check never forces a jump later.
bool TrajectoryStreamer::CanFollow(double t) const {
  JointVector q_prev = q_, v_prev = v_, a_prev = a_;
  for (int step = 0; step < 3; ++step) {
    const JointVector q = Sample(t + step * kDt);
    const JointVector v = (q - q_prev) / kDt;
    const JointVector a = (v - v_prev) / kDt;
    const JointVector j = (a - a_prev) / kDt;
    for (int i = 0; i < kChainDof; ++i) {
      const JointLimits& l = limits_[i];
      if (!(std::abs(v[i]) <= l.velocity * kSlack && std::abs(a[i]) <= l.acceleration * kSlack &&
            std::abs(j[i]) <= l.jerk * kSlack)) {
        return false;
      }
    }
    q_prev = q;
    v_prev = v;
    a_prev = a;
  }
  return true;
}

// Per joint: the position error asks for a velocity (square-root braking law far away, linear
// close in), the velocity error for an acceleration (braking law again, so that the jerk limit
// can still take the acceleration to zero in time), and the jerk is clamped. Target velocity
// and acceleration are fed forward so the filter converges onto a moving trajectory.
JointVector TrajectoryStreamer::Filter(const JointVector& target, const JointVector& target_v,
                                       const JointVector& target_a) const {
  const double m = options_.tracker_margin;
  JointVector q_next;
  for (int i = 0; i < kChainDof; ++i) {
    const JointLimits& l = limits_[i];
    const double vmax = m * l.velocity, amax = m * l.acceleration, jmax = m * l.jerk;
    double v_des = 0;
    double a_ff = 0;
    if (!stopping_) {
      const double e = target[i] - q_[i];
      const double approach =
          std::min(std::sqrt(2 * 0.5 * amax * std::abs(e)), options_.position_gain * std::abs(e));
      v_des = std::clamp(target_v[i] + Sign(e) * approach, -vmax, vmax);
      a_ff = target_a[i];
    }
    const double dv = v_des - v_[i];
    const double a_fb = Sign(dv) * std::min({amax, std::sqrt(2 * 0.5 * jmax * std::abs(dv)),
                                             options_.velocity_gain * std::abs(dv)});
    const double a_des = std::clamp(a_ff + a_fb, -amax, amax);
    const double jerk = std::clamp((a_des - a_[i]) / kDt, -jmax, jmax);
    const double a_next = a_[i] + jerk * kDt;
    // No clamp here: a velocity above vmax (the trajectory may use up to the full limit) is
    // brought down through the acceleration, as a clamp would be an acceleration jump.
    const double v_next = v_[i] + a_next * kDt;
    q_next[i] = q_[i] + v_next * kDt;
  }
  return q_next;
}

JointCommand TrajectoryStreamer::Emit(const JointVector& q) {
  const JointVector v = (q - q_) / kDt;
  a_ = (v - v_) / kDt;
  v_ = v;
  q_ = q;
  ++commands_;
  JointCommand c;
  c.q = q;
  return c;
}

JointCommand TrajectoryStreamer::Step(double period_s) {
  if (finished_) return JointCommand{q_, true};
  ThrowUnless(std::isfinite(period_s) && period_s >= 0, "trajectory streamer: bad period");
  elapsed_s_ += started_ ? period_s : 0.0;  // libfranka's first period is 0
  started_ = true;

  const bool at_rest =
      v_.cwiseAbs().maxCoeff() < kRestVelocity && a_.cwiseAbs().maxCoeff() < kRestAcceleration;
  JointCommand c;
  if (stopping_) {
    on_trajectory_ = false;
    if (at_rest) {
      c = Emit(q_);  // hold: velocity 0 now, acceleration 0 on the next call
    } else {
      c = Emit(Filter(q_, JointVector::Zero(), JointVector::Zero()));
      ++filtered_;
    }
    c.motion_finished = v_.isZero(0) && a_.isZero(0);
  } else {
    const JointVector target = Sample(elapsed_s_);
    if (CanFollow(elapsed_s_)) {
      c = Emit(target);
      on_trajectory_ = true;
    } else {
      const JointVector target_prev = Sample(elapsed_s_ - kDt);
      const JointVector target_v = (target - target_prev) / kDt;
      const JointVector target_a =
          (target_v - (target_prev - Sample(elapsed_s_ - 2 * kDt)) / kDt) / kDt;
      c = Emit(Filter(target, target_v, target_a));
      on_trajectory_ = false;
      ++filtered_;
    }
    max_lag_ = std::max(max_lag_, (c.q - target).cwiseAbs().maxCoeff());
    c.motion_finished = elapsed_s_ >= duration_s() - 1e-12 && on_trajectory_ &&
                        q_ == trajectory_.positions.back() && v_.isZero(0) && a_.isZero(0);
  }
  finished_ = c.motion_finished;
  return c;
}

}  // namespace brickkit
