// Camera calibration from images of a ChArUco board at known poses in the robot base frame B:
// the intrinsics (fx, fy, cx, cy; no distortion) and the camera pose X_BC.
//
// Each view is one image of the board with the board frame's pose X_BW (charuco_board.hpp).
// Every detected corner is then a known point in B, and the camera is fitted to all of them
// at once (one camera, fixed while the board moves between views). The intrinsics need views
// of the board at two or more orientations (e.g. flat and on wedges); with one orientation
// only, give known intrinsics and only X_BC is estimated.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "brickkit/camera_model.hpp"
#include "brickkit/charuco_board.hpp"

namespace brickkit {

struct CalibrationView {
  std::string name;                                        // the image file, for messages
  cv::Mat image;                                           // BGR or grey
  Eigen::Isometry3d X_BW = Eigen::Isometry3d::Identity();  // the board frame in B
};

struct CalibrationOptions {
  std::optional<CameraModel> intrinsics;  // known fx, fy, cx, cy: then only X_BC is estimated
  int min_corners = 8;                    // fewer corners found in a view is an InputError
};

struct ViewFit {
  std::string name;
  int corners = 0;
  double rms_px = 0;  // reprojection RMS of this view's corners under the joint camera
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();  // from this view alone (given K)
  BoardDetection detection;
};

struct CalibrationResult {
  CameraModel camera;  // width and height from the images
  bool intrinsics_estimated = false;
  double rms_px = 0;  // all corners of all views
  int corners = 0;
  std::vector<ViewFit> views;
  double view_spread_m = 0;    // largest distance of a single view's camera position from X_BC
  double view_spread_deg = 0;  // largest angle of a single view's camera rotation from X_BC
  // Standard deviations from the fit's covariance (zero when the intrinsics were given):
  // fx, fy, cx, cy (px); and X_CB's rotation vector (rad) and translation (m).
  std::array<double, 4> intrinsics_std{};
  std::array<double, 6> pose_std{};
};

// Throws InputError naming the view when an image is empty, its size differs from the first,
// the board is not found in it (fewer than min_corners corners), or the views cannot determine
// the intrinsics (fewer than 3 views, or the board at one orientation only) and none are given.
CalibrationResult Calibrate(const BoardSpec& board, const std::vector<CalibrationView>& views,
                            const CalibrationOptions& options = {});

// Distance (m) and angle (deg) between two poses.
double TranslationError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);
double RotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

// The pose of a board lying with its printed face up: the face's centre at X_BF, x along the
// board's columns, z out of the face. Returns X_BW (the board frame, z into the board).
Eigen::Isometry3d BoardFrameFromFace(const BoardSpec& board, const Eigen::Isometry3d& X_BF);

// A pose from a position and roll, pitch, yaw in degrees (R = Rz(yaw) Ry(pitch) Rx(roll)).
Eigen::Isometry3d PoseFromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy_deg);

}  // namespace brickkit

namespace brickkit {

// A views file (YAML), one entry per image, the image relative to the file's folder:
//   views:
//     - image: view_00.png
//       X_BW: [16 numbers, row-major]        # the board frame in B, or
//     - image: view_01.png
//       face: {xyz: [x, y, z], rpy_deg: [r, p, y]}  # the printed face's centre frame in B
//     - image: view_02.png                           # held by the gripper:
//       arm: {q: [7 joints, rad], mount: {xyz: [...], rpy_deg: [...]}}
// where mount is the face's centre frame in the TCP frame (panda_hand_tcp) and the board's
// pose is FK(q) * mount from `chain` (the URDF), as the controller computes it.
// Reads the images too. Throws InputError naming the file, line and field, or the image.
class Chain;
std::vector<CalibrationView> LoadCalibrationViews(const std::string& path, const BoardSpec& board,
                                                  const Chain* chain = nullptr);

// One entry of a views file: the board frame X_BW, or (with arm_q) the arm's joints and the
// face's mount on the TCP.
struct ViewRecord {
  std::string image;  // relative to the views file's folder
  Eigen::Isometry3d X_BW = Eigen::Isometry3d::Identity();
  std::optional<std::array<double, 7>> arm_q;
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
};

// Writes a views file whole or not at all.
void SaveCalibrationViews(const std::string& path, const std::vector<ViewRecord>& views);

}  // namespace brickkit
