// The five real photographs (tests/data/real_photos, hand counts in labels.tsv), in pixel mode
// with the default config: exact red and blue counts. The course baseline's counts are
// printed next to ours for the record; only ours are asserted.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "brickkit/course_baseline.hpp"
#include "brickkit/perception.hpp"

namespace brickkit {
namespace {

struct Label {
  std::string file;
  int red = 0, blue = 0;
};

std::vector<Label> ReadLabels() {
  std::ifstream in(std::string(BRICKKIT_SOURCE_DIR) + "/tests/data/real_photos/labels.tsv");
  std::vector<Label> labels;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream s(line);
    Label l;
    std::string red, blue;
    std::getline(s, l.file, '\t');
    std::getline(s, red, '\t');
    std::getline(s, blue, '\t');
    l.red = std::stoi(red), l.blue = std::stoi(blue);
    labels.push_back(l);
  }
  return labels;
}

int Count(const std::vector<Brick>& bricks, const std::string& colour) {
  int n = 0;
  for (const Brick& b : bricks) n += b.colour == colour;
  return n;
}

class RealPhotoTest : public testing::TestWithParam<int> {};

TEST_P(RealPhotoTest, ExactRedAndBlueCounts) {
  const std::vector<Label> labels = ReadLabels();
  ASSERT_EQ(labels.size(), 5u);
  const Label& label = labels[GetParam()];
  const cv::Mat bgr =
      cv::imread(std::string(BRICKKIT_SOURCE_DIR) + "/tests/data/real_photos/" + label.file);
  ASSERT_FALSE(bgr.empty()) << label.file;
  Perception perception;
  const DetectionResult result = perception.Detect(bgr);
  const std::vector<Brick> baseline = CourseBaselineDetect(bgr);
  std::cout << label.file << ": truth red " << label.red << " blue " << label.blue << " | ours red "
            << Count(result.bricks, "red") << " blue " << Count(result.bricks, "blue")
            << " | course baseline red " << Count(baseline, "red") << " blue "
            << Count(baseline, "blue") << "\n";
  // Issue 3's target: the exact count on all five. Photo 03's two red Duplo 2x2s and its blue
  // one need their sheen back in the mask (WithSheen in perception.cpp).
  EXPECT_EQ(Count(result.bricks, "red"), label.red) << label.file;
  EXPECT_EQ(Count(result.bricks, "blue"), label.blue) << label.file;
}

INSTANTIATE_TEST_SUITE_P(FivePhotos, RealPhotoTest, testing::Range(0, 5));

}  // namespace
}  // namespace brickkit
