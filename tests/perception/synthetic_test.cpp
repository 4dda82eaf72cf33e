// Perception on images drawn with OpenCV: near colours rejected, rectangle poses in pixels and
// in the world, touching bricks split. Seeded noise, no global random state.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "brickkit/colour.hpp"
#include "brickkit/perception.hpp"

namespace brickkit {
namespace {

cv::Scalar Bgr(const std::string& name, double shade = 1.0) {
  const Eigen::Vector3d c = ColourByName(name).rgb * 255.0 * shade;
  return {c.z(), c.y(), c.x()};
}

// A white table with seeded Gaussian noise and a soft shading gradient.
cv::Mat Table(uint32_t seed, int width = 640, int height = 480) {
  cv::Mat img(height, width, CV_8UC3);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 3);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double shade = 0.75 + 0.2 * x / width;
      for (int c = 0; c < 3; ++c) {
        img.at<cv::Vec3b>(y, x)[c] = cv::saturate_cast<uint8_t>(235 * shade + noise(rng));
      }
    }
  }
  return img;
}

void DrawRect(cv::Mat& img, cv::Point2f centre, cv::Size2f size, float angle_deg,
              const cv::Scalar& colour) {
  cv::Point2f p[4];
  cv::RotatedRect(centre, size, angle_deg).points(p);
  std::vector<cv::Point> poly;
  for (auto& q : p) poly.emplace_back(cvRound(q.x * 16), cvRound(q.y * 16));
  cv::fillConvexPoly(img, poly, colour, cv::LINE_AA, 4);
}

int Count(const DetectionResult& r, const std::string& colour) {
  int n = 0;
  for (const Brick& b : r.bricks) n += b.colour == colour;
  return n;
}

TEST(PerceptionSynthetic, NearColoursAreNotRedOrBlue) {
  cv::Mat img = Table(1);
  const char* distractors[] = {"orange", "magenta", "cyan",  "light_grey",
                               "white",  "yellow",  "green", "black"};
  int i = 0;
  for (const char* name : distractors) {
    for (double shade : {0.6, 1.0}) {
      DrawRect(img, {60.0f + 70.0f * (i % 8), 80.0f + 150.0f * (i / 8)}, {50, 26}, 20.0f * i,
               Bgr(name, shade));
      ++i;
    }
  }
  // A grey shadow across the table.
  cv::Mat shadow = img(cv::Rect(0, 380, 640, 60));
  shadow *= 0.55;
  Perception perception;
  const DetectionResult r = perception.Detect(img);
  EXPECT_EQ(Count(r, "red"), 0);
  EXPECT_EQ(Count(r, "blue"), 0);

  // The same table with one red and one blue brick, in and out of the shadow: both found.
  DrawRect(img, {100, 410}, {50, 26}, 10, Bgr("red", 0.55));
  DrawRect(img, {400, 300}, {50, 26}, 75, Bgr("blue"));
  const DetectionResult r2 = perception.Detect(img);
  EXPECT_EQ(Count(r2, "red"), 1);
  EXPECT_EQ(Count(r2, "blue"), 1);
}

// How much wider than nominal DrawRect paints each side: OpenCV's anti-aliased fill spreads
// the edge ramp outwards (a 64 x 31 rectangle gets ~2120 px of coverage, not 1984), so the
// drawn rectangle is (l + g) x (w + g) with g from its painted coverage.
double PaintedGrowth(cv::Point2f centre, cv::Size2f size, float angle_deg) {
  cv::Mat canvas = cv::Mat::zeros(480, 640, CV_8UC3);
  DrawRect(canvas, centre, size, angle_deg, {255, 255, 255});
  const double area = cv::sum(canvas)[0] / 255.0;
  const double s = size.width + size.height;  // (l + g)(w + g) = area
  return 0.5 * (-s + std::sqrt(s * s - 4 * (size.area() - area)));
}

TEST(PerceptionSynthetic, PixelPoseOfRotatedRectangle) {
  for (float angle : {0.0f, 17.0f, 45.0f, 100.0f, 163.0f}) {
    cv::Mat img = Table(2);
    const cv::Point2f centre(321.3f, 207.6f);
    DrawRect(img, centre, {64, 31}, angle, Bgr("blue"));
    const double g = PaintedGrowth(centre, {64, 31}, angle);
    ASSERT_GT(g, 0.5) << angle;  // the drawing really is larger than nominal
    ASSERT_LT(g, 2.0) << angle;
    Perception perception;
    const DetectionResult r = perception.Detect(img);
    ASSERT_EQ(r.bricks.size(), 1u) << angle;
    const Brick& b = r.bricks[0];
    EXPECT_NEAR(b.u, centre.x, 0.5) << angle;
    EXPECT_NEAR(b.v, centre.y, 0.5) << angle;
    // Sizes from coverage-weighted moments: within half a pixel of the painted rectangle.
    EXPECT_NEAR(b.length_px, 64 + g, 0.5) << angle;
    EXPECT_NEAR(b.width_px, 31 + g, 0.5) << angle;
    double d = std::abs(b.angle_deg - angle);
    d = std::min(d, 180 - d);
    EXPECT_LT(d, 1.0) << angle << " got " << b.angle_deg;
  }
}

// A camera 0.9 m above the table looking straight down; a 2x4 brick drawn from its projected
// top-face corners must come back at its pose in B.
TEST(PerceptionSynthetic, WorldPoseThroughCamera) {
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
  X_BC.translation() = Eigen::Vector3d(0.45, 0.0, 0.9);
  X_BC.linear() << 0, -1, 0, -1, 0, 0, 0, 0, -1;  // optical z down, image x along -y of B
  const CameraModel camera = CameraModel::FromFovy(640, 480, 42, X_BC);
  const double yaw = 0.6, x = 0.52, y = 0.07, z_top = 0.0096;
  const double l = 0.0318, w = 0.0158;
  cv::Mat img = Table(3);
  std::vector<cv::Point> poly;
  for (auto [sl, sw] : {std::pair{1, 1}, {-1, 1}, {-1, -1}, {1, -1}}) {
    const Eigen::Vector3d p(x + 0.5 * (sl * l * std::cos(yaw) - sw * w * std::sin(yaw)),
                            y + 0.5 * (sl * l * std::sin(yaw) + sw * w * std::cos(yaw)), z_top);
    const Eigen::Vector2d uv = *camera.Project(p);
    poly.emplace_back(cvRound(uv.x() * 16), cvRound(uv.y() * 16));
  }
  cv::fillConvexPoly(img, poly, Bgr("red"), cv::LINE_AA, 4);
  PerceptionConfig config = DefaultPerceptionConfig();
  Perception perception(config);
  const DetectionResult r = perception.Detect(img, &camera);
  ASSERT_EQ(r.bricks.size(), 1u);
  const Brick& b = r.bricks[0];
  ASSERT_TRUE(b.has_pose);
  // The drawing has no side faces, so the side-face correction costs at most ~1 mm here.
  EXPECT_NEAR(b.centre_B.x(), x, 0.0015);
  EXPECT_NEAR(b.centre_B.y(), y, 0.0015);
  EXPECT_NEAR(b.yaw, yaw, 2.0 * M_PI / 180);
  EXPECT_NEAR(b.length, l, 0.002);
  EXPECT_NEAR(b.width, w, 0.002);
  EXPECT_EQ(b.size, "2x4");
}

TEST(PerceptionSynthetic, TouchingBricksAreSplit) {
  Perception perception;
  {  // Two bricks meeting at an angle (a V).
    cv::Mat img = Table(4);
    DrawRect(img, {250, 240}, {90, 44}, 0, Bgr("red"));
    DrawRect(img, {320, 205}, {90, 44}, 70, Bgr("red"));
    EXPECT_EQ(Count(perception.Detect(img), "red"), 2);
  }
  {  // An L: a 2x4 with a 2x2 under one end.
    cv::Mat img = Table(5);
    DrawRect(img, {300, 200}, {120, 60}, 0, Bgr("blue"));
    DrawRect(img, {270, 260}, {60, 60}, 0, Bgr("blue"));
    EXPECT_EQ(Count(perception.Detect(img), "blue"), 2);
  }
  {  // End to end with a dark seam between them, as real bricks show.
    cv::Mat img = Table(6);
    DrawRect(img, {270, 240}, {60, 60}, 30, Bgr("red"));
    const cv::Point2f along(std::cos(30 * CV_PI / 180), std::sin(30 * CV_PI / 180));
    DrawRect(img, cv::Point2f(270, 240) + 90.0f * along, {120, 60}, 30, Bgr("red"));
    const cv::Point2f seam = cv::Point2f(270, 240) + 30.0f * along;
    const cv::Point2f across(-along.y, along.x);
    cv::line(img, seam - 29.0f * across, seam + 29.0f * across, Bgr("red", 0.35), 2, cv::LINE_AA);
    EXPECT_EQ(Count(perception.Detect(img), "red"), 2);
  }
}

// A glossy brick under a lamp: half of its top face, beyond a diagonal, is a near-white sheen
// that no colour class takes, fading into the red over ramp_px, inside the brick's dark rim.
// Its red is about a triangle, half of its rectangle: not a brick by the fill test, until the
// sheen is given back.
void DrawGlossyBrick(cv::Mat& img, cv::Point2f centre, float side, float angle_deg,
                     const cv::Scalar& sheen = cv::Scalar(238, 236, 248)) {
  DrawRect(img, centre, {side, side}, angle_deg, cv::Scalar(45, 45, 55));  // the dark rim
  const cv::Scalar red = Bgr("red");
  const double a = angle_deg * CV_PI / 180, half = 0.5 * (side - 6), ramp_px = 16;
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const double dx = x - centre.x, dy = y - centre.y;
      const double along = dx * std::cos(a) + dy * std::sin(a);
      const double across = -dx * std::sin(a) + dy * std::cos(a);
      if (std::abs(along) > half || std::abs(across) > half) continue;
      const double t = std::clamp((along + across) / std::sqrt(2.0) / ramp_px, 0.0, 1.0);
      for (int c = 0; c < 3; ++c)
        img.at<cv::Vec3b>(y, x)[c] = cv::saturate_cast<uint8_t>((1 - t) * red[c] + t * sheen[c]);
    }
  }
}

TEST(PerceptionSynthetic, AGlossyBricksSheenIsGivenBackToIt) {
  Perception perception;
  {
    cv::Mat img = Table(8);
    DrawGlossyBrick(img, {300, 240}, 90, 10);
    const DetectionResult r = perception.Detect(img);
    ASSERT_EQ(Count(r, "red"), 1);
    EXPECT_TRUE(r.bricks[0].graspable) << r.bricks[0].note;
    EXPECT_NEAR(r.bricks[0].length_px, 84, 4);  // the top face, inside the rim
    EXPECT_NEAR(r.bricks[0].width_px, 84, 4);
  }
  {
    cv::Mat img = Table(9);
    const double a = 10 * CV_PI / 180;
    const cv::Point2f down(float(-std::sin(a)), float(std::cos(a)));
    DrawGlossyBrick(img, {300, 190}, 90, 10);
    DrawGlossyBrick(img, cv::Point2f(300, 190) + 91.0f * down, 90, 10);
    const DetectionResult r = perception.Detect(img);
    EXPECT_EQ(Count(r, "red"), 2);
    for (const Brick& b : r.bricks) EXPECT_TRUE(b.graspable) << b.note;
  }
  {  // A dark shade, not a highlight, where the sheen was: what the red lacks is not given to it.
    cv::Mat img = Table(10);
    DrawGlossyBrick(img, {300, 240}, 90, 10, cv::Scalar(40, 40, 44));
    const DetectionResult r = perception.Detect(img);
    ASSERT_EQ(r.bricks.size(), 1u);
    EXPECT_FALSE(r.bricks[0].graspable);
    EXPECT_EQ(r.bricks[0].note, "connected shape, not graspable");
  }
}

TEST(PerceptionSynthetic, CustomColourFromConfig) {
  PerceptionConfig config = DefaultPerceptionConfig();
  config.colours.push_back({"green", ColourByName("green").rgb, 15, 10, 0.08});
  Perception perception(config);
  cv::Mat img = Table(7);
  DrawRect(img, {200, 200}, {60, 30}, 10, Bgr("green"));
  DrawRect(img, {400, 200}, {60, 30}, 80, Bgr("yellow"));
  const DetectionResult r = perception.Detect(img);
  EXPECT_EQ(Count(r, "green"), 1);
  EXPECT_EQ(r.bricks.size(), 1u);
}

}  // namespace
}  // namespace brickkit
