#include <filesystem>
#include <iomanip>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "brickkit/calibration.hpp"
#include "brickkit/errors.hpp"
#include "brickkit/kinematics.hpp"
#include "core/atomic_file.hpp"
#include "core/yaml_reader.hpp"

namespace brickkit {

namespace {

Eigen::Isometry3d ReadPose(const YamlField& f) {
  f.ExpectMap({"xyz", "rpy_deg"});
  const auto xyz = f.RequireField("xyz").AsDoubles(3);
  const auto rpy =
      f["rpy_deg"].defined() ? f["rpy_deg"].AsDoubles(3) : std::vector<double>{0, 0, 0};
  return PoseFromXyzRpy({xyz[0], xyz[1], xyz[2]}, {rpy[0], rpy[1], rpy[2]});
}

// Roll, pitch, yaw (deg) of a rotation, as PoseFromXyzRpy takes them.
Eigen::Vector3d Rpy(const Eigen::Matrix3d& R) {
  const Eigen::Vector3d zyx = R.eulerAngles(2, 1, 0);
  return Eigen::Vector3d(zyx[2], zyx[1], zyx[0]) * 180.0 / M_PI;
}

}  // namespace

std::vector<CalibrationView> LoadCalibrationViews(const std::string& path, const BoardSpec& board,
                                                  const Chain* chain) {
  const YamlField root = YamlField::LoadFile(path);
  root.ExpectMap({"views"});
  const std::filesystem::path folder = std::filesystem::absolute(path).parent_path();
  std::vector<CalibrationView> views;
  for (const YamlField& item : root.RequireField("views").Items()) {
    item.ExpectMap({"image", "X_BW", "face", "arm"});
    CalibrationView v;
    const std::string image = item.RequireField("image").AsString();
    v.name = (folder / image).lexically_normal().string();
    if (!std::filesystem::is_regular_file(v.name))
      item["image"].Fail("image " + v.name + " not found");
    v.image = cv::imread(v.name, cv::IMREAD_COLOR);
    if (v.image.empty()) item["image"].Fail(v.name + " is not a readable image");
    const bool matrix = item["X_BW"].defined(), face = item["face"].defined(),
               arm = item["arm"].defined();
    if (matrix + face + arm != 1) item.Fail("give the board's pose as one of X_BW, face or arm");
    if (arm) {
      const YamlField a = item["arm"];
      a.ExpectMap({"q", "mount"});
      const std::vector<double> q = a.RequireField("q").AsDoubles(kChainDof);
      if (chain == nullptr) a.Fail("needs the arm's kinematics");
      JointVector jq;
      for (int i = 0; i < kChainDof; ++i) jq[i] = q[i];
      v.X_BW = BoardFrameFromFace(
          board, ForwardKinematics(*chain, jq) * ReadPose(a.RequireField("mount")));
    } else if (matrix) {
      const std::vector<double> m = item["X_BW"].AsDoubles(16);
      Eigen::Matrix4d X;
      for (int i = 0; i < 16; ++i) X(i / 4, i % 4) = m[i];
      const Eigen::Matrix3d R = X.topLeftCorner<3, 3>();
      if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0 ||
          !X.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1)))
        item["X_BW"].Fail("is not a rigid transform");
      v.X_BW.matrix() = X;
    } else {
      const YamlField f = item["face"];
      f.ExpectMap({"xyz", "rpy_deg"});
      const auto xyz = f.RequireField("xyz").AsDoubles(3);
      const auto rpy =
          f["rpy_deg"].defined() ? f["rpy_deg"].AsDoubles(3) : std::vector<double>{0, 0, 0};
      v.X_BW = BoardFrameFromFace(
          board, PoseFromXyzRpy({xyz[0], xyz[1], xyz[2]}, {rpy[0], rpy[1], rpy[2]}));
    }
    views.push_back(v);
  }
  if (views.empty()) root["views"].Fail("has no views");
  return views;
}

void SaveCalibrationViews(const std::string& path, const std::vector<ViewRecord>& views) {
  std::ostringstream out;
  out << std::setprecision(17);
  out << "# brickkit calibration views: each image of the ChArUco board and where the board was:\n"
      << "# X_BW, the board frame W (top-left corner, x along the columns, y down the rows, z\n"
      << "# into the board) in the robot base frame B, row-major; or the arm's joints (rad)\n"
      << "# and the board face's mount in the TCP frame.\nviews:\n";
  for (const ViewRecord& v : views) {
    out << "  - image: " << v.image << "\n";
    if (v.arm_q) {
      out << "    arm:\n      q: [";
      for (int k = 0; k < 7; ++k) out << (k ? ", " : "") << (*v.arm_q)[k];
      const Eigen::Vector3d p = v.mount.translation(), r = Rpy(v.mount.linear());
      out << "]\n      mount: {xyz: [" << p.x() << ", " << p.y() << ", " << p.z() << "], rpy_deg: ["
          << r.x() << ", " << r.y() << ", " << r.z() << "]}\n";
      continue;
    }
    out << "    X_BW: [";
    const Eigen::Matrix4d m = v.X_BW.matrix();
    for (int k = 0; k < 16; ++k) out << (k ? ", " : "") << m(k / 4, k % 4);
    out << "]\n";
  }
  WriteFileAtomically(path, out.str());
}

}  // namespace brickkit
