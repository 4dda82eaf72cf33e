#include "brickkit/camera_model.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "brickkit/errors.hpp"
#include "core/atomic_file.hpp"

namespace brickkit {

CameraModel CameraModel::FromFovy(int width, int height, double fovy_deg,
                                  const Eigen::Isometry3d& X_BC) {
  CameraModel c;
  c.width = width;
  c.height = height;
  c.fy = 0.5 * height / std::tan(0.5 * fovy_deg * M_PI / 180.0);
  c.fx = c.fy;
  // MuJoCo's frustum is symmetric about the centre of the viewport in GL's pixel-edge
  // coordinates (W/2, H/2); in OpenCV's convention pixel (0, 0)'s centre is at (0, 0), so the
  // principal point is half a pixel up and left of that. Measured on a render: a disc straight
  // below the camera has its centroid at (319.500, 239.500) in a 640 x 480 image.
  c.cx = 0.5 * (width - 1);
  c.cy = 0.5 * (height - 1);
  c.X_BC = X_BC;
  return c;
}

std::optional<Eigen::Vector2d> CameraModel::Project(const Eigen::Vector3d& p_B) const {
  const Eigen::Vector3d p_C = X_BC.inverse() * p_B;
  if (p_C.z() <= 1e-9) return std::nullopt;
  return Eigen::Vector2d(fx * p_C.x() / p_C.z() + cx, fy * p_C.y() / p_C.z() + cy);
}

Eigen::Vector3d CameraModel::PointAtDepth_B(double u, double v, double depth) const {
  return X_BC * Eigen::Vector3d((u - cx) / fx * depth, (v - cy) / fy * depth, depth);
}

Eigen::Vector3d CameraModel::RayDirection_B(double u, double v) const {
  const Eigen::Vector3d d_C((u - cx) / fx, (v - cy) / fy, 1.0);
  return (X_BC.linear() * d_C).normalized();
}

std::optional<Eigen::Vector3d> CameraModel::BackProjectToPlane(double u, double v,
                                                               double z_B) const {
  const Eigen::Vector3d d = RayDirection_B(u, v);
  const Eigen::Vector3d o = X_BC.translation();
  if (std::abs(d.z()) < 1e-12) return std::nullopt;
  const double t = (z_B - o.z()) / d.z();
  if (t <= 0) return std::nullopt;
  return o + t * d;
}

Eigen::Isometry3d OpticalLookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                                const Eigen::Vector3d& image_up_B) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d up = image_up_B.normalized();
  if (std::abs(up.dot(z)) > 0.99) up = z.unitOrthogonal();
  const Eigen::Vector3d y = (-(up - up.dot(z) * z)).normalized();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() << y.cross(z), y, z;
  X.translation() = eye;
  return X;
}

namespace {

double RequireNumber(const YAML::Node& root, const std::string& key, const std::string& path) {
  const YAML::Node n = root[key];
  ThrowUnless(n.IsDefined() && n.IsScalar(), path + ": missing or non-scalar field '" + key + "'");
  try {
    const double value = n.as<double>();
    ThrowUnless(std::isfinite(value), path + ":" + std::to_string(n.Mark().line + 1) + ": field '" +
                                          key + "' is not finite");
    return value;
  } catch (const YAML::BadConversion&) {
    throw InputError(path + ":" + std::to_string(n.Mark().line + 1) + ": field '" + key +
                     "' is not a number");
  }
}

}  // namespace

CameraModel LoadCameraModel(const std::string& path) {
  ThrowUnless(std::filesystem::is_regular_file(path), path + ": camera file not found");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw InputError(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  ThrowUnless(root.IsMap(), path + ": camera file must be a YAML mapping");
  CameraModel c;
  const double w = RequireNumber(root, "width", path);
  const double h = RequireNumber(root, "height", path);
  ThrowUnless(w >= 1 && h >= 1 && w == std::floor(w) && h == std::floor(h),
              path + ": width and height must be positive whole numbers");
  c.width = static_cast<int>(w);
  c.height = static_cast<int>(h);
  c.fx = RequireNumber(root, "fx", path);
  c.fy = RequireNumber(root, "fy", path);
  c.cx = RequireNumber(root, "cx", path);
  c.cy = RequireNumber(root, "cy", path);
  ThrowUnless(c.fx > 0 && c.fy > 0, path + ": fx and fy must be positive");
  const YAML::Node x = root["X_BC"];
  ThrowUnless(x.IsDefined() && x.IsSequence() && x.size() == 16,
              path + ": field 'X_BC' must be a list of 16 numbers (row-major 4x4)");
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) {
    try {
      m(i / 4, i % 4) = x[i].as<double>();
    } catch (const YAML::BadConversion&) {
      throw InputError(path + ":" + std::to_string(x[i].Mark().line + 1) + ": X_BC element " +
                       std::to_string(i) + " is not a number");
    }
  }
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  ThrowUnless((r * r.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
                  r.determinant() > 0 && m.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1)),
              path + ": X_BC is not a rigid transform");
  c.X_BC.matrix() = m;
  return c;
}

void SaveCameraModel(const CameraModel& c, const std::string& path) {
  std::ostringstream out;
  out << std::setprecision(17);
  out << "# brickkit camera: pinhole intrinsics (pixels) and X_BC, the optical frame\n"
      << "# (z forward, x right, y down) in the robot base frame, row-major.\n";
  out << "width: " << c.width << "\nheight: " << c.height << "\n";
  out << "fx: " << c.fx << "\nfy: " << c.fy << "\ncx: " << c.cx << "\ncy: " << c.cy << "\n";
  out << "X_BC: [";
  const Eigen::Matrix4d m = c.X_BC.matrix();
  for (int i = 0; i < 16; ++i) out << (i ? ", " : "") << m(i / 4, i % 4);
  out << "]\n";
  WriteFileAtomically(path, out.str());
}

}  // namespace brickkit
