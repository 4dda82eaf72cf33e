// The cluster fit on drawn masks: touching family bricks that no cut separates are explained as
// a union of family rectangles sharing a yaw, each pixel given to its brick; a blob that one
// brick explains, or that two decompositions explain equally well, is left alone but for the
// bricks they agree on.
#include "perception/cluster_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "perception/blob_split.hpp"

namespace brickkit::perception {
namespace {

constexpr double kPxPerM = 2000;  // a 2x4 (31.8 x 15.8 mm) is 64 x 32 px

// Draws a brick's top face, l x w (m), centred at centre (px), its long side at angle_deg.
void DrawBrick(cv::Mat& mask, cv::Point2f centre, double l, double w, double angle_deg) {
  const cv::RotatedRect r(centre, cv::Size2f(float(l * kPxPerM), float(w * kPxPerM)),
                          float(angle_deg));
  cv::Point2f p[4];
  r.points(p);
  std::vector<cv::Point> poly;
  for (const cv::Point2f& q : p) poly.emplace_back(cvRound(q.x), cvRound(q.y));
  cv::fillConvexPoly(mask, poly, 255);
}

const std::vector<FamilyMember>& Family() {
  static const std::vector<FamilyMember> family = DefaultPerceptionConfig().family;
  return family;
}

const FamilyMember& Member(const std::string& name) {
  for (const FamilyMember& m : Family())
    if (m.name == name) return m;
  throw std::runtime_error("no family member " + name);
}

cv::Point2d Centroid(const cv::Mat& mask) {
  const cv::Moments m = cv::moments(mask, true);
  return {m.m10 / m.m00, m.m01 / m.m00};
}

// A 2x4 with a 2x2 against its long side, overhanging its end by a quarter of the 2x2 (were
// the 2x2 flush with the end, a 2x2 and a 2x4 across would tile the same L), turned by angle:
// two bricks, each at its place with its own pixels.
void ExpectStaircaseFitted(double angle_deg) {
  const FamilyMember &b24 = Member("2x4"), &b22 = Member("2x2");
  const double a = angle_deg * M_PI / 180;
  const cv::Point2d along(std::cos(a), std::sin(a)), across(-std::sin(a), std::cos(a));
  const cv::Point2d c24(100, 100);
  const cv::Point2d c22 = c24 + along * ((0.5 * b24.length - 0.25 * b22.length) * kPxPerM) +
                          across * (0.5 * (b24.width + b22.width) * kPxPerM);
  cv::Mat mask = cv::Mat::zeros(200, 200, CV_8U);
  DrawBrick(mask, cv::Point2f(c24), b24.length, b24.width, angle_deg);
  DrawBrick(mask, cv::Point2f(c22), b22.length, b22.width, angle_deg);
  const std::vector<FittedBrick> fitted = FitCluster(mask, kPxPerM, Family());
  ASSERT_EQ(fitted.size(), 2u) << "angle " << angle_deg;
  // The larger one is the 2x4.
  const bool first_large = cv::countNonZero(fitted[0].mask) > cv::countNonZero(fitted[1].mask);
  const cv::Mat& m24 = fitted[first_large ? 0 : 1].mask;
  const cv::Mat& m22 = fitted[first_large ? 1 : 0].mask;
  const double area24 = b24.length * b24.width * kPxPerM * kPxPerM;
  const double area22 = b22.length * b22.width * kPxPerM * kPxPerM;
  EXPECT_NEAR(cv::countNonZero(m24), area24, 0.08 * area24) << "angle " << angle_deg;
  EXPECT_NEAR(cv::countNonZero(m22), area22, 0.08 * area22) << "angle " << angle_deg;
  EXPECT_LT(cv::norm(Centroid(m24) - c24), 2.0) << "angle " << angle_deg;
  EXPECT_LT(cv::norm(Centroid(m22) - c22), 2.0) << "angle " << angle_deg;
  // Every pixel of the blob goes to one brick.
  EXPECT_EQ(cv::countNonZero(m24 | m22), cv::countNonZero(mask));
  EXPECT_EQ(cv::countNonZero(m24 & m22), 0);
}

TEST(ClusterFit, AStaircaseOfTwoBricksIsFittedAsBoth) {
  for (const double angle : {0.0, 17.0, 30.0, -52.0}) ExpectStaircaseFitted(angle);
}

// Draws an l x w (px) rectangle at angle_deg with its corners to 1/256 px.
void DrawExact(cv::Mat& mask, cv::Point2d centre, double l, double w, double angle_deg) {
  constexpr int kShift = 8;
  const cv::RotatedRect r{cv::Point2f(centre), cv::Size2f(float(l), float(w)), float(angle_deg)};
  cv::Point2f p[4];
  r.points(p);
  std::vector<cv::Point> poly;
  for (const cv::Point2f& q : p)
    poly.emplace_back(cvRound(q.x * (1 << kShift)), cvRound(q.y * (1 << kShift)));
  cv::fillConvexPoly(mask, poly, 255, cv::LINE_8, kShift);
}

TEST(ClusterFit, TheOutlinesEdgesGiveAClustersYaw) {
  // Two family bricks touching side to side or end to end, offset at random along the side
  // they share, at a random yaw, at the overhead camera's scale (a 2x4 about 25 x 13 px).
  constexpr double kCameraPxPerM = 800;
  cv::RNG rng(7);
  double edge_sq = 0, rect_sq = 0, edge_max = 0;
  int n = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const double yaw = rng.uniform(-45.0, 45.0), a = yaw * M_PI / 180;
    const cv::Point2d along(std::cos(a), std::sin(a)), across(-std::sin(a), std::cos(a));
    const FamilyMember& p = Family()[rng.uniform(0, int(Family().size()))];
    const FamilyMember& q = Family()[rng.uniform(0, int(Family().size()))];
    const double pl = p.length * kCameraPxPerM, pw = p.width * kCameraPxPerM;
    const double ql = q.length * kCameraPxPerM, qw = q.width * kCameraPxPerM;
    const cv::Point2d c(100.3, 99.6);
    const cv::Point2d d = rng.uniform(0, 2)
                              ? along * (rng.uniform(-0.5, 0.5) * pl) + across * (0.5 * (pw + qw))
                              : along * (0.5 * (pl + ql)) + across * (rng.uniform(-0.5, 0.5) * pw);
    cv::Mat mask = cv::Mat::zeros(200, 200, CV_8U);
    DrawExact(mask, c, pl, pw, yaw);
    DrawExact(mask, c + d, ql, qw, yaw);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    if (contours.size() != 1) continue;  // a corner-to-corner touch leaves two outlines
    const double edge = std::abs(std::remainder(EdgeYawDeg(contours[0]) - yaw, 90.0));
    const double rect = std::abs(std::remainder(cv::minAreaRect(contours[0]).angle - yaw, 90.0));
    edge_sq += edge * edge, rect_sq += rect * rect, edge_max = std::max(edge_max, edge);
    ++n;
  }
  ASSERT_GT(n, 250);
  const double edge_rms = std::sqrt(edge_sq / n), rect_rms = std::sqrt(rect_sq / n);
  // Measured: the edges 0.68 deg rms (4.5 at most), the rectangle 2.2 deg rms.
  EXPECT_LT(edge_rms, 1.0);
  EXPECT_LT(edge_rms, 0.4 * rect_rms);
  EXPECT_LT(edge_max, 6.0);
}

// At the clutter camera's scale a 1x4 is 5.19 px wide, searched as 5, and its image is wider
// where its edges show. A 2x3, a 1x4 and a 2x2 end to end (clutter 21003), the 1x4 along one
// side of the row and drawn 6.5 px wide, at 11 yaws: with the search with the narrow brick a
// pixel wider, 7 are fitted as those three, each at its place (3 without it; at 10, -40, -62
// and -75 deg neither fits).
TEST(ClusterFit, ARowWithANarrowBrickImagedWideIsFitted) {
  constexpr double kCameraPxPerM = 664.8;
  const std::vector<FamilyMember> family = [] {
    PerceptionConfig c = DefaultPerceptionConfig();
    KeepStockedFamily({"2x2", "2x3", "2x4", "1x4"}, "clutter", &c);
    return c.family;
  }();
  auto member = [&](const std::string& name) {
    for (const FamilyMember& m : family)
      if (m.name == name) return m;
    throw std::runtime_error("no family member " + name);
  };
  const FamilyMember b23 = member("2x3"), b14 = member("1x4"), b22 = member("2x2");
  int fitted_rows = 0;
  for (const double yaw : {0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, -20.0, -40.0, -62.0, -75.0}) {
    const double a = yaw * M_PI / 180, gap = 0.0004;
    const cv::Point2d along(std::cos(a), std::sin(a)), across(-std::sin(a), std::cos(a));
    const cv::Point2d c23(60.2, 59.7);
    const double wide14 = 6.5 / kCameraPxPerM;  // m: the 1x4 as imaged
    const cv::Point2d c14 = c23 + (along * (0.5 * (b23.length + b14.length) + gap) +
                                   across * (0.5 * (b23.width - wide14))) *
                                      kCameraPxPerM;
    const cv::Point2d c22 =
        c23 +
        along * ((0.5 * b23.length + b14.length + 0.5 * b22.length + 2 * gap) * kCameraPxPerM);
    cv::Mat mask = cv::Mat::zeros(120, 120, CV_8U);
    DrawExact(mask, c23, b23.length * kCameraPxPerM, b23.width * kCameraPxPerM, yaw);
    DrawExact(mask, c14, b14.length * kCameraPxPerM, 6.5, yaw);
    DrawExact(mask, c22, b22.length * kCameraPxPerM, b22.width * kCameraPxPerM, yaw);
    const std::vector<FittedBrick> fitted = FitCluster(mask, kCameraPxPerM, family);
    if (fitted.empty()) continue;
    ASSERT_EQ(fitted.size(), 3u) << "yaw " << yaw;
    ++fitted_rows;
    // Each brick's pixels lie about its centre.
    for (const cv::Point2d& c : {c23, c14, c22}) {
      double nearest = 1e9;
      for (const FittedBrick& f : fitted)
        nearest = std::min(nearest, cv::norm(Centroid(f.mask) - c));
      EXPECT_LT(nearest, 1.5) << "yaw " << yaw << ", the brick at " << c;
    }
  }
  EXPECT_GE(fitted_rows, 7);
}

TEST(ClusterFit, ABlobOneBrickExplainsIsLeftWhole) {
  // Two 2x2s side by side are the outline of one 2x4: one brick explains it better.
  const FamilyMember& b22 = Member("2x2");
  cv::Mat mask = cv::Mat::zeros(200, 200, CV_8U);
  const double side = b22.length * kPxPerM;
  DrawBrick(mask, cv::Point2f(100 - 0.5f * float(side), 100), b22.length, b22.width, 0);
  DrawBrick(mask, cv::Point2f(100 + 0.5f * float(side), 100), b22.length, b22.width, 0);
  EXPECT_TRUE(FitCluster(mask, kPxPerM, Family()).empty());
  // A lone 2x6 is no cluster either.
  mask.setTo(0);
  DrawBrick(mask, {100, 100}, Member("2x6").length, Member("2x6").width, 20);
  EXPECT_TRUE(FitCluster(mask, kPxPerM, Family()).empty());
}

TEST(ClusterFit, AnAmbiguousBlobIsLeftWhole) {
  // Two 2x4s side by side make a square, which two 2x4s laid the other way make too: the two
  // fits are equally good, so neither is taken.
  const FamilyMember& b24 = Member("2x4");
  cv::Mat mask = cv::Mat::zeros(200, 200, CV_8U);
  const float half_w = float(0.5 * b24.width * kPxPerM);
  DrawBrick(mask, {100, 100 - half_w}, b24.length, b24.width, 0);
  DrawBrick(mask, {100, 100 + half_w}, b24.length, b24.width, 0);
  EXPECT_TRUE(FitCluster(mask, kPxPerM, Family()).empty());
}

TEST(ClusterFit, OfAnAmbiguousBlobTheBricksEveryFitAgreesOnAreFitted) {
  // A 2x3 and a 2x2 end to end, in either order the same 2 x 5 studs, with a 1x4 along them
  // from one end (clutter 16027): the 1x4 is placed alike by both fits, and fitted; the rest
  // is one part, not certain. (The family is that scene's sizes: with a 1x2 in it, two 2x3
  // across and a 1x2 tile the blob as well, and agree with the others on no brick.)
  const FamilyMember &b23 = Member("2x3"), &b22 = Member("2x2"), &b14 = Member("1x4");
  const std::vector<FamilyMember> family = {b22, b14, b23};
  for (const double angle_deg : {0.0, 17.0, 60.0}) {
    const double a = angle_deg * M_PI / 180;
    const cv::Point2d along(std::cos(a), std::sin(a)), across(-std::sin(a), std::cos(a));
    const cv::Point2d left(70, 100);  // the row's left end, on its axis
    const cv::Point2d c23 = left + along * (0.5 * b23.length * kPxPerM);
    const cv::Point2d c22 = left + along * ((b23.length + 0.5 * b22.length) * kPxPerM);
    const cv::Point2d c14 = left + along * (0.5 * b14.length * kPxPerM) +
                            across * (0.5 * (b23.width + b14.width) * kPxPerM);
    cv::Mat mask = cv::Mat::zeros(200, 200, CV_8U);
    DrawBrick(mask, cv::Point2f(c23), b23.length, b23.width, angle_deg);
    DrawBrick(mask, cv::Point2f(c22), b22.length, b22.width, angle_deg);
    DrawBrick(mask, cv::Point2f(c14), b14.length, b14.width, angle_deg);
    const std::vector<FittedBrick> fitted = FitCluster(mask, kPxPerM, family);
    ASSERT_EQ(fitted.size(), 2u) << "angle " << angle_deg;
    const FittedBrick& sure = fitted[0].certain ? fitted[0] : fitted[1];
    const FittedBrick& rest = fitted[0].certain ? fitted[1] : fitted[0];
    ASSERT_TRUE(sure.certain) << "angle " << angle_deg;
    EXPECT_FALSE(rest.certain) << "angle " << angle_deg;
    const double area14 = b14.length * b14.width * kPxPerM * kPxPerM;
    EXPECT_NEAR(cv::countNonZero(sure.mask), area14, 0.1 * area14) << "angle " << angle_deg;
    EXPECT_LT(cv::norm(Centroid(sure.mask) - c14), 2.0) << "angle " << angle_deg;
    // The rest is the row: its two bricks' pixels.
    const cv::Point2d row = 0.5 * (left + (left + along * ((b23.length + b22.length) * kPxPerM)));
    EXPECT_LT(cv::norm(Centroid(rest.mask) - row), 2.0) << "angle " << angle_deg;
    EXPECT_EQ(cv::countNonZero(sure.mask | rest.mask), cv::countNonZero(mask));
    EXPECT_EQ(cv::countNonZero(sure.mask & rest.mask), 0);
  }
}

// Two bricks placed side by side make one rectangle when their shared side's ends are within a
// pixel of each other's and they touch within a pixel; a step of two pixels along the seam, a
// gap of two across it, or a third brick that sticks out make none.
TEST(ClusterFit, BricksMakeOneRectangleOnlyWhenTheirSidesLineUp) {
  auto fit = [](std::vector<cv::Rect> rects) {
    std::vector<FittedBrick> f(rects.size());
    for (size_t i = 0; i < rects.size(); ++i) f[i].placed = rects[i];
    return f;
  };
  // Two 11 px squares end to end: flush, a pixel's step, a pixel's gap.
  EXPECT_TRUE(MakeOneRectangle(fit({{0, 0, 11, 11}, {11, 0, 11, 11}})));
  EXPECT_TRUE(MakeOneRectangle(fit({{0, 0, 11, 11}, {11, 1, 11, 11}})));
  EXPECT_TRUE(MakeOneRectangle(fit({{0, 0, 11, 11}, {12, 0, 11, 11}})));
  // Two bars side by side, one above the other.
  EXPECT_TRUE(MakeOneRectangle(fit({{0, 0, 22, 5}, {0, 5, 22, 5}})));
  EXPECT_FALSE(MakeOneRectangle(fit({{0, 0, 11, 11}, {11, 2, 11, 11}})));
  EXPECT_FALSE(MakeOneRectangle(fit({{0, 0, 11, 11}, {13, 0, 11, 11}})));
  EXPECT_FALSE(MakeOneRectangle(fit({{0, 0, 22, 5}, {3, 5, 22, 5}})));
  // An L: a square end to end with a bar, and a short bar under the square alone.
  EXPECT_FALSE(MakeOneRectangle(fit({{0, 0, 11, 11}, {11, 0, 16, 11}, {0, 11, 11, 5}})));
  // Three in a row, and a square with a bar across its end and the other square's.
  EXPECT_TRUE(MakeOneRectangle(fit({{0, 0, 11, 11}, {11, 0, 11, 11}, {22, 0, 11, 11}})));
  EXPECT_TRUE(MakeOneRectangle(fit({{0, 0, 11, 11}, {11, 0, 11, 11}, {0, 11, 22, 5}})));
  EXPECT_FALSE(MakeOneRectangle(fit({{0, 0, 11, 11}, {11, 0, 11, 11}, {0, 11, 16, 5}})));
}

}  // namespace
}  // namespace brickkit::perception
