#include "brickkit/calibration.hpp"

#include <opencv2/calib3d.hpp>

#include "brickkit/errors.hpp"

namespace brickkit {

namespace {

constexpr int kNoDistortion =
    cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_FIX_K1 | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3;

cv::Matx33d CameraMatrix(const CameraModel& c) { return {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1}; }

// X_CA (A: the frame the object points are in) from OpenCV's rvec, tvec.
Eigen::Isometry3d PoseFromRvecTvec(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r(i, j) = R.at<double>(i, j);
    t[i] = tvec.at<double>(i);
  }
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = r;
  X.translation() = t;
  return X;
}

cv::Point3f ToCv(const Eigen::Vector3d& p) {
  return {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
}

// Views whose boards are not all parallel: the normals of the board planes span more than 5 deg.
bool SeveralOrientations(const std::vector<CalibrationView>& views) {
  const Eigen::Vector3d n0 = views[0].X_BW.linear().col(2);
  for (const CalibrationView& v : views)
    if (std::abs(n0.dot(v.X_BW.linear().col(2))) < std::cos(5.0 * M_PI / 180.0)) return true;
  return false;
}

}  // namespace

double TranslationError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm();
}

double RotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180.0 / M_PI;
}

Eigen::Isometry3d BoardFrameFromFace(const BoardSpec& board, const Eigen::Isometry3d& X_BF) {
  // W: origin at the top-left corner of the face, x along the columns, y down the rows
  // (towards -y of F), z into the board.
  Eigen::Isometry3d X_FW = Eigen::Isometry3d::Identity();
  X_FW.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  X_FW.translation() = Eigen::Vector3d(-0.5 * board.width(), 0.5 * board.height(), 0);
  return X_BF * X_FW;
}

Eigen::Isometry3d PoseFromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy_deg) {
  const Eigen::Vector3d r = rpy_deg * M_PI / 180.0;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(r.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(r.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(r.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = xyz;
  return X;
}

CalibrationResult Calibrate(const BoardSpec& board, const std::vector<CalibrationView>& views,
                            const CalibrationOptions& options) {
  ThrowUnless(!views.empty(), "calibrate: no views");
  CalibrationResult result;
  const cv::Size size = views[0].image.size();
  result.camera.width = size.width;
  result.camera.height = size.height;

  // Corners of every view: in the board frame (for the intrinsics) and in B (for the pose).
  std::vector<std::vector<cv::Point3f>> object_W;
  std::vector<cv::Point3f> all_B;
  std::vector<std::vector<cv::Point2f>> pixels;
  std::vector<cv::Point2f> all_px;
  for (const CalibrationView& v : views) {
    ThrowUnless(!v.image.empty(), v.name + ": empty image");
    ThrowUnless(v.image.size() == size, v.name + ": image is " + std::to_string(v.image.cols) +
                                            "x" + std::to_string(v.image.rows) +
                                            ", the first view's is " + std::to_string(size.width) +
                                            "x" + std::to_string(size.height));
    ViewFit fit;
    fit.name = v.name;
    fit.detection = DetectBoard(v.image, board);
    fit.corners = static_cast<int>(fit.detection.ids.size());
    ThrowUnless(
        fit.corners >= options.min_corners,
        v.name + ": the board (" + board.file + ") was not found: " + std::to_string(fit.corners) +
            " of its corners seen, at least " + std::to_string(options.min_corners) + " needed");
    std::vector<cv::Point3f> w;
    for (int id : fit.detection.ids) {
      const Eigen::Vector3d p_W = board.corner_W(id);
      w.push_back(ToCv(p_W));
      all_B.push_back(ToCv(v.X_BW * p_W));
    }
    object_W.push_back(w);
    pixels.push_back(fit.detection.corners);
    all_px.insert(all_px.end(), fit.detection.corners.begin(), fit.detection.corners.end());
    result.views.push_back(fit);
  }
  result.corners = static_cast<int>(all_px.size());

  cv::Matx33d K;
  const cv::Mat no_distortion = cv::Mat::zeros(1, 5, CV_64F);
  cv::Mat rvec, tvec;
  if (options.intrinsics) {
    const CameraModel& c = *options.intrinsics;
    ThrowUnless(c.width == size.width && c.height == size.height,
                "--intrinsics: the camera file is for " + std::to_string(c.width) + "x" +
                    std::to_string(c.height) + " images, the views are " +
                    std::to_string(size.width) + "x" + std::to_string(size.height));
    K = CameraMatrix(c);
    // The camera pose from all corners in B (they need not be coplanar).
    cv::solvePnP(all_B, all_px, K, no_distortion, rvec, tvec, false, cv::SOLVEPNP_SQPNP);
    cv::solvePnPRefineLM(all_B, all_px, K, no_distortion, rvec, tvec);
  } else {
    ThrowUnless(views.size() >= 3,
                "calibrate: " + std::to_string(views.size()) +
                    " view(s) cannot determine the intrinsics: give at least 3 views of the "
                    "board at different orientations, or known intrinsics");
    ThrowUnless(SeveralOrientations(views),
                "calibrate: the board lies at one orientation in every view (all board planes "
                "parallel), which cannot determine the intrinsics: tilt it in some views, or "
                "give known intrinsics");
    // Zhang's method on each view's board plane gives a first camera matrix ...
    std::vector<cv::Mat> rvecs, tvecs;
    cv::Mat K0 = cv::Mat::eye(3, 3, CV_64F), dist = no_distortion.clone();
    cv::calibrateCamera(object_W, pixels, size, K0, dist, rvecs, tvecs, kNoDistortion);
    // ... then one camera is fitted to every corner in B at once: intrinsics and X_CB.
    std::vector<std::vector<cv::Point3f>> one_B = {all_B};
    std::vector<std::vector<cv::Point2f>> one_px = {all_px};
    dist = no_distortion.clone();
    cv::Mat std_intrinsics, std_extrinsics, per_view;
    cv::calibrateCamera(one_B, one_px, size, K0, dist, rvecs, tvecs, std_intrinsics, std_extrinsics,
                        per_view, kNoDistortion | cv::CALIB_USE_INTRINSIC_GUESS,
                        {cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-12});
    for (int i = 0; i < 4; ++i) result.intrinsics_std[i] = std_intrinsics.at<double>(i);
    for (int i = 0; i < 6; ++i) result.pose_std[i] = std_extrinsics.at<double>(i);
    K = cv::Matx33d(K0.ptr<double>());
    rvec = rvecs[0];
    tvec = tvecs[0];
    result.intrinsics_estimated = true;
  }
  result.camera.fx = K(0, 0);
  result.camera.fy = K(1, 1);
  result.camera.cx = K(0, 2);
  result.camera.cy = K(1, 2);
  result.camera.X_BC = PoseFromRvecTvec(rvec, tvec).inverse();

  // Residuals under the joint camera, and each view's own estimate of X_BC.
  double sum_sq = 0;
  for (size_t i = 0; i < views.size(); ++i) {
    ViewFit& fit = result.views[i];
    double view_sq = 0;
    for (size_t k = 0; k < fit.detection.ids.size(); ++k) {
      const auto uv = result.camera.Project(views[i].X_BW * board.corner_W(fit.detection.ids[k]));
      const cv::Point2f& px = fit.detection.corners[k];
      const double e2 = uv ? (Eigen::Vector2d(px.x, px.y) - *uv).squaredNorm() : 1e6;
      view_sq += e2;
    }
    sum_sq += view_sq;
    fit.rms_px = std::sqrt(view_sq / fit.corners);
    cv::Mat rv, tv;
    cv::solvePnP(object_W[i], pixels[i], K, no_distortion, rv, tv, false, cv::SOLVEPNP_IPPE);
    fit.X_BC = views[i].X_BW * PoseFromRvecTvec(rv, tv).inverse();
    result.view_spread_m =
        std::max(result.view_spread_m, TranslationError(fit.X_BC, result.camera.X_BC));
    result.view_spread_deg =
        std::max(result.view_spread_deg, RotationErrorDeg(fit.X_BC, result.camera.X_BC));
  }
  result.rms_px = std::sqrt(sum_sq / result.corners);
  return result;
}

}  // namespace brickkit
