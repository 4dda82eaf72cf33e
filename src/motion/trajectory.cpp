#include "brickkit/trajectory.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "brickkit/errors.hpp"
#include "brickkit/inverse_kinematics.hpp"
#include "brickkit/limit_checker.hpp"
#include "brickkit/panda.hpp"

namespace brickkit {
namespace {

// Cartesian limits of the Panda's TCP translation (panda.md).
constexpr double kCartesianAcceleration = 13.0;  // m/s^2
constexpr double kCartesianJerk = 6500.0;        // m/s^3

void CheckOptions(const MotionOptions& o) {
  ThrowUnless(
      std::isfinite(o.speed_scale) && o.speed_scale > 0 && o.speed_scale <= 1,
      "motion options: speed_scale must be in (0, 1], got " + std::to_string(o.speed_scale));
  ThrowUnless(o.limit_margin > 0 && o.limit_margin <= 1,
              "motion options: limit_margin must be in (0, 1]");
}

double TcpSpeedCap(const MotionOptions& o) {
  return (o.cobot ? panda::kCobotTcpSpeed : panda::kMaxTcpSpeed) * o.speed_scale * o.limit_margin;
}

// Samples profile(t) -> q at 1 kHz, the last sample at rest at the end.
template <typename F>
JointTrajectory Sample(double duration, F&& q_of_t) {
  JointTrajectory out;
  const int n = static_cast<int>(std::ceil(duration / kControlPeriod - 1e-9));
  out.positions.reserve(n + 1);
  for (int k = 0; k <= n; ++k)
    out.positions.push_back(q_of_t(std::min(k * kControlPeriod, duration)));
  return out;
}

}  // namespace

JointTrajectory PlanJointMove(const Chain& chain, const JointVector& q0, const JointVector& q1,
                              const MotionOptions& options) {
  CheckOptions(options);
  CheckFinite(q0, "joint move start");
  CheckFinite(q1, "joint move goal");
  ThrowUnless(chain.WithinLimits(q0, 1e-9), "joint move start is outside the joint limits");
  ThrowUnless(chain.WithinLimits(q1, 1e-9), "joint move goal is outside the joint limits");
  const JointVector delta = q1 - q0;
  const double s = options.speed_scale;
  const double m = options.limit_margin;
  // Each joint's own time-optimal profile; the move takes the slowest one's time T.
  std::array<double, kChainDof> v, a, j;
  double duration = 0;
  for (int i = 0; i < kChainDof; ++i) {
    const JointLimits& l = chain.limits()[i];
    v[i] = m * s * l.velocity;
    a[i] = m * s * s * l.acceleration;
    j[i] = m * s * s * s * l.jerk;
    duration = std::max(duration, DoubleSProfile(std::abs(delta[i]), v[i], a[i], j[i]).duration());
  }
  if (duration == 0) {
    JointTrajectory out;
    out.positions = {q0};
    return out;
  }
  auto profiles = [&](double time_stretch) {
    // The faster joints cruise slower so that every joint arrives at T (synchronised); the
    // duration decreases monotonically with the cruise velocity, so bisect on it.
    std::vector<DoubleSProfile> out;
    const double r = time_stretch;
    const double target = duration * r;
    for (int i = 0; i < kChainDof; ++i) {
      const double h = std::abs(delta[i]);
      const double ai = a[i] / (r * r), ji = j[i] / (r * r * r);
      double lo = 0, hi = v[i] / r;
      if (h > 0 && DoubleSProfile(h, hi, ai, ji).duration() < target) {
        for (int k = 0; k < 60; ++k) {
          const double mid = 0.5 * (lo + hi);
          (DoubleSProfile(h, mid, ai, ji).duration() > target ? lo : hi) = mid;
        }
      }
      out.emplace_back(h, hi, ai, ji);
    }
    return out;
  };
  auto sample = [&](const std::vector<DoubleSProfile>& p, double T) {
    return Sample(T, [&](double t) {
      JointVector q;
      for (int i = 0; i < kChainDof; ++i) {
        double d;
        p[i].Evaluate(t, &d);
        q[i] = q0[i] + (delta[i] < 0 ? -d : d);
      }
      return q;
    });
  };
  double stretch = 1;
  JointTrajectory out;
  for (int attempt = 0; attempt < 6; ++attempt) {
    const auto p = profiles(stretch);
    double T = 0;
    for (const auto& pi : p) T = std::max(T, pi.duration());
    out = sample(p, T);
    out.positions.back() = q1;  // exact end (the profiles end there to rounding)
    // The TCP speed cap: a uniform time stretch divides the TCP speed by the same factor.
    double tcp = 0;
    Eigen::Vector3d previous = ForwardKinematics(chain, out.positions.front()).translation();
    for (size_t k = 1; k < out.positions.size(); ++k) {
      const Eigen::Vector3d p_k = ForwardKinematics(chain, out.positions[k]).translation();
      tcp = std::max(tcp, (p_k - previous).norm() / kControlPeriod);
      previous = p_k;
    }
    const double cap = TcpSpeedCap(options);
    if (tcp <= cap) break;
    stretch *= 1.01 * tcp / cap;
  }
  return out;
}

bool PlanVerticalMove(const Chain& chain, const JointVector& q0, double dz,
                      const MotionOptions& options, JointTrajectory* out) {
  ThrowUnless(std::isfinite(dz), "vertical move: dz is not finite");
  return PlanStraightMove(chain, q0, Eigen::Vector3d(0, 0, dz), options, out);
}

bool PlanStraightMove(const Chain& chain, const JointVector& q0, const Eigen::Vector3d& delta,
                      const MotionOptions& options, JointTrajectory* out) {
  CheckOptions(options);
  CheckFinite(q0, "straight move start");
  ThrowUnless(delta.allFinite(), "straight move: the displacement is not finite");
  ThrowUnless(chain.WithinLimits(q0, 1e-9), "straight move start is outside the joint limits");
  out->positions.clear();
  const Eigen::Isometry3d X0 = ForwardKinematics(chain, q0);
  const double h = delta.norm();
  if (h == 0) {
    out->positions = {q0};
    return true;
  }
  const Eigen::Vector3d direction = delta / h;
  // Exact per-sample IK: Newton steps from the previous sample, no posture pull, so that the
  // stream is smooth to rounding.
  IkOptions exact;
  exact.position_tolerance = 1e-12;
  exact.orientation_tolerance = 1e-12;
  exact.posture_gain = 0;
  exact.damping = 1e-12;
  exact.max_iterations = 30;
  exact.max_restarts = 0;
  const LimitChecker checker(chain.limits());
  const double s = options.speed_scale * options.limit_margin;
  double v = TcpSpeedCap(options);
  double a = kCartesianAcceleration * s * s;
  double j = kCartesianJerk * s * s * s;
  for (int attempt = 0; attempt < 12; ++attempt) {
    const DoubleSProfile profile(h, v, a, j);
    JointTrajectory trajectory;
    JointVector q = q0;
    const int n = static_cast<int>(std::ceil(profile.duration() / kControlPeriod - 1e-9));
    trajectory.positions.reserve(n + 1);
    for (int k = 0; k <= n; ++k) {
      double d;
      profile.Evaluate(std::min(k * kControlPeriod, profile.duration()), &d);
      Eigen::Isometry3d X = X0;
      X.translation() += direction * d;
      const IkResult r = SolveIk(chain, X, q, exact);
      if (r.status != IkStatus::kSolved) return false;
      q = r.q;
      trajectory.positions.push_back(q);
    }
    if (!checker.Check(trajectory.positions)) {
      *out = std::move(trajectory);
      return true;
    }
    // Slow down each bound that the joint stream broke: joint velocity follows the Cartesian
    // velocity, joint acceleration mostly the Cartesian acceleration, jerk the jerk.
    LimitChecker probe(chain.limits());
    probe.Reset(trajectory.positions.front());
    for (const auto& p : trajectory.positions) probe.Push(p);
    const double margin = options.limit_margin;
    const double rv = probe.peak_velocity_ratio().maxCoeff() / margin;
    const double ra = probe.peak_acceleration_ratio().maxCoeff() / margin;
    const double rj = probe.peak_jerk_ratio().maxCoeff() / margin;
    if (rv > 1) v /= 1.02 * rv;
    if (ra > 1) a /= 1.02 * ra;
    if (rj > 1) j /= 1.02 * rj;
    if (rv <= 1 && ra <= 1 && rj <= 1) {  // broke only by rounding at a bound: slow everything
      v /= 1.02;
      a /= 1.02;
      j /= 1.02;
    }
  }
  return false;
}

}  // namespace brickkit
