#include "brickkit/limit_checker.hpp"

#include <cmath>
#include <sstream>

#include "brickkit/errors.hpp"

namespace brickkit {

const char* ToString(LimitKind kind) {
  switch (kind) {
    case LimitKind::kPosition:
      return "position";
    case LimitKind::kVelocity:
      return "velocity";
    case LimitKind::kAcceleration:
      return "acceleration";
    case LimitKind::kJerk:
      return "jerk";
  }
  return "?";
}

std::string LimitViolation::Describe() const {
  std::ostringstream s;
  s << "joint " << joint + 1 << " breaks its " << ToString(kind) << " limit at sample " << sample
    << ": " << value << " beyond " << limit;
  return s.str();
}

LimitChecker::LimitChecker(const std::array<JointLimits, kChainDof>& limits, double dt,
                           double tolerance)
    : limits_(limits), dt_(dt), tolerance_(tolerance) {
  ThrowUnless(dt > 0 && std::isfinite(dt), "limit checker: dt must be positive");
}

void LimitChecker::Reset(const JointVector& q) {
  count_ = 0;
  q_prev_ = q;
  v_prev_.setZero();
  a_prev_.setZero();
  peak_v_.setZero();
  peak_a_.setZero();
  peak_j_.setZero();
}

std::optional<LimitViolation> LimitChecker::Push(const JointVector& q) {
  const std::size_t sample = count_++;
  const double slack = 1 + tolerance_;
  const JointVector v = (q - q_prev_) / dt_;
  const JointVector a = (v - v_prev_) / dt_;
  const JointVector j = (a - a_prev_) / dt_;
  q_prev_ = q;
  v_prev_ = v;
  a_prev_ = a;
  std::optional<LimitViolation> first;
  for (int i = 0; i < kChainDof && !first; ++i) {
    const JointLimits& l = limits_[i];
    const double span_slack = tolerance_ * (l.upper - l.lower);
    peak_v_[i] = std::max(peak_v_[i], std::abs(v[i]) / l.velocity);
    peak_a_[i] = std::max(peak_a_[i], std::abs(a[i]) / l.acceleration);
    peak_j_[i] = std::max(peak_j_[i], std::abs(j[i]) / l.jerk);
    if (!std::isfinite(q[i])) {
      first = LimitViolation{i, sample, LimitKind::kPosition, q[i], l.upper};
    } else if (q[i] < l.lower - span_slack || q[i] > l.upper + span_slack) {
      first =
          LimitViolation{i, sample, LimitKind::kPosition, q[i], q[i] < l.lower ? l.lower : l.upper};
    } else if (std::abs(v[i]) > l.velocity * slack) {
      first = LimitViolation{i, sample, LimitKind::kVelocity, v[i], l.velocity};
    } else if (std::abs(a[i]) > l.acceleration * slack) {
      first = LimitViolation{i, sample, LimitKind::kAcceleration, a[i], l.acceleration};
    } else if (std::abs(j[i]) > l.jerk * slack) {
      first = LimitViolation{i, sample, LimitKind::kJerk, j[i], l.jerk};
    }
  }
  return first;
}

std::optional<LimitViolation> LimitChecker::Check(const std::vector<JointVector>& samples) const {
  if (samples.empty()) return std::nullopt;
  LimitChecker c = *this;
  c.Reset(samples.front());
  for (const JointVector& q : samples) {
    if (auto v = c.Push(q)) return v;
  }
  // The arm holds the last sample: the stop must be within the limits too.
  for (int k = 0; k < 3; ++k) {
    if (auto v = c.Push(samples.back())) return v;
  }
  return std::nullopt;
}

}  // namespace brickkit
