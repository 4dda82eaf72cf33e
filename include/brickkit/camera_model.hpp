// A pinhole camera: intrinsics and its pose in the robot base frame B.
// Optical convention: z forward, x right, y down; pixel (0,0) is the top-left corner, and a
// point p_C projects to u = fx x/z + cx, v = fy y/z + cy.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>

namespace brickkit {

struct CameraModel {
  int width = 640;                                         // image width, pixels
  int height = 480;                                        // image height, pixels
  double fx = 0, fy = 0, cx = 0, cy = 0;                   // intrinsics, pixels
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();  // camera (optical) in base frame

  // Intrinsics of a MuJoCo camera: square pixels from the vertical field of view (degrees),
  // principal point at the image centre, ((W - 1)/2, (H - 1)/2) in pixel-centre coordinates.
  static CameraModel FromFovy(int width, int height, double fovy_deg,
                              const Eigen::Isometry3d& X_BC);

  // Pixel of a point in B; nullopt when it is behind the camera.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& p_B) const;

  // The point in B where the ray through pixel (u, v) meets the horizontal plane z = z_B;
  // nullopt when the ray is parallel to the plane or meets it behind the camera.
  std::optional<Eigen::Vector3d> BackProjectToPlane(double u, double v, double z_B) const;

  // Unit direction, in B, of the ray through pixel (u, v).
  Eigen::Vector3d RayDirection_B(double u, double v) const;

  // The point in B seen at pixel (u, v) when a depth image gives `depth` there: the distance
  // along the optical axis (z in the camera frame), m.
  Eigen::Vector3d PointAtDepth_B(double u, double v, double depth) const;
};

// The optical frame of a camera at `eye` looking at `target`, with the image's up direction
// (-y) as close to `image_up_B` as possible.
Eigen::Isometry3d OpticalLookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                                const Eigen::Vector3d& image_up_B);

// The camera file that `render --camera-out` writes and `detect --camera` reads (YAML:
// width, height, fx, fy, cx, cy, X_BC as 16 numbers row-major). Load throws InputError naming
// the file and field; Save writes the whole file or nothing.
CameraModel LoadCameraModel(const std::string& path);
void SaveCameraModel(const CameraModel& camera, const std::string& path);

}  // namespace brickkit
