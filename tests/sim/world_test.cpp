// The simulated world: scene files, generation, compilation, settling, drops and the bin.
#include <gtest/gtest.h>

#include <cmath>

#include "brickkit/scene.hpp"
#include "brickkit/sim_world.hpp"
#include "brickkit/truth.hpp"
#include "brickkit/world.hpp"
#include "test_util.hpp"

namespace brickkit {
namespace {

using testing::SourcePath;

const char* kScenes[] = {"demo1_simple", "demo2_shapes", "demo3_clutter",
                         "demo4_cobot",  "lighting",     "regression"};

SceneSpec Scene(const std::string& name) {
  return LoadSceneSpec(SourcePath("scenes/" + name + ".yaml"));
}

TEST(World, EveryShippedSceneCompilesWithoutMujocoWarnings) {
  for (const char* name : kScenes) {
    for (uint64_t seed : {0, 1, 2}) {
      SimWorld sim(GenerateWorld(Scene(name), seed));
      EXPECT_TRUE(sim.compile_warnings().empty())
          << name << " seed " << seed << ": " << sim.compile_warnings().front();
    }
  }
}

TEST(World, CompileErrorNamesTheModel) {
  try {
    CompileMjcf("broken.xml", "<mujoco><worldbody><geom type=\"box\"/></worldbody>", {});
    FAIL() << "a malformed model compiled";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("broken.xml"), std::string::npos) << e.what();
  }
}

TEST(World, SameSeedSameWorldOtherSeedOtherWorld) {
  const SceneSpec spec = Scene("regression");
  const std::string a = WorldToMjcf(GenerateWorld(spec, 42));
  const std::string b = WorldToMjcf(GenerateWorld(spec, 42));
  const std::string c = WorldToMjcf(GenerateWorld(spec, 43));
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(World, CountsStayWithinTheirRanges) {
  const SceneSpec spec = Scene("demo3_clutter");
  for (uint64_t seed = 0; seed < 30; ++seed) {
    const World w = GenerateWorld(spec, seed);
    int red = 0, blue = 0;
    for (const PlacedBrick& b : w.bricks) (b.colour == "red" ? red : blue) += 1;
    EXPECT_GE(red, 4);
    EXPECT_LE(red, 6);
    EXPECT_GE(blue, 4);
    EXPECT_LE(blue, 6);
    for (const PlacedBrick& b : w.bricks) {
      EXPECT_GE(b.position.x(), spec.region_x[0] - 0.05);
      EXPECT_LE(b.position.x(), spec.region_x[1] + 0.05);
    }
  }
}

// Every brick of every family lies flat and still on the table once the world has settled.
TEST(World, BricksAreAtRestOnTheTableAfterSettling) {
  for (const char* name : kScenes) {
    for (uint64_t seed = 100; seed < 106; ++seed) {
      SimWorld sim(GenerateWorld(Scene(name), seed));
      sim.Settle();
      for (const PlacedBrick& b : sim.world().bricks) {
        if (b.staged()) continue;
        const SimWorld::BrickState s = sim.brick(b.id);
        SCOPED_TRACE(std::string(name) + " seed " + std::to_string(seed) + " brick " +
                     std::to_string(b.id));
        EXPECT_LT(s.velocity.norm(), 1e-3);
        EXPECT_LT(s.angular.norm(), 2e-2);
        EXPECT_NEAR(s.pose.translation().z(), 0.5 * b.size.height, 1e-3);
        EXPECT_GT(s.pose.linear()(2, 2), 0.999);  // upright
        EXPECT_LT((s.pose.translation().head<2>() - b.position.head<2>()).norm(), 2e-3);
      }
    }
  }
}

TEST(World, TouchingClustersReallyTouch) {
  const SceneSpec spec = Scene("demo3_clutter");
  int clusters_seen = 0;
  for (uint64_t seed = 0; seed < 10; ++seed) {
    const World w = GenerateWorld(spec, seed);
    for (const PlacedBrick& a : w.bricks) {
      if (a.cluster < 0) continue;
      // Each clustered brick shares an edge with another of its cluster: the members share
      // a yaw, so the gap between two is that of axis-aligned rectangles in the brick's frame.
      double nearest = 1e9;
      const Eigen::Rotation2Dd to_a(-a.yaw);
      for (const PlacedBrick& b : w.bricks) {
        if (b.id == a.id || b.cluster != a.cluster) continue;
        const Eigen::Vector2d d = (to_a * (b.position - a.position).head<2>()).cwiseAbs();
        nearest = std::min(nearest, std::max(d.x() - 0.5 * (a.size.length + b.size.length),
                                             d.y() - 0.5 * (a.size.width + b.size.width)));
      }
      EXPECT_GT(nearest, 0.0) << "overlap: seed " << seed << " brick " << a.id;
      EXPECT_LT(nearest, 0.001) << "seed " << seed << " brick " << a.id;
      ++clusters_seen;
    }
  }
  EXPECT_GT(clusters_seen, 10);
}

TEST(World, ABrickDroppedAboveTheBinLandsInIt) {
  SceneSpec spec = Scene("demo1_simple");
  spec.events = {{0.1, "red", "2x4", spec.bin.centre + Eigen::Vector2d(0.02, -0.01), 30, 0}};
  // A drop point over the bin is not a table drop of a person, but the physics is the same.
  SimWorld sim(GenerateWorld(spec, 7));
  sim.Settle();
  const int id = static_cast<int>(sim.world().bricks.size()) - 1;
  EXPECT_FALSE(sim.dropped(id));
  EXPECT_EQ(BinContents(sim).count("red"), 0u);
  sim.Step(static_cast<int>(1.0 / sim.model()->opt.timestep));
  EXPECT_TRUE(sim.dropped(id));
  const SimWorld::BrickState s = sim.brick(id);
  const double floor_top = spec.bin.wall;
  EXPECT_NEAR(s.pose.translation().z(), floor_top + 0.5 * 0.0096, 1.5e-3);
  EXPECT_LT(s.velocity.norm(), 1e-2);
  EXPECT_EQ(BinContents(sim).at("red"), 1);
}

TEST(World, ScheduledDropsHappenAtTheirTime) {
  SimWorld sim(GenerateWorld(Scene("demo4_cobot"), 3));
  sim.Settle();
  const auto& events = sim.world().scene.events;
  ASSERT_FALSE(events.empty());
  const size_t on_table_at_start = BrickTruths(sim).size();
  const int first = static_cast<int>(sim.world().bricks.size() - events.size());
  const double dt = sim.model()->opt.timestep;
  sim.Step(static_cast<int>((events[0].time_s - 0.1) / dt));
  EXPECT_FALSE(sim.dropped(first));
  EXPECT_EQ(BrickTruths(sim).size(), on_table_at_start);
  sim.Step(static_cast<int>(1.0 / dt));
  EXPECT_TRUE(sim.dropped(first));
  EXPECT_EQ(BrickTruths(sim).size(), on_table_at_start + 1);
  const SimWorld::BrickState s = sim.brick(first);
  EXPECT_LT((s.pose.translation().head<2>() - events[0].xy).norm(), 0.01);
  EXPECT_NEAR(s.pose.translation().z(), 0.0048, 1e-3);
}

}  // namespace
}  // namespace brickkit
