#include "brickkit/pick_motion.hpp"

#include <cmath>

#include "brickkit/errors.hpp"

namespace brickkit {

double PickPlan::duration() const {
  double t = 0;
  for (const auto& s : segments) t += s.trajectory.duration();
  return t;
}

namespace {

// Appends a joint move to the top-down pose (p, yaw); false with plan->failure set if there is
// no IK solution.
bool MoveTo(const Chain& chain, const std::string& phase, const Eigen::Vector3d& p, double yaw,
            const PickMotionOptions& o, JointVector* q, PickPlan* plan) {
  // Warm start from where the arm is, unless it is far from the working posture (a folded rest
  // posture): a solution near that would be a poor start for the straight moves that follow.
  const bool far = (*q - o.ik.posture).cwiseAbs().maxCoeff() > 1.0;
  const IkResult r = SolveTopDownIk(chain, p, yaw, far ? o.ik.posture : *q, o.ik);
  if (r.status != IkStatus::kSolved) {
    plan->failure = phase + ": no IK solution for the TCP at (" + std::to_string(p.x()) + ", " +
                    std::to_string(p.y()) + ", " + std::to_string(p.z()) + ")";
    return false;
  }
  plan->segments.push_back({phase, PlanJointMove(chain, *q, r.q, o.motion)});
  *q = r.q;
  return true;
}

bool Vertical(const Chain& chain, const std::string& phase, double dz, const PickMotionOptions& o,
              JointVector* q, PickPlan* plan) {
  TrajectorySegment segment{phase, {}};
  if (!PlanVerticalMove(chain, *q, dz, o.motion, &segment.trajectory)) {
    plan->failure = phase + ": the straight vertical move has no IK solution within the limits";
    return false;
  }
  *q = segment.trajectory.positions.back();
  plan->segments.push_back(std::move(segment));
  return true;
}

}  // namespace

PickPlan PlanPicks(const Chain& chain, const JointVector& q_start,
                   const std::vector<PickTarget>& picks, const PickMotionOptions& o) {
  CheckFinite(q_start, "pick start joints");
  CheckFinite(o.home, "pick home joints");
  ThrowUnless(o.bin_B.allFinite() && std::isfinite(o.bin_yaw) && std::isfinite(o.hover_z) &&
                  std::isfinite(o.bin_release_z),
              "pick options: the bin pose and heights must be finite");
  for (const auto& p : picks) {
    ThrowUnless(p.grasp_B.allFinite() && std::isfinite(p.yaw),
                "pick target: the grasp position and yaw must be finite");
    ThrowUnless(o.hover_z > p.grasp_B.z(), "pick options: hover_z " + std::to_string(o.hover_z) +
                                               " m must be above the grasp height " +
                                               std::to_string(p.grasp_B.z()) + " m");
  }
  PickPlan plan;
  JointVector q = q_start;
  for (const auto& pick : picks) {
    const Eigen::Vector3d hover(pick.grasp_B.x(), pick.grasp_B.y(), o.hover_z);
    const Eigen::Vector3d release(o.bin_B.x(), o.bin_B.y(), o.bin_release_z);
    const bool ok = MoveTo(chain, "approach", hover, pick.yaw, o, &q, &plan) &&
                    Vertical(chain, "descend", pick.grasp_B.z() - o.hover_z, o, &q, &plan) &&
                    Vertical(chain, "lift", o.hover_z - pick.grasp_B.z(), o, &q, &plan) &&
                    MoveTo(chain, "transfer", release, o.bin_yaw, o, &q, &plan);
    if (!ok) {
      plan.segments.clear();
      return plan;
    }
  }
  plan.segments.push_back({"home", PlanJointMove(chain, q, o.home, o.motion)});
  return plan;
}

}  // namespace brickkit
