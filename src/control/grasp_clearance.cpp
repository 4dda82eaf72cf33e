#include "control/grasp_clearance.hpp"

#include <algorithm>
#include <cmath>

namespace brickkit {

namespace {

// The height in B of the surface the depth image shows through the pixel over (x, y, 0).
std::optional<double> SurfaceZ(const Frame& frame, const Eigen::Vector2d& xy) {
  const CameraModel& c = frame.camera;
  const auto uv = c.Project(Eigen::Vector3d(xy.x(), xy.y(), 0.0));
  if (!uv) return std::nullopt;
  const int u = static_cast<int>(std::lround(uv->x()));
  const int v = static_cast<int>(std::lround(uv->y()));
  if (u < 0 || v < 0 || u >= frame.depth.cols || v >= frame.depth.rows) return std::nullopt;
  const double d = frame.depth.at<float>(v, u);
  if (!(d > 0)) return std::nullopt;
  // The surface seen through that pixel, back along the ray to its depth.
  return c.PointAtDepth_B(u, v, d).z();
}

constexpr double kStep = 0.0015;    // m, about a pixel here
constexpr double kOwnEdge = 0.004;  // m

}  // namespace

std::optional<double> HighestUnderPads(const Frame& frame, const Eigen::Vector2d& centre,
                                       double yaw, double opening, const FingerFootprint& pads) {
  if (frame.depth.empty()) return std::nullopt;
  const Eigen::Vector2d along(std::cos(yaw), std::sin(yaw));  // the pads' length
  const Eigen::Vector2d across(-along.y(), along.x());        // the closing direction
  const double half_length = 0.5 * pads.pad_length + pads.margin;
  const double inner = std::max(0.0, 0.5 * opening - pads.margin);
  const double outer = 0.5 * opening + pads.pad_thickness + pads.margin;
  std::optional<double> highest;
  for (double side : {-1.0, 1.0})
    for (double s = inner; s <= outer + 1e-9; s += kStep)
      for (double a = -half_length; a <= half_length + 1e-9; a += kStep)
        if (const auto z = SurfaceZ(frame, centre + side * s * across + a * along))
          highest = std::max(highest.value_or(*z), *z);
  return highest;
}

std::optional<double> HighestWithin(const Frame& frame, const Eigen::Vector2d& centre,
                                    double radius) {
  if (frame.depth.empty()) return std::nullopt;
  std::optional<double> highest;
  for (double y = -radius; y <= radius + 1e-9; y += kStep)
    for (double x = -radius; x <= radius + 1e-9; x += kStep)
      if (x * x + y * y <= radius * radius)
        if (const auto z = SurfaceZ(frame, centre + Eigen::Vector2d(x, y)))
          highest = std::max(highest.value_or(*z), *z);
  return highest;
}

std::optional<double> ShovedAhead(const Frame& frame, const Eigen::Vector2d& front,
                                  const Eigen::Vector2d& dir, double half_width, double gap,
                                  double above, double limit) {
  if (frame.depth.empty()) return std::nullopt;
  const Eigen::Vector2d across(-dir.y(), dir.x());
  double far = 0;
  for (double s = 0; s <= limit && s - far <= gap; s += kStep) {
    for (double t = -half_width; t <= half_width + 1e-9; t += kStep) {
      const auto z = SurfaceZ(frame, front + s * dir + t * across);
      if (z && *z > above) {
        far = s;
        break;
      }
    }
  }
  // Within a few millimetres of `front` it is the pushed brick's own edge (its measured size
  // errs by about a millimetre): a brick ahead is at least 7.8 mm long.
  return far < kOwnEdge ? 0.0 : far;
}

}  // namespace brickkit
