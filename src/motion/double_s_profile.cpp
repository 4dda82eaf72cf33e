#include <algorithm>
#include <cmath>

#include "brickkit/errors.hpp"
#include "brickkit/trajectory.hpp"

namespace brickkit {

// Rest-to-rest double-S (Biagiotti and Melchiorri's notation): jerk phases of Tj, acceleration
// phase Ta, cruise Tv, deceleration Td = Ta.
DoubleSProfile::DoubleSProfile(double distance, double velocity, double acceleration, double jerk)
    : distance_(distance), jerk_(jerk) {
  ThrowUnless(std::isfinite(distance) && distance >= 0, "double-S: distance must be >= 0");
  ThrowUnless(velocity > 0 && acceleration > 0 && jerk > 0 && std::isfinite(velocity) &&
                  std::isfinite(acceleration) && std::isfinite(jerk),
              "double-S: limits must be positive and finite");
  const double h = distance;
  if (h > 0) {
    // Acceleration phase that reaches the cruise velocity.
    if (velocity * jerk >= acceleration * acceleration) {
      tj_ = acceleration / jerk;
      ta_ = tj_ + velocity / acceleration;
    } else {
      tj_ = std::sqrt(velocity / jerk);
      ta_ = 2 * tj_;
    }
    tv_ = h / velocity - ta_;
    if (tv_ < 0) {  // too short to cruise
      tv_ = 0;
      tj_ = acceleration / jerk;
      ta_ = 0.5 * (tj_ + std::sqrt(tj_ * tj_ + 4 * h / acceleration));
      if (ta_ < 2 * tj_) {  // too short to reach the acceleration limit
        tj_ = std::cbrt(h / (2 * jerk));
        ta_ = 2 * tj_;
      }
    }
  }
  duration_ = 2 * ta_ + tv_;
  const double durations[7] = {tj_, ta_ - 2 * tj_, tj_, tv_, tj_, ta_ - 2 * tj_, tj_};
  const double jerks[7] = {jerk, 0, -jerk, 0, -jerk, 0, jerk};
  double s = 0, v = 0, a = 0, t = 0;
  for (int k = 0; k < 7; ++k) {
    boundaries_[k] = t;
    start_s_[k] = s;
    start_v_[k] = v;
    start_a_[k] = a;
    phase_jerk_[k] = jerks[k];
    const double d = std::max(0.0, durations[k]);
    s += v * d + a * d * d / 2 + jerks[k] * d * d * d / 6;
    v += a * d + jerks[k] * d * d / 2;
    a += jerks[k] * d;
    t += d;
  }
  boundaries_[7] = t;
}

void DoubleSProfile::Evaluate(double t, double* s, double* v, double* a) const {
  if (duration_ <= 0 || t >= duration_) {
    *s = distance_;
    if (v) *v = 0;
    if (a) *a = 0;
    return;
  }
  t = std::max(t, 0.0);
  int k = 6;
  while (k > 0 && t < boundaries_[k]) --k;
  const double d = t - boundaries_[k];
  const double j = phase_jerk_[k];
  if (t > 0.5 * duration_) {
    // Evaluate the second half by symmetry, s(t) = h - s(T - t), to end exactly at h at rest.
    double s_mirror, v_mirror, a_mirror;
    Evaluate(duration_ - t, &s_mirror, &v_mirror, &a_mirror);
    *s = distance_ - s_mirror;
    if (v) *v = v_mirror;
    if (a) *a = -a_mirror;
    return;
  }
  *s = start_s_[k] + start_v_[k] * d + start_a_[k] * d * d / 2 + j * d * d * d / 6;
  if (v) *v = start_v_[k] + start_a_[k] * d + j * d * d / 2;
  if (a) *a = start_a_[k] + j * d;
}

}  // namespace brickkit
