// Bricks of one colour touching end to end in a line, 0.4 mm apart as the scenes' clusters,
// settled in MuJoCo and rendered (OSMesa) by a camera whose pixels integrate their area (4 x 4
// samples each), then detected: the seams between them decide what the outline alone cannot.
// Rows.* lays rows that are no family brick, at the scenes' one sample a pixel too.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "brickkit/brick_family.hpp"
#include "brickkit/offscreen_renderer.hpp"
#include "brickkit/perception.hpp"
#include "brickkit/scene.hpp"
#include "brickkit/sim_world.hpp"
#include "test_util.hpp"

namespace brickkit {
namespace {

constexpr double kGap = 0.0004;  // m
constexpr int kSupersample = 4;

// A scene's first bricks (of its world at seed), all of the first one's colour, resized to
// `sizes`; the others left out. Lay() puts them end to end along a direction, the line
// centred where the first brick was, and detects them.
class LineOfBricks {
 public:
  LineOfBricks(const std::vector<std::string>& sizes, const std::string& scene = "demo1_simple",
               uint64_t seed = 1, PerceptionConfig config = DefaultPerceptionConfig(),
               int supersample = kSupersample)
      : sizes_(sizes), config_(std::move(config)) {
    World w = GenerateWorld(LoadSceneSpec(testing::SourcePath("scenes/" + scene + ".yaml")), seed);
    w.scene.camera.supersample = supersample;
    EXPECT_GE(w.bricks.size(), sizes.size());
    w.bricks.resize(sizes.size());
    for (size_t i = 0; i < sizes.size(); ++i) {
      w.bricks[i].size = BrickSizeByName(sizes[i]);
      w.bricks[i].colour = w.bricks[0].colour;
    }
    colour_ = w.bricks[0].colour;
    mid_ = w.bricks[0].position;
    sim_ = std::make_unique<SimWorld>(w);
    renderer_ = std::make_unique<OffscreenRenderer>(sim_->model(), sim_->camera().width,
                                                    sim_->camera().height, supersample);
  }

  struct Seen {
    std::vector<Eigen::Vector3d> centres;  // truth, as settled
    std::vector<Brick> bricks;             // detections of their colour near the line
    std::vector<std::string> rejected;     // why blobs of their colour were not bricks
  };

  Seen Lay(double yaw) {
    double total = kGap * (sizes_.size() - 1);
    for (const std::string& s : sizes_) total += BrickSizeByName(s).length;
    const Eigen::Vector3d dir(std::cos(yaw), std::sin(yaw), 0);
    double at = -0.5 * total;
    for (size_t i = 0; i < sizes_.size(); ++i) {
      const double l = BrickSizeByName(sizes_[i]).length;
      const Eigen::Vector3d c = mid_ + (at + 0.5 * l) * dir;
      sim_->MoveBrick(int(i), {c.x(), c.y(), 0.5 * kBrickHeight + 0.0005}, yaw);
      at += l + kGap;
    }
    sim_->Settle();
    Seen out;
    for (size_t i = 0; i < sizes_.size(); ++i)
      out.centres.push_back(sim_->brick(int(i)).pose.translation());
    cv::Mat bgr, depth;
    renderer_->Render(sim_->model(), sim_->data(), sim_->camera_id(), &bgr, &depth);
    const CameraModel camera = sim_->camera();
    const DetectionResult r = Perception(config_).Detect(bgr, &camera, depth);
    for (const Brick& b : r.bricks) {
      if (b.colour == colour_ && b.has_pose &&
          (b.centre_B - mid_).head<2>().norm() < 0.5 * total + 0.03)
        out.bricks.push_back(b);
    }
    for (const Rejection& j : r.rejected)
      if (j.colour == colour_) out.rejected.push_back(j.reason);
    return out;
  }

  // Whether each brick of the line is detected once, of its size (or the name given), its
  // centre within 2 mm.
  bool EachBrickSeen(const Seen& s, const std::vector<std::string>& names = {}) const {
    if (s.bricks.size() != sizes_.size()) return false;
    for (size_t i = 0; i < sizes_.size(); ++i) {
      bool found = false;
      for (const Brick& b : s.bricks) {
        const std::string& name = names.empty() ? sizes_[i] : names[i];
        found = found || (b.size == name && (b.centre_B - s.centres[i]).head<2>().norm() < 0.002);
      }
      if (!found) return false;
    }
    return true;
  }

 private:
  std::vector<std::string> sizes_;
  PerceptionConfig config_;
  std::string colour_;
  Eigen::Vector3d mid_;
  std::unique_ptr<SimWorld> sim_;
  std::unique_ptr<OffscreenRenderer> renderer_;
};

// n turns over a half turn (a top's lines repeat after one).
std::vector<double> Turns(int n) {
  std::vector<double> yaws;
  for (int i = 0; i < n; ++i) yaws.push_back(0.05 + M_PI * i / n);
  return yaws;
}

std::string Describe(const std::vector<std::string>& sizes, double yaw) {
  std::string s;
  for (const std::string& n : sizes) s += (s.empty() ? "" : " + ") + n;
  return s + " at yaw " + std::to_string(yaw);
}

TEST(Seams, AFamilyBrickAloneIsNotCut) {
  // demo1's light, and two of the lighting family's low lights, whose studs shade the lines
  // between them unevenly (read without the lines' spread, kZ = 0 in seam_cut.cpp, a 2x4 at
  // yaw 2.80 under seed 7004's and a 2x6 at yaw 3.00 under seed 16003's are cut).
  struct Case {
    std::string scene;
    uint64_t seed;
    int turns;
    std::vector<std::string> sizes;
  };
  for (const Case& c :
       {Case{"demo1_simple", 1, 8, {"2x4", "2x6"}}, Case{"lighting", 7004, 16, {"2x4"}},
        Case{"lighting", 16003, 16, {"2x6"}}}) {
    for (const std::string& size : c.sizes) {
      LineOfBricks line({size}, c.scene, c.seed);
      for (const double yaw : Turns(c.turns)) {
        EXPECT_TRUE(line.EachBrickSeen(line.Lay(yaw)))
            << c.scene << " seed " << c.seed << ", " << Describe({size}, yaw);
      }
    }
  }
}

TEST(Seams, TwoBricksInLineThatMakeAFamilyBrickAreSeenApartWhereTheSeamShows) {
  // Under demo1's light the seam shows at some turns only (the gap is seen into at a slant:
  // a side face, lit or not, or the table); elsewhere the pair reads as the one larger brick,
  // as the outline says, never as bricks of other sizes. Seen apart at 4 and 3 of the 8 turns
  // (with no seams read, 0 and 1).
  for (const std::vector<std::string>& sizes :
       std::vector<std::vector<std::string>>{{"2x2", "2x2"}, {"2x2", "2x4"}}) {
    LineOfBricks line(sizes);
    int apart = 0;
    for (const double yaw : Turns(8)) {
      const LineOfBricks::Seen s = line.Lay(yaw);
      if (line.EachBrickSeen(s)) {
        ++apart;
        continue;
      }
      const std::string whole = sizes[1] == "2x2" ? "2x4" : "2x6";
      ASSERT_EQ(s.bricks.size(), 1u) << Describe(sizes, yaw);
      EXPECT_EQ(s.bricks[0].size, whole) << Describe(sizes, yaw);
    }
    EXPECT_GE(apart, 2) << sizes[0] + " + " + sizes[1] << ": seen apart at " << apart
                        << " of 8 turns";
  }
}

TEST(Seams, ARowOfBricksIsReadInTheOrderItsSeamsShow) {
  // A 2x4 and a 2x3, or a 2x3 and a 2x4: the same outline, 2 x 7 studs, no family brick.
  for (const std::vector<std::string>& sizes :
       std::vector<std::vector<std::string>>{{"2x4", "2x3"}, {"2x3", "2x4"}}) {
    LineOfBricks line(sizes);
    for (const double yaw : Turns(8)) {
      const LineOfBricks::Seen s = line.Lay(yaw);
      std::string what;
      for (const Brick& b : s.bricks) what += " [" + b.size + " " + b.note + "]";
      for (const std::string& why : s.rejected) what += " [rejected: " + why + "]";
      EXPECT_TRUE(line.EachBrickSeen(s)) << Describe(sizes, yaw) << ":" << what;
    }
  }
}

TEST(Rows, TwoBricksOneStudWideEndToEndAreReadAsTwo) {
  // Two 1x4 end to end: a bar of 1 x 8 studs, no family brick, about 5 px wide. Its edge
  // pixels cost it more of its rectangle than a wider row's do, and its width is measured short
  // at some turns (geometry.cpp, kThinRowFillMin and kThinAspectAllowance). Held to a wider row's
  // fill, it was read as touching bricks not split at 5 of these 8 turns at either sampling;
  // held to a wider part's aspect, rejected as too elongated at 2 at one sample a pixel.
  for (const int supersample : {1, kSupersample}) {
    LineOfBricks line({"1x4", "1x4"}, "demo1_simple", 1, DefaultPerceptionConfig(), supersample);
    for (const double yaw : Turns(8)) {
      const LineOfBricks::Seen s = line.Lay(yaw);
      std::string what;
      for (const Brick& b : s.bricks) what += " [" + b.size + " " + b.note + "]";
      for (const std::string& why : s.rejected) what += " [rejected: " + why + "]";
      EXPECT_TRUE(line.EachBrickSeen(s))
          << Describe({"1x4", "1x4"}, yaw) << ", " << supersample << " samples a pixel:" << what;
    }
  }
}

TEST(Rows, BricksThatMakeAnUnstockedSizeAreReadAsTheStockedOnes) {
  // Two 2x3, or a 2x2 and a 2x4, end to end have a 2x6's outline. demo3_clutter stocks no 2x6,
  // and a run narrows the family to the scene's sizes (KeepStockedFamily): the outline is then
  // a row of two, cut where its seam is likeliest. At the scenes' one sample a pixel the two
  // are found, each within 2 mm, at 7 and at 8 of these 8 turns (the other: a 2x2 and a 2x4
  // for the two 2x3); with the whole family, at 2 and 2 (the rest: one 2x6).
  PerceptionConfig stocked = DefaultPerceptionConfig();
  KeepStockedFamily(
      SceneBrickSizes(LoadSceneSpec(testing::SourcePath("scenes/demo3_clutter.yaml"))),
      "demo3_clutter", &stocked);
  for (const std::vector<std::string>& sizes :
       std::vector<std::vector<std::string>>{{"2x3", "2x3"}, {"2x2", "2x4"}}) {
    LineOfBricks line(sizes, "demo1_simple", 1, stocked, 1);
    LineOfBricks whole(sizes, "demo1_simple", 1, DefaultPerceptionConfig(), 1);
    int apart = 0, apart_whole = 0;
    for (const double yaw : Turns(8)) {
      const LineOfBricks::Seen s = line.Lay(yaw);
      std::string what;
      for (const Brick& b : s.bricks) what += " [" + b.size + " " + b.note + "]";
      EXPECT_EQ(s.bricks.size(), 2u) << Describe(sizes, yaw) << ":" << what;
      apart += line.EachBrickSeen(s);
      apart_whole += whole.EachBrickSeen(whole.Lay(yaw));
    }
    EXPECT_GE(apart, 7) << Describe(sizes, 0) << ": seen apart at " << apart << " of 8 turns";
    EXPECT_GT(apart, apart_whole) << Describe(sizes, 0);
  }
}

TEST(Seams, TheDemoScenesBricksAreAllReadWhole) {
  // demo1 seed 1 (the README's demo) holds seven 2x4 and nothing else; a red one lies square
  // to the pixels, where a stud gap's aliasing once read as a seam with depth.
  const World w = GenerateWorld(LoadSceneSpec(testing::SourcePath("scenes/demo1_simple.yaml")), 1);
  SimWorld sim(w);
  sim.Settle();
  OffscreenRenderer renderer(sim.model(), sim.camera().width, sim.camera().height);
  cv::Mat bgr, depth;
  renderer.Render(sim.model(), sim.data(), sim.camera_id(), &bgr, &depth);
  const CameraModel camera = sim.camera();
  for (const bool with_depth : {false, true}) {
    const DetectionResult r = Perception().Detect(bgr, &camera, with_depth ? depth : cv::Mat());
    EXPECT_EQ(r.bricks.size(), w.bricks.size()) << (with_depth ? "with depth" : "colour");
    for (const Brick& b : r.bricks)
      EXPECT_EQ(b.size, "2x4") << b.colour << " at " << b.u << ", " << b.v << " ("
                               << (with_depth ? "with depth" : "colour") << ")";
  }
}

TEST(Seams, AFamilyNamedOtherwiseIsReadWithoutSeams) {
  // A configured family may name its members as it likes: no studs are read from such names,
  // and no seam either (nor does Detect fail on them).
  PerceptionConfig config = DefaultPerceptionConfig();
  config.family = {{"slab", 0.0318, 0.0158, 0.0096}, {"bar", 0.0238, 0.0158, 0.0096}};
  LineOfBricks alone({"2x4"}, "demo1_simple", 1, config);
  LineOfBricks row({"2x4", "2x3"}, "demo1_simple", 1, config);
  for (const double yaw : Turns(2)) {
    EXPECT_TRUE(alone.EachBrickSeen(alone.Lay(yaw), {"slab"})) << Describe({"2x4"}, yaw);
    EXPECT_EQ(row.Lay(yaw).bricks.size(), 2u) << Describe({"2x4", "2x3"}, yaw);
  }
}

}  // namespace
}  // namespace brickkit
