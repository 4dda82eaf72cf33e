#include <cmath>
#include <string>

#include "brickkit/errors.hpp"
#include "brickkit/kinematics.hpp"

namespace brickkit {
namespace {

// Rotation by angle about a unit axis (Rodrigues), without Eigen's AngleAxis normalisation.
inline Eigen::Matrix3d AxisRotation(const Eigen::Vector3d& u, double angle) {
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  const double t = 1 - c;
  Eigen::Matrix3d R;
  R << t * u.x() * u.x() + c, t * u.x() * u.y() - s * u.z(), t * u.x() * u.z() + s * u.y(),
      t * u.x() * u.y() + s * u.z(), t * u.y() * u.y() + c, t * u.y() * u.z() - s * u.x(),
      t * u.x() * u.z() - s * u.y(), t * u.y() * u.z() + s * u.x(), t * u.z() * u.z() + c;
  return R;
}

}  // namespace

void CheckFinite(const JointVector& q, const char* what) {
  if (q.allFinite()) return;  // the message is built only on failure: no allocation here
  for (int i = 0; i < kChainDof; ++i) {
    if (!std::isfinite(q[i])) {
      throw InputError(std::string(what) + ": entry " + std::to_string(i) + " (joint " +
                       std::to_string(i + 1) + ") is not finite: " + std::to_string(q[i]));
    }
  }
}

void ForwardKinematics(const Chain& chain, const JointVector& q, Eigen::Isometry3d* X_BT,
                       Jacobian* J) {
  CheckFinite(q, "joint positions");
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, kChainDof> axis_B;
  std::array<Eigen::Vector3d, kChainDof> origin_B;
  for (int i = 0; i < kChainDof; ++i) {
    const Eigen::Isometry3d& X = chain.joint_origin(i);
    p += R * X.translation();
    R = R * X.linear();
    axis_B[i] = R * chain.joint_axis(i);
    origin_B[i] = p;
    const Eigen::Vector3d& u = chain.joint_axis(i);
    if (u.x() == 0 && u.y() == 0) {  // about z (every Panda joint): turn two columns
      const double c = std::cos(q[i]);
      const double s = u.z() > 0 ? std::sin(q[i]) : -std::sin(q[i]);
      const Eigen::Vector3d x = R.col(0);
      R.col(0) = c * x + s * R.col(1);
      R.col(1) = c * R.col(1) - s * x;
    } else {
      R = R * AxisRotation(u, q[i]);
    }
  }
  const Eigen::Isometry3d& X_tip = chain.tip_offset();
  p += R * X_tip.translation();
  R = R * X_tip.linear();
  X_BT->linear() = R;
  X_BT->translation() = p;
  X_BT->makeAffine();
  if (J != nullptr) {
    for (int i = 0; i < kChainDof; ++i) {
      J->block<3, 1>(0, i) = axis_B[i].cross(p - origin_B[i]);
      J->block<3, 1>(3, i) = axis_B[i];
    }
  }
}

Eigen::Isometry3d ForwardKinematics(const Chain& chain, const JointVector& q) {
  Eigen::Isometry3d X_BT;
  ForwardKinematics(chain, q, &X_BT, nullptr);
  return X_BT;
}

}  // namespace brickkit
