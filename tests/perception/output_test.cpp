// Annotated images: labels stay inside the image and apart from each other.
#include "perception/output.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace brickkit::perception {
namespace {

Brick At(double u, double v, const std::string& colour, const std::string& size) {
  Brick b;
  b.colour = colour, b.size = size, b.score = 0.875;
  b.u = u, b.v = v, b.length_px = 20, b.width_px = 10;
  const double dx[4] = {-10, 10, 10, -10}, dy[4] = {-5, -5, 5, 5};
  for (int i = 0; i < 4; ++i) b.corners_px[i] = {u + dx[i], v + dy[i]};
  return b;
}

TEST(LabelRects, InsideTheImageAndApartForNeighboursAndAtTheEdges) {
  const cv::Size image(640, 480);
  DetectionResult r;
  // A cluster of touching bricks (labels of neighbours would overlap at one offset) and bricks
  // at each edge and corner of the image (a label up and to the right would be cut off).
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j) r.bricks.push_back(At(300 + 11 * i, 200 + 8 * j, "red", "2x4"));
  for (const cv::Point& p : {cv::Point(636, 240), cv::Point(638, 2), cv::Point(3, 478),
                             cv::Point(320, 1), cv::Point(630, 470), cv::Point(2, 240)})
    r.bricks.push_back(At(p.x, p.y, "blue", "2x2"));
  const std::vector<cv::Rect> labels = LabelRects(r, image);
  ASSERT_EQ(labels.size(), r.bricks.size());
  const cv::Rect whole({0, 0}, image);
  for (size_t i = 0; i < labels.size(); ++i) {
    EXPECT_GT(labels[i].area(), 0) << i;
    EXPECT_EQ(labels[i] & whole, labels[i]) << "label " << i << " leaves the image";
    for (size_t j = i + 1; j < labels.size(); ++j)
      EXPECT_EQ((labels[i] & labels[j]).area(), 0) << "labels " << i << " and " << j;
  }
  // Each label is as wide as its text: the rectangles are what is drawn.
  int baseline = 0;
  const cv::Size text =
      cv::getTextSize("red 2x4 0.88", cv::FONT_HERSHEY_SIMPLEX, 0.4, 3, &baseline);
  EXPECT_GE(labels[0].width, text.width);
  // A lone brick in open table keeps its label next to it.
  DetectionResult one;
  one.bricks.push_back(At(200, 200, "red", "2x4"));
  const cv::Rect l = LabelRects(one, image)[0];
  EXPECT_LT(std::hypot(l.x - 200.0, l.br().y - 200.0), 12.0);
}

TEST(Annotate, DrawsLabelsOnlyWhereLabelRectsPutsThem) {
  DetectionResult r;
  r.crop = cv::Rect(0, 0, 640, 480);
  r.bricks.push_back(At(635, 240, "blue", "2x2"));
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(255, 255, 255));
  Annotate(img, r);
  const cv::Rect label = LabelRects(r, img.size())[0];
  // The text's dark outline is drawn inside the label's rectangle.
  cv::Mat grey;
  cv::cvtColor(img(label), grey, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(grey < 60), 20);
}

}  // namespace
}  // namespace brickkit::perception
