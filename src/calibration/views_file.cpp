#include <filesystem>
#include <iomanip>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "brickkit/calibration.hpp"
#include "brickkit/errors.hpp"
#include "core/atomic_file.hpp"
#include "core/yaml_reader.hpp"

namespace brickkit {

std::vector<CalibrationView> LoadCalibrationViews(const std::string& path, const BoardSpec& board) {
  const YamlField root = YamlField::LoadFile(path);
  root.ExpectMap({"views"});
  const std::filesystem::path folder = std::filesystem::absolute(path).parent_path();
  std::vector<CalibrationView> views;
  for (const YamlField& item : root.RequireField("views").Items()) {
    item.ExpectMap({"image", "X_BW", "face"});
    CalibrationView v;
    const std::string image = item.RequireField("image").AsString();
    v.name = (folder / image).lexically_normal().string();
    if (!std::filesystem::is_regular_file(v.name))
      item["image"].Fail("image " + v.name + " not found");
    v.image = cv::imread(v.name, cv::IMREAD_COLOR);
    if (v.image.empty()) item["image"].Fail(v.name + " is not a readable image");
    const bool matrix = item["X_BW"].defined(), face = item["face"].defined();
    if (matrix == face) item.Fail("give the board's pose as one of X_BW or face");
    if (matrix) {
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

void SaveCalibrationViews(const std::string& path, const std::vector<std::string>& images,
                          const std::vector<Eigen::Isometry3d>& X_BW) {
  std::ostringstream out;
  out << std::setprecision(17);
  out << "# brickkit calibration views: each image of the ChArUco board and the board frame W\n"
      << "# (top-left corner, x along the columns, y down the rows, z into the board) in the\n"
      << "# robot base frame B, row-major.\nviews:\n";
  for (size_t i = 0; i < images.size(); ++i) {
    out << "  - image: " << images[i] << "\n    X_BW: [";
    const Eigen::Matrix4d m = X_BW[i].matrix();
    for (int k = 0; k < 16; ++k) out << (k ? ", " : "") << m(k / 4, k % 4);
    out << "]\n";
  }
  WriteFileAtomically(path, out.str());
}

}  // namespace brickkit
