// A ChArUco calibration board (OpenCV's aruco module): its description file, its printable
// image and the detection of its inner chessboard corners in a camera image.
//
// The board frame W is OpenCV's: origin at the top-left corner of the printed board, x to the
// right along its columns, y down along its rows, z into the board (x cross y). A corner id k
// sits at corner_W(k) on the z = 0 plane, in metres.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace brickkit {

struct BoardSpec {
  std::string file;                        // where it was read from, for messages
  int squares_x = 7;                       // squares along x (columns)
  int squares_y = 5;                       // squares along y (rows)
  double square_length = 0.04;             // m
  double marker_length = 0.03;             // m, < square_length
  std::string dictionary = "DICT_4X4_50";  // one of OpenCV's predefined ArUco dictionaries

  double width() const { return squares_x * square_length; }   // along x, m
  double height() const { return squares_y * square_length; }  // along y, m
  int corner_count() const { return (squares_x - 1) * (squares_y - 1); }
  // The inner chessboard corner `id` in the board frame W, m.
  Eigen::Vector3d corner_W(int id) const;
};

// Reads a board file (YAML: squares_x, squares_y, square_length, marker_length, dictionary).
// Throws InputError naming the file, line and field.
BoardSpec LoadBoardSpec(const std::string& path);

// The board as printed: white squares and black squares with markers, `pixels_per_m` pixels a
// metre, no margin (the image's edges are the board's edges). CV_8UC1.
cv::Mat DrawBoard(const BoardSpec& board, double pixels_per_m);

struct BoardDetection {
  std::vector<int> ids;                                  // inner corner ids
  std::vector<cv::Point2f> corners;                      // their pixels (sub-pixel), same order
  std::vector<std::vector<cv::Point2f>> marker_corners;  // the ArUco markers found
  std::vector<int> marker_ids;
};

// Finds the board's markers and interpolates its inner corners (sub-pixel). Finds nothing
// (empty ids) when the board is not in the image.
BoardDetection DetectBoard(const cv::Mat& bgr_or_gray, const BoardSpec& board);

// Draws the markers and corners found onto a BGR image.
void DrawBoardDetection(cv::Mat& bgr, const BoardDetection& detection);

}  // namespace brickkit
