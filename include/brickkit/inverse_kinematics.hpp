// Inverse kinematics of the chain, tuned for top-down grasps: damped least squares
// (Levenberg-Marquardt with error-dependent damping), joint limits enforced at every step, a
// null-space pull toward a posture, warm start from the current joints and seeded restarts.
// An unreachable pose is a status, not an exception; the returned q is always within limits.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>

#include "brickkit/kinematics.hpp"
#include "brickkit/panda.hpp"

namespace brickkit {

enum class IkStatus {
  kSolved,       // within both tolerances
  kUnreachable,  // no attempt reached the tolerances; q is the best attempt found
};

const char* ToString(IkStatus status);

struct IkResult {
  IkStatus status = IkStatus::kUnreachable;
  JointVector q = JointVector::Zero();  // rad, within the chain's limits
  double position_error = 0;            // m, |p_target - p(q)|
  double orientation_error = 0;         // rad, angle of R_target^T R(q) (modulo pi about the
                                        // TCP z when yaw_modulo_pi)
  int iterations = 0;                   // over all attempts
};

struct IkOptions {
  double position_tolerance = 1e-6;     // m
  double orientation_tolerance = 1e-6;  // rad
  int max_iterations = 40;              // per attempt
  int max_restarts = 50;                // attempts after the warm start
  // Null-space pull toward this posture (rad) with this gain (per iteration, 0..1).
  JointVector posture = JointVector(panda::kHomeQ.data());
  double posture_gain = 0.05;
  // The pull acts while the pose error (m and rad combined) is above this.
  double posture_cutoff = 1e-3;
  // Damping lambda = error_damping * |e|^2 + damping (Sugihara's error-dependent damping with
  // the floor w_n), e the pose error (m, rad).
  double error_damping = 0.1;
  double damping = 1e-4;
  // Largest joint step per iteration (rad).
  double max_step = 1.0;
  // The target is symmetric under a turn of pi about the TCP's z axis (a parallel gripper):
  // joint 7 is then free during the solve and finally shifted by a multiple of pi to the value
  // farthest from its limits. Needs the TCP z axis to be joint 7's axis (true for the Panda).
  bool yaw_modulo_pi = false;
  std::uint64_t seed = 1;  // for the restarts; the same seed gives the same result
};

// Solves X_BT(q) = X_BT_target from q_start. Throws InputError on non-finite input.
IkResult SolveIk(const Chain& chain, const Eigen::Isometry3d& X_BT_target,
                 const JointVector& q_start, const IkOptions& options = {});

// The top-down grasp pose: TCP at p_BT, its z axis pointing down (-z of B), its x axis at angle
// yaw (rad) from B's x axis, so the fingers close along the horizontal direction yaw + pi/2.
Eigen::Isometry3d TopDownPose(const Eigen::Vector3d& p_BT, double yaw);

// SolveIk for TopDownPose(p_BT, yaw) with yaw taken modulo pi (options.yaw_modulo_pi forced on).
IkResult SolveTopDownIk(const Chain& chain, const Eigen::Vector3d& p_BT, double yaw,
                        const JointVector& q_start, IkOptions options = {});

}  // namespace brickkit
