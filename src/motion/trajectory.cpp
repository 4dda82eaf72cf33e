#include "brickkit/trajectory.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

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

// A straight TCP line as a joint path: q at every millimetre of it (exact IK from the point
// before), and its first three derivatives by the path length, by finite differences. The joint
// stream of a timing s(t) then follows without IK: velocity q' s', acceleration
// q' s'' + q'' s'^2, jerk q' s''' + 3 q'' s' s'' + q''' s'^3 (primes on s: time derivatives).
class JointPath {
 public:
  // False if a point of the line has no IK solution.
  bool Build(const Chain& chain, const JointVector& q0, const Eigen::Isometry3d& X0,
             const Eigen::Vector3d& delta, const IkOptions& ik) {
    const double h = delta.norm();
    const int n = std::max(8, static_cast<int>(std::ceil(h / 0.001)));
    step_ = h / n;
    q_.assign(n + 1, q0);
    for (int k = 1; k <= n; ++k) {
      Eigen::Isometry3d X = X0;
      X.translation() += delta * (double(k) / n);
      const IkResult r = SolveIk(chain, X, q_[k - 1], ik);
      if (r.status != IkStatus::kSolved) return false;
      q_[k] = r.q;
    }
    d1_ = Differentiate(q_);
    d2_ = Differentiate(d1_);
    d3_ = Differentiate(d2_);
    return true;
  }

  // The largest joint velocity, acceleration or jerk along the profile, as a fraction of its
  // limit.
  double PeakRatio(const DoubleSProfile& profile, const std::array<JointLimits, kChainDof>& limits,
                   double sample_period) const {
    double worst = 0;
    const double T = profile.duration();
    const int m = std::max(2, static_cast<int>(std::ceil(T / sample_period)));
    constexpr double kDt = 1e-6;  // s, to difference the profile's acceleration into its jerk
    for (int k = 0; k <= m; ++k) {
      const double t = T * k / m;
      double s, sd, sdd, s_next, sd_next, sdd_next;
      profile.Evaluate(t, &s, &sd, &sdd);
      profile.Evaluate(std::min(T, t + kDt), &s_next, &sd_next, &sdd_next);
      const double sddd = (sdd_next - sdd) / kDt;
      const double x = std::clamp(s / step_, 0.0, double(q_.size() - 1));
      const int i = std::min(static_cast<int>(x), static_cast<int>(q_.size()) - 2);
      const double f = x - i;
      for (int j = 0; j < kChainDof; ++j) {
        const double d1 = (1 - f) * d1_[i][j] + f * d1_[i + 1][j];
        const double d2 = (1 - f) * d2_[i][j] + f * d2_[i + 1][j];
        const double d3 = (1 - f) * d3_[i][j] + f * d3_[i + 1][j];
        worst = std::max(
            {worst, std::abs(d1 * sd) / limits[j].velocity,
             std::abs(d1 * sdd + d2 * sd * sd) / limits[j].acceleration,
             std::abs(d1 * sddd + 3 * d2 * sd * sdd + d3 * sd * sd * sd) / limits[j].jerk});
      }
    }
    return worst;
  }

 private:
  std::vector<JointVector> Differentiate(const std::vector<JointVector>& f) const {
    const size_t n = f.size();
    std::vector<JointVector> d(n);
    for (size_t k = 1; k + 1 < n; ++k) d[k] = (f[k + 1] - f[k - 1]) / (2 * step_);
    d[0] = (-3 * f[0] + 4 * f[1] - f[2]) / (2 * step_);
    d[n - 1] = (3 * f[n - 1] - 4 * f[n - 2] + f[n - 3]) / (2 * step_);
    return d;
  }

  double step_ = 0;
  std::vector<JointVector> q_, d1_, d2_, d3_;
};

// The fastest Cartesian double-S profile (velocity, acceleration and jerk within the caps given
// in *v, *a, *j) whose joint stream the path predicts within `ratio` of every joint limit.
// Velocity and acceleration bind in different places (near the base the path bends, and the
// q'' s'^2 term dominates), so slowing all three by one factor wastes time: for each cruise
// velocity, bisect on the acceleration (jerk scaled with it) and keep the shortest move.
void FastestProfile(const JointPath& path, const std::array<JointLimits, kChainDof>& limits,
                    double h, double ratio, double* v, double* a, double* j) {
  constexpr double kSamplePeriod = 0.004;  // s
  const double v_cap = *v, a_cap = *a, j_cap = *j;
  auto profile = [&](double vk, double lambda) {
    return DoubleSProfile(h, vk, a_cap * lambda, j_cap * std::pow(lambda, 1.5));
  };
  double best = std::numeric_limits<double>::infinity();
  for (double vk = v_cap; vk > 0.02 * v_cap; vk *= 0.85) {
    auto fits = [&](double lambda) {
      return path.PeakRatio(profile(vk, lambda), limits, kSamplePeriod) <= ratio;
    };
    double lo = 0, hi = 1;
    if (fits(1)) {
      lo = 1;
    } else {
      for (int k = 0; k < 9; ++k) {
        const double mid = 0.5 * (lo + hi);
        (fits(mid) ? lo : hi) = mid;
      }
    }
    if (lo <= 0) continue;
    const double d = profile(vk, lo).duration();
    if (d > 1.25 * best) break;  // slower cruise only gets slower from here
    if (d < best) {
      best = d;
      *v = vk;
      *a = a_cap * lo;
      *j = j_cap * std::pow(lo, 1.5);
    }
  }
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
  // Start from the fastest profile the path predicts within the limits (a little inside the
  // margin: the prediction interpolates the path); the 1 kHz stream below is the check.
  JointPath path;
  if (!path.Build(chain, q0, X0, delta, exact)) return false;
  FastestProfile(path, chain.limits(), h, 0.97 * options.limit_margin, &v, &a, &j);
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
