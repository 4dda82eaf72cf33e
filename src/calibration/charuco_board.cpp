#include "brickkit/charuco_board.hpp"

#include <algorithm>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "brickkit/errors.hpp"
#include "core/yaml_reader.hpp"

namespace brickkit {

namespace {

struct NamedDictionary {
  const char* name;
  cv::aruco::PREDEFINED_DICTIONARY_NAME id;
  int size;  // markers in the dictionary
};

constexpr NamedDictionary kDictionaries[] = {
    {"DICT_4X4_50", cv::aruco::DICT_4X4_50, 50},
    {"DICT_4X4_100", cv::aruco::DICT_4X4_100, 100},
    {"DICT_4X4_250", cv::aruco::DICT_4X4_250, 250},
    {"DICT_4X4_1000", cv::aruco::DICT_4X4_1000, 1000},
    {"DICT_5X5_50", cv::aruco::DICT_5X5_50, 50},
    {"DICT_5X5_100", cv::aruco::DICT_5X5_100, 100},
    {"DICT_5X5_250", cv::aruco::DICT_5X5_250, 250},
    {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000, 1000},
    {"DICT_6X6_50", cv::aruco::DICT_6X6_50, 50},
    {"DICT_6X6_100", cv::aruco::DICT_6X6_100, 100},
    {"DICT_6X6_250", cv::aruco::DICT_6X6_250, 250},
    {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000, 1000},
};

const NamedDictionary* FindDictionary(const std::string& name) {
  for (const NamedDictionary& d : kDictionaries)
    if (name == d.name) return &d;
  return nullptr;
}

cv::Ptr<cv::aruco::CharucoBoard> MakeBoard(const BoardSpec& b) {
  const NamedDictionary* d = FindDictionary(b.dictionary);
  ThrowUnless(d != nullptr, b.file + ": unknown dictionary '" + b.dictionary + "'");
  return cv::aruco::CharucoBoard::create(
      b.squares_x, b.squares_y, static_cast<float>(b.square_length),
      static_cast<float>(b.marker_length), cv::aruco::getPredefinedDictionary(d->id));
}

}  // namespace

Eigen::Vector3d BoardSpec::corner_W(int id) const {
  // OpenCV numbers the inner corners row by row from the top-left one.
  const int nx = squares_x - 1;
  return {(id % nx + 1) * square_length, (id / nx + 1) * square_length, 0.0};
}

BoardSpec LoadBoardSpec(const std::string& path) {
  const YamlField root = YamlField::LoadFile(path);
  root.ExpectMap({"squares_x", "squares_y", "square_length", "marker_length", "dictionary"});
  BoardSpec b;
  b.file = path;
  b.squares_x = root["squares_x"].defined() ? root["squares_x"].AsInt() : b.squares_x;
  b.squares_y = root["squares_y"].defined() ? root["squares_y"].AsInt() : b.squares_y;
  if (b.squares_x < 3 || b.squares_x > 30) root["squares_x"].Fail("must be within 3..30");
  if (b.squares_y < 3 || b.squares_y > 30) root["squares_y"].Fail("must be within 3..30");
  b.square_length = root.Require("square_length");
  if (!(b.square_length > 0.002 && b.square_length < 1))
    root["square_length"].Fail("must be within (0.002, 1) m");
  b.marker_length = root.Require("marker_length");
  if (!(b.marker_length > 0 && b.marker_length < b.square_length))
    root["marker_length"].Fail("must be positive and smaller than square_length");
  b.dictionary = root.GetString("dictionary", b.dictionary);
  const NamedDictionary* d = FindDictionary(b.dictionary);
  if (d == nullptr) {
    std::string known;
    for (const NamedDictionary& k : kDictionaries)
      known += std::string(known.empty() ? "" : ", ") + k.name;
    root["dictionary"].Fail("unknown dictionary '" + b.dictionary + "' (" + known + ")");
  }
  const int markers = b.squares_x * b.squares_y / 2;
  if (markers > d->size)
    root["dictionary"].Fail("has " + std::to_string(d->size) + " markers, the board needs " +
                            std::to_string(markers));
  return b;
}

cv::Mat DrawBoard(const BoardSpec& board, double pixels_per_m) {
  const cv::Size size(static_cast<int>(std::lround(board.width() * pixels_per_m)),
                      static_cast<int>(std::lround(board.height() * pixels_per_m)));
  cv::Mat image;
  MakeBoard(board)->draw(size, image, 0, 1);
  return image;
}

BoardDetection DetectBoard(const cv::Mat& image, const BoardSpec& board) {
  const cv::Ptr<cv::aruco::CharucoBoard> b = MakeBoard(board);
  cv::Mat gray;
  if (image.channels() == 3)
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  else
    gray = image;
  BoardDetection d;
  cv::Ptr<cv::aruco::DetectorParameters> params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  params->cornerRefinementWinSize = 2;
  std::vector<std::vector<cv::Point2f>> rejected;
  cv::aruco::detectMarkers(gray, b->dictionary, d.marker_corners, d.marker_ids, params, rejected);
  // Markers of the board missed at first are looked for again where the board says they are.
  cv::aruco::refineDetectedMarkers(gray, b, d.marker_corners, d.marker_ids, rejected);
  if (d.marker_ids.size() < 2) return d;

  // The board is a plane and the camera a pinhole: the markers' corners give the homography
  // from the board to the image, which puts every chessboard corner within a fraction of a
  // pixel. (OpenCV's interpolateCornersCharuco refines with a window that, on this camera's
  // small squares, was seen to reach a marker's corner and settle there, pixels off.)
  std::vector<cv::Point2f> board_xy, image_xy;
  std::vector<cv::Point2f> marker_centres;
  for (size_t i = 0; i < d.marker_ids.size(); ++i) {
    const auto it = std::find(b->ids.begin(), b->ids.end(), d.marker_ids[i]);
    if (it == b->ids.end()) continue;
    const std::vector<cv::Point3f>& obj = b->objPoints[it - b->ids.begin()];
    cv::Point2f centre(0, 0);
    for (int k = 0; k < 4; ++k) {
      board_xy.emplace_back(obj[k].x, obj[k].y);
      image_xy.push_back(d.marker_corners[i][k]);
      centre += 0.25f * cv::Point2f(obj[k].x, obj[k].y);
    }
    marker_centres.push_back(centre);
  }
  if (marker_centres.size() < 2) return d;
  const cv::Mat H = cv::findHomography(board_xy, image_xy, cv::RANSAC, 2.0);
  if (H.empty()) return d;
  std::vector<cv::Point2f> corners_W, predicted;
  std::vector<int> ids;
  const float near = static_cast<float>(0.75 * board.square_length);
  for (int id = 0; id < board.corner_count(); ++id) {
    const Eigen::Vector3d p = board.corner_W(id);
    const cv::Point2f c(static_cast<float>(p.x()), static_cast<float>(p.y()));
    // Only corners beside a marker that was seen (not extrapolated over a hidden part).
    int beside = 0;
    for (const cv::Point2f& m : marker_centres) beside += cv::norm(m - c) < near;
    if (beside == 0) continue;
    corners_W.push_back(c);
    ids.push_back(id);
  }
  if (ids.empty()) return d;
  cv::perspectiveTransform(corners_W, predicted, H);
  std::vector<cv::Point2f> refined = predicted;
  const cv::Rect inside(4, 4, gray.cols - 8, gray.rows - 8);
  cv::cornerSubPix(gray, refined, {4, 4}, {-1, -1},
                   {cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 50, 0.001});
  for (size_t k = 0; k < ids.size(); ++k) {
    if (!inside.contains(predicted[k]) || cv::norm(refined[k] - predicted[k]) > 1.5) continue;
    d.ids.push_back(ids[k]);
    d.corners.push_back(refined[k]);
  }
  return d;
}

void DrawBoardDetection(cv::Mat& bgr, const BoardDetection& d) {
  if (!d.marker_ids.empty()) cv::aruco::drawDetectedMarkers(bgr, d.marker_corners, d.marker_ids);
  if (!d.ids.empty()) cv::aruco::drawDetectedCornersCharuco(bgr, d.corners, d.ids, {0, 0, 255});
}

}  // namespace brickkit
