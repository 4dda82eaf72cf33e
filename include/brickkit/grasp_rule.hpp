// The Franka Hand's grasp success rule (franka::Gripper::grasp), without libfranka: a grasp
// succeeds only if the fingers stopped with width - epsilon_inner <= opening <= width +
// epsilon_outer and the force on the object did not exceed the requested force. A grasp on
// nothing closes the fingers fully and fails.
#pragma once

#include <string>

namespace brickkit {

struct GraspRequest {
  double width = 0;              // expected object width, m
  double speed = 0.1;            // closing speed, m/s
  double force = 20;             // grasp force, N
  double epsilon_inner = 0.005;  // accepted opening below width, m
  double epsilon_outer = 0.005;  // accepted opening above width, m
};

struct GraspOutcome {
  bool success = false;
  double opening = 0;  // where the fingers stopped, m
  double force = 0;    // force on the object, N
  std::string reason;  // why it failed; empty on success
};

// The rule. `opening`: measured finger opening when the fingers stopped (m); `force`: the force
// the fingers apply (N).
GraspOutcome EvaluateGrasp(const GraspRequest& request, double opening, double force);

// Throws InputError unless the request is one the hand accepts: 0 <= width <= max_width,
// 0 < speed <= max_speed, 0 < force <= max_force, epsilons >= 0, all finite.
void ValidateGraspRequest(const GraspRequest& request, double max_width = 0.08,
                          double max_speed = 0.2, double max_force = 70);

}  // namespace brickkit
