// The Panda's kinematic chain from its URDF: a const description (Chain) and free functions for
// forward kinematics and the geometric Jacobian. Fixed-size Eigen types, no heap allocation
// after the chain is built.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <map>
#include <string>

namespace brickkit {

// Number of moving joints the chain must have (the Panda's arm).
inline constexpr int kChainDof = 7;

using JointVector = Eigen::Matrix<double, kChainDof, 1>;
// Rows 0-2: linear velocity of the tip (m/s per rad/s); rows 3-5: angular velocity, both in the
// base frame.
using Jacobian = Eigen::Matrix<double, 6, kChainDof>;

// Limits of one joint: position (rad), velocity (rad/s), acceleration (rad/s^2), jerk (rad/s^3),
// effort (Nm).
struct JointLimits {
  double lower = 0;
  double upper = 0;
  double velocity = 0;
  double acceleration = 0;
  double jerk = 0;
  double effort = 0;
};

// Acceleration and jerk limits by joint name (the URDF has no field for them).
struct HigherOrderLimits {
  double acceleration = 0;
  double jerk = 0;
};
using HigherOrderLimitTable = std::map<std::string, HigherOrderLimits>;

// The Panda's table (panda.md, Franka control parameters) for panda_joint1..7.
HigherOrderLimitTable PandaHigherOrderLimits();

// A serial chain of revolute joints from a base link to a tip link. Const once built.
class Chain {
 public:
  // Parses a URDF file / string with urdfdom and extracts base..tip. Throws InputError naming the
  // file, a missing link, a joint without limits or a joint missing from `higher_order`.
  static Chain FromUrdfFile(const std::string& path, const std::string& base = "panda_link0",
                            const std::string& tip = "panda_hand_tcp",
                            const HigherOrderLimitTable& higher_order = PandaHigherOrderLimits());
  static Chain FromUrdfString(const std::string& xml, const std::string& base = "panda_link0",
                              const std::string& tip = "panda_hand_tcp",
                              const HigherOrderLimitTable& higher_order = PandaHigherOrderLimits(),
                              const std::string& source_name = "<string>");

  const std::string& base() const { return base_; }
  const std::string& tip() const { return tip_; }
  const std::array<std::string, kChainDof>& joint_names() const { return joint_names_; }
  const std::array<JointLimits, kChainDof>& limits() const { return limits_; }
  // Joint i's frame in the frame of joint i-1 after its rotation (joint 0: in the base).
  const Eigen::Isometry3d& joint_origin(int i) const { return origins_[i]; }
  // Joint i's axis (unit) in its own frame.
  const Eigen::Vector3d& joint_axis(int i) const { return axes_[i]; }
  // The tip in the frame of the last joint after its rotation.
  const Eigen::Isometry3d& tip_offset() const { return tip_offset_; }

  JointVector lower() const;
  JointVector upper() const;
  bool WithinLimits(const JointVector& q, double tolerance = 0) const;

 private:
  Chain() = default;
  std::string base_;
  std::string tip_;
  std::array<std::string, kChainDof> joint_names_;
  std::array<JointLimits, kChainDof> limits_;
  std::array<Eigen::Isometry3d, kChainDof> origins_;
  std::array<Eigen::Vector3d, kChainDof> axes_;
  Eigen::Isometry3d tip_offset_ = Eigen::Isometry3d::Identity();
};

// Throws InputError naming `what` unless every entry of q is finite.
void CheckFinite(const JointVector& q, const char* what);

// X_BT: the tip in the base frame at joint positions q (rad).
Eigen::Isometry3d ForwardKinematics(const Chain& chain, const JointVector& q);

// X_BT and the geometric Jacobian of the tip at q, in the base frame. No allocation.
void ForwardKinematics(const Chain& chain, const JointVector& q, Eigen::Isometry3d* X_BT,
                       Jacobian* J);

}  // namespace brickkit
