// The split of one blob into bricks, on drawn masks: the parts of a split partition the blob
// (every blob pixel in exactly one part, none outside it), and each part is the brick it was
// cut from, the pixels along the cut going to the nearer side.
#include "perception/blob_split.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace brickkit::perception {
namespace {

// Every blob pixel is in exactly one part, and no part has a pixel off the blob.
void ExpectPartition(const cv::Mat& blob, const std::vector<cv::Mat>& parts) {
  cv::Mat count = cv::Mat::zeros(blob.size(), CV_32S);
  for (const cv::Mat& p : parts) {
    ASSERT_EQ(p.size(), blob.size());
    cv::Mat ones;
    p.convertTo(ones, CV_32S, 1.0 / 255);
    count += ones;
  }
  cv::Mat in_blob = blob > 0;
  EXPECT_EQ(cv::countNonZero((count != 1) & in_blob), 0) << "blob pixels not in exactly one part";
  EXPECT_EQ(cv::countNonZero((count != 0) & ~in_blob), 0) << "part pixels off the blob";
}

// The parts SplitBlob cuts a blob of one flat colour (no seams to see) into, each checked to
// partition it.
std::vector<cv::Mat> SplitFlat(const cv::Mat& blob) {
  const cv::Mat bgr(blob.size(), CV_8UC3, cv::Scalar(40, 40, 200));
  SplitBuffers buffers;
  std::vector<cv::Mat> parts = SplitBlob(blob, bgr, 300, buffers);
  ExpectPartition(blob, parts);
  return parts;
}

// A 60 x 30 px bar with a 30 x 30 px square on one end of a long side: an L, which a cut
// from its inner corner parts into two rectangles (either way: the square and the bar, or
// a 30 x 60 bar and a square).
TEST(SplitBlob, AnLIsCutAtItsInnerCornerIntoTwoRectangles) {
  cv::Mat blob = cv::Mat::zeros(100, 100, CV_8U);
  blob(cv::Rect(10, 40, 60, 30)).setTo(255);
  blob(cv::Rect(10, 10, 30, 30)).setTo(255);
  const std::vector<cv::Mat> parts = SplitFlat(blob);
  ASSERT_EQ(parts.size(), 2u);
  for (const cv::Mat& p : parts) {
    const cv::Rect r = cv::boundingRect(p);
    EXPECT_GE(cv::countNonZero(p), 0.95 * r.area()) << "part " << r << " is no rectangle";
    EXPECT_GE(cv::countNonZero(p), 850) << "part " << r;
  }
}

// Two 40 x 30 px bricks offset by half their width and joined by a 4 x 10 px bridge (no seam;
// the concavities are the bridge's): cut there, the bridge's pixels going to the brick they
// are nearer, and nothing lost.
TEST(SplitBlob, TwoBricksJoinedByABridgeArePartitionedAtIt) {
  cv::Mat blob = cv::Mat::zeros(80, 110, CV_8U);
  blob(cv::Rect(10, 10, 40, 30)).setTo(255);
  blob(cv::Rect(54, 25, 40, 30)).setTo(255);
  blob(cv::Rect(50, 27, 4, 10)).setTo(255);  // the bridge
  const std::vector<cv::Mat> parts = SplitFlat(blob);
  ASSERT_EQ(parts.size(), 2u);
  for (const cv::Mat& p : parts) {
    const cv::Rect r = cv::boundingRect(p);
    // The left brick or the right one, with at most the bridge's half on its side.
    EXPECT_TRUE(r.x + r.width <= 53 || r.x >= 51) << "part " << r;
    EXPECT_GE(cv::countNonZero(p), 40 * 30) << "part " << r;
    EXPECT_LE(cv::countNonZero(p), 40 * 30 + 4 * 10) << "part " << r;
  }
}

}  // namespace
}  // namespace brickkit::perception
