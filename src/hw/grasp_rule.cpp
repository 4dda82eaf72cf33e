#include "brickkit/grasp_rule.hpp"

#include <cmath>
#include <sstream>

#include "brickkit/errors.hpp"

namespace brickkit {

GraspOutcome EvaluateGrasp(const GraspRequest& request, double opening, double force) {
  GraspOutcome o;
  o.opening = opening;
  o.force = force;
  const double lo = request.width - request.epsilon_inner;
  const double hi = request.width + request.epsilon_outer;
  std::ostringstream why;
  if (!(std::isfinite(opening) && std::isfinite(force))) {
    why << "no finite measurement";
  } else if (opening < lo) {
    why << "fingers stopped at " << opening * 1e3 << " mm, below " << lo * 1e3
        << " mm (width - epsilon_inner): nothing or a smaller object between them";
  } else if (opening > hi) {
    why << "fingers stopped at " << opening * 1e3 << " mm, above " << hi * 1e3
        << " mm (width + epsilon_outer): a larger object";
  } else if (force > request.force * (1 + 1e-9)) {
    why << "grasp force " << force << " N exceeds the requested " << request.force << " N";
  }
  o.reason = why.str();
  o.success = o.reason.empty();
  return o;
}

void ValidateGraspRequest(const GraspRequest& r, double max_width, double max_speed,
                          double max_force) {
  auto finite = [](double x) { return std::isfinite(x); };
  ThrowUnless(finite(r.width) && r.width >= 0 && r.width <= max_width,
              "grasp: width " + std::to_string(r.width) + " m is outside [0, " +
                  std::to_string(max_width) + "] m");
  ThrowUnless(finite(r.speed) && r.speed > 0 && r.speed <= max_speed,
              "grasp: speed " + std::to_string(r.speed) + " m/s is outside (0, " +
                  std::to_string(max_speed) + "] m/s");
  ThrowUnless(finite(r.force) && r.force > 0 && r.force <= max_force,
              "grasp: force " + std::to_string(r.force) + " N is outside (0, " +
                  std::to_string(max_force) + "] N");
  ThrowUnless(finite(r.epsilon_inner) && finite(r.epsilon_outer) && r.epsilon_inner >= 0 &&
                  r.epsilon_outer >= 0,
              "grasp: epsilon_inner and epsilon_outer must be finite and >= 0 m");
}

}  // namespace brickkit
