// The ChArUco board: its file, its printed image and the detection of its corners.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgproc.hpp>

#include "brickkit/calibration.hpp"
#include "brickkit/charuco_board.hpp"
#include "brickkit/errors.hpp"
#include "test_util.hpp"

namespace brickkit {
namespace {

using testing::SourcePath;

BoardSpec CellBoard() { return LoadBoardSpec(SourcePath("config/charuco_board.yaml")); }

TEST(Board, TheCellsBoardFileLoads) {
  const BoardSpec b = CellBoard();
  EXPECT_EQ(b.squares_x, 9);
  EXPECT_EQ(b.squares_y, 7);
  EXPECT_DOUBLE_EQ(b.square_length, 0.045);
  EXPECT_EQ(b.corner_count(), 48);
  EXPECT_TRUE(b.corner_W(0).isApprox(Eigen::Vector3d(0.045, 0.045, 0)));
  EXPECT_TRUE(b.corner_W(9).isApprox(Eigen::Vector3d(0.09, 0.09, 0)));
}

TEST(Board, BadFieldsAreNamed) {
  const auto dir = testing::TempDir("board_bad");
  struct Case {
    std::string text, message;
  };
  const Case cases[] = {
      {"squares_x: 8\nsquares_y: 6\nmarker_length: 0.03\n", "square_length"},
      {"squares_x: 8\nsquares_y: 6\nsquare_length: 0.04\nmarker_length: 0.05\n", "marker_length"},
      {"squares_x: 2\nsquares_y: 6\nsquare_length: 0.04\nmarker_length: 0.03\n", "squares_x"},
      {"squares_x: 8\nsquares_y: 6\nsquare_length: 0.04\nmarker_length: 0.03\ndictionary: X\n",
       "unknown dictionary 'X'"},
      {"squares_x: 20\nsquares_y: 20\nsquare_length: 0.04\nmarker_length: 0.03\n",
       "the board needs 200"},
      {"squares_x: 8\nsquares_y: 6\nsquare_length: 0.04\nmarker_length: 0.03\ncolour: red\n",
       "colour"},
  };
  for (const Case& c : cases) {
    const std::string path = (dir / "board.yaml").string();
    std::ofstream(path) << c.text;
    try {
      LoadBoardSpec(path);
      ADD_FAILURE() << "accepted:\n" << c.text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
}

TEST(Board, EveryCornerIsFoundOnThePrintedBoardWhereItIs) {
  const BoardSpec b = CellBoard();
  constexpr double kPxPerM = 4000;
  const cv::Mat printed = DrawBoard(b, kPxPerM);
  EXPECT_EQ(printed.cols, 1620);
  EXPECT_EQ(printed.rows, 1260);
  // With a white margin, as a board printed on a larger sheet.
  cv::Mat sheet;
  cv::copyMakeBorder(printed, sheet, 40, 40, 40, 40, cv::BORDER_CONSTANT, 255);
  const BoardDetection d = DetectBoard(sheet, b);
  ASSERT_EQ(static_cast<int>(d.ids.size()), b.corner_count());
  double worst = 0;
  for (size_t k = 0; k < d.ids.size(); ++k) {
    // Pixel edges are at whole numbers in the drawing and pixel centres in OpenCV's corners.
    const Eigen::Vector3d p = b.corner_W(d.ids[k]) * kPxPerM;
    worst = std::max(worst, std::hypot(d.corners[k].x - (p.x() + 40 - 0.5),
                                       d.corners[k].y - (p.y() + 40 - 0.5)));
  }
  EXPECT_LT(worst, 0.6) << "pixels";
}

TEST(Board, NothingIsFoundInAnEmptyImage) {
  const cv::Mat blank(480, 640, CV_8UC3, cv::Scalar(200, 200, 200));
  EXPECT_TRUE(DetectBoard(blank, CellBoard()).ids.empty());
}

TEST(Board, FaceAndBoardFramesAgree) {
  const BoardSpec b = CellBoard();
  const Eigen::Isometry3d X_BF = PoseFromXyzRpy({0.4, 0.1, 0.004}, {0, 0, 0});
  const Eigen::Isometry3d X_BW = BoardFrameFromFace(b, X_BF);
  // The first inner corner is one square in from the top-left, which lies at -x, +y of the
  // face's centre; the board's z points down into the table.
  const Eigen::Vector3d c0 = X_BW * b.corner_W(0);
  EXPECT_TRUE(c0.isApprox(Eigen::Vector3d(0.4 - 0.2025 + 0.045, 0.1 + 0.1575 - 0.045, 0.004)));
  EXPECT_TRUE(X_BW.linear().col(2).isApprox(-Eigen::Vector3d::UnitZ()));
  const Eigen::Isometry3d R = PoseFromXyzRpy({0, 0, 0}, {0, 0, 90});
  EXPECT_TRUE((R.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY()));
}

}  // namespace
}  // namespace brickkit
