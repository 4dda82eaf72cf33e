#include "brickkit/inverse_kinematics.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "brickkit/errors.hpp"

namespace brickkit {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// Rotation vector of R (log map), accurate for small and large angles.
Eigen::Vector3d RotationVector(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond quat(R);
  Eigen::Vector3d v = quat.vec();
  double w = quat.w();
  if (w < 0) {
    v = -v;
    w = -w;
  }
  const double s = v.norm();
  if (s < 1e-12) return 2.0 * v;
  return v * (2.0 * std::atan2(s, w) / s);
}

// Pose error (position in m, rotation vector in rad, both in B) of the current pose to target.
Vector6d PoseError(const Eigen::Isometry3d& X_target, const Eigen::Isometry3d& X) {
  Vector6d e;
  e.head<3>() = X_target.translation() - X.translation();
  e.tail<3>() = RotationVector(X_target.linear() * X.linear().transpose());
  return e;
}

// Whether the TCP's z axis lies on joint 7's axis, so that turning joint 7 by pi turns the TCP
// by pi about its own z.
bool TcpOnLastAxis(const Chain& chain) {
  const Eigen::Isometry3d& X = chain.tip_offset();
  const Eigen::Vector3d axis = chain.joint_axis(kChainDof - 1);
  const Eigen::Vector3d tcp_z = X.linear().col(2);
  return std::abs(std::abs(tcp_z.dot(axis)) - 1) < 1e-12 &&
         X.translation().cross(axis).norm() < 1e-12;
}

// Shifts joint 7 by the multiple of pi that puts it farthest from its limits.
void CentreLastJoint(const Chain& chain, JointVector* q) {
  const JointLimits& l = chain.limits()[kChainDof - 1];
  const double centre = 0.5 * (l.lower + l.upper);
  const double k = std::round(((*q)[kChainDof - 1] - centre) / M_PI);
  (*q)[kChainDof - 1] -= k * M_PI;
}

struct Attempt {
  JointVector q;
  double position_error;
  double orientation_error;
  int iterations;
  bool solved;
};

// One damped-least-squares descent from q. Joint 7 is left unclamped when `free_last`.
Attempt Descend(const Chain& chain, const Eigen::Isometry3d& X_target, JointVector q,
                const IkOptions& o, bool free_last) {
  const JointVector lower = chain.lower();
  const JointVector upper = chain.upper();
  Eigen::Isometry3d X;
  Jacobian J;
  Attempt a{q, 0, 0, 0, false};
  for (int it = 0; it <= o.max_iterations; ++it) {
    ForwardKinematics(chain, q, &X, &J);
    const Vector6d e = PoseError(X_target, X);
    a.q = q;
    a.position_error = e.head<3>().norm();
    a.orientation_error = e.tail<3>().norm();
    a.iterations = it;
    if (a.position_error <= o.position_tolerance &&
        a.orientation_error <= o.orientation_tolerance) {
      a.solved = true;
      return a;
    }
    if (it == o.max_iterations) break;
    const double lambda = o.error_damping * e.squaredNorm() + o.damping;
    Matrix6d A = J * J.transpose();
    A.diagonal().array() += lambda;
    const Eigen::LLT<Matrix6d> llt(A);
    JointVector dq = J.transpose() * llt.solve(e);
    // The pull is off in the last, near-Newton iterations (its second-order effect on the task).
    if (o.posture_gain > 0 && e.squaredNorm() > o.posture_cutoff * o.posture_cutoff) {
      // Projected with (almost) no damping, so that the pull stays out of the task space
      // (the eigenvalues of J^T (J J^T + eps I)^-1 J stay in [0, 1] even when J is singular).
      Matrix6d A0 = J * J.transpose();
      A0.diagonal().array() += 1e-9;
      const JointVector v = o.posture_gain * (o.posture - q);
      dq += v - J.transpose() * Eigen::LLT<Matrix6d>(A0).solve(J * v);
    }
    const double largest = dq.cwiseAbs().maxCoeff();
    if (largest > o.max_step) dq *= o.max_step / largest;
    q += dq;
    for (int i = 0; i < kChainDof; ++i) {
      if (free_last && i == kChainDof - 1) continue;
      q[i] = std::clamp(q[i], lower[i], upper[i]);
    }
  }
  return a;
}

}  // namespace

const char* ToString(IkStatus status) {
  switch (status) {
    case IkStatus::kSolved:
      return "solved";
    case IkStatus::kUnreachable:
      return "unreachable";
  }
  return "?";
}

IkResult SolveIk(const Chain& chain, const Eigen::Isometry3d& X_BT_target,
                 const JointVector& q_start, const IkOptions& options) {
  CheckFinite(q_start, "IK start joints");
  CheckFinite(options.posture, "IK posture");
  ThrowUnless(X_BT_target.matrix().allFinite(), "IK target pose is not finite");
  ThrowUnless(options.max_iterations > 0 && options.max_restarts >= 0,
              "IK options: max_iterations must be positive and max_restarts non-negative");
  if (options.yaw_modulo_pi && !TcpOnLastAxis(chain))
    throw InputError("IK options: yaw_modulo_pi needs the tip " + chain.tip() +
                     " on joint 7's axis");
  const bool free_last = options.yaw_modulo_pi;
  const JointVector lower = chain.lower();
  const JointVector upper = chain.upper();

  IkResult result;
  result.position_error = std::numeric_limits<double>::infinity();
  result.orientation_error = std::numeric_limits<double>::infinity();
  std::mt19937_64 rng(options.seed);
  JointVector q0 = q_start.cwiseMax(lower).cwiseMin(upper);
  double best_cost = std::numeric_limits<double>::infinity();
  for (int attempt = 0; attempt <= options.max_restarts; ++attempt) {
    if (attempt > 0) {
      for (int i = 0; i < kChainDof; ++i) {
        q0[i] = std::uniform_real_distribution<double>(lower[i], upper[i])(rng);
      }
    }
    Attempt a = Descend(chain, X_BT_target, q0, options, free_last);
    result.iterations += a.iterations;
    if (free_last) CentreLastJoint(chain, &a.q);
    if (!chain.WithinLimits(a.q)) {  // joint 7 could not be centred into its range
      a.q = a.q.cwiseMax(lower).cwiseMin(upper);
      a.solved = false;
    }
    // Errors normalised by their tolerances, to keep the best of unsolved attempts.
    const double cost = a.position_error / options.position_tolerance +
                        a.orientation_error / options.orientation_tolerance;
    if (a.solved || cost < best_cost) {
      best_cost = cost;
      result.q = a.q;
      result.position_error = a.position_error;
      result.orientation_error = a.orientation_error;
    }
    if (a.solved) {
      result.status = IkStatus::kSolved;
      return result;
    }
  }
  // Report the errors of the returned q (after any clamping).
  Eigen::Isometry3d X = ForwardKinematics(chain, result.q);
  if (free_last) {
    // Compare modulo pi about the TCP z: either equivalent target counts.
    const Eigen::Isometry3d X_flipped =
        X_BT_target * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ());
    const double a1 = Eigen::AngleAxisd(X_BT_target.linear().transpose() * X.linear()).angle();
    const double a2 = Eigen::AngleAxisd(X_flipped.linear().transpose() * X.linear()).angle();
    result.orientation_error = std::min(a1, a2);
  } else {
    result.orientation_error =
        Eigen::AngleAxisd(X_BT_target.linear().transpose() * X.linear()).angle();
  }
  result.position_error = (X_BT_target.translation() - X.translation()).norm();
  result.status = IkStatus::kUnreachable;
  return result;
}

Eigen::Isometry3d TopDownPose(const Eigen::Vector3d& p_BT, double yaw) {
  ThrowUnless(p_BT.allFinite(), "top-down pose: position is not finite");
  ThrowUnless(std::isfinite(yaw), "top-down pose: yaw is not finite");
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = p_BT;
  X.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return X;
}

IkResult SolveTopDownIk(const Chain& chain, const Eigen::Vector3d& p_BT, double yaw,
                        const JointVector& q_start, IkOptions options) {
  options.yaw_modulo_pi = true;
  ThrowUnless(std::isfinite(yaw), "top-down IK: yaw is not finite");
  // One representative of yaw modulo pi, so that yaw and yaw + pi give the same joints; joint 7
  // is centred afterwards.
  const double canonical = yaw - M_PI * std::floor(yaw / M_PI + 0.5);
  return SolveIk(chain, TopDownPose(p_BT, canonical), q_start, options);
}

}  // namespace brickkit
