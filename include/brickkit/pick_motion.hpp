// The course project's pick motion as a list of 1 kHz trajectory segments: from the start
// joints to the hover plane above the brick at the grasp yaw, straight down, (grasp), straight
// up, across the hover plane to above the bin, (release); the next pick starts there; home at
// the end. Gripper actions happen between segments and are not part of the plan.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "brickkit/inverse_kinematics.hpp"
#include "brickkit/kinematics.hpp"
#include "brickkit/trajectory.hpp"

namespace brickkit {

// One brick to pick: the TCP position at the grasp (B frame, m) and the grasp yaw (rad, modulo
// pi; the TCP x axis, see TopDownPose).
struct PickTarget {
  Eigen::Vector3d grasp_B = Eigen::Vector3d::Zero();
  double yaw = 0;
};

struct PickMotionOptions {
  double hover_z = 0.20;        // m, the plane the TCP crosses between bricks and the bin
  double bin_release_z = 0.20;  // m, TCP height of the release above the bin
  Eigen::Vector3d bin_B = Eigen::Vector3d(0.5, -0.3, 0);  // m, bin centre (x, y used)
  double bin_yaw = 0;                                     // rad, TCP yaw at the release
  JointVector home = JointVector(panda::kHomeQ.data());
  MotionOptions motion;
  IkOptions ik;
};

struct PickPlan {
  std::vector<TrajectorySegment> segments;  // empty if the plan failed
  std::string failure;                      // why, when it failed (an unreachable pose, ...)
  bool ok() const { return failure.empty(); }
  double duration() const;  // s, sum of the segments
};

// Plans the picks in order from q_start and returns home at the end. An unreachable brick or bin
// is a failure in the plan, not an exception; bad input (non-finite, heights) is InputError.
PickPlan PlanPicks(const Chain& chain, const JointVector& q_start,
                   const std::vector<PickTarget>& picks, const PickMotionOptions& options = {});

}  // namespace brickkit
