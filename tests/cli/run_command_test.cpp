// brickkit run through the binary: the exit codes and messages of DESIGN.md, and the report.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "test_util.hpp"

namespace brickkit {
namespace {

using testing::RunBrickkit;
using testing::SourcePath;

const std::string kScene = " --scene " + SourcePath("scenes/demo1_simple.yaml");

TEST(RunCommand, BadInputExitsTwoAndNamesIt) {
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {kScene + " --red -1", "--red"},
      {kScene + " --red two", "'two' is not a whole number"},
      {kScene + " --want teal=2", "unknown colour 'teal'"},
      {kScene + " --red 1 --backend moon", "unknown backend 'moon'"},
      {kScene + " --red 1 --speed warp", "unknown speed 'warp'"},
      {" --scene /nonexistent.yaml --red 1", "/nonexistent.yaml"},
      {kScene + " --order /nonexistent.json", "/nonexistent.json"},
      {kScene + " --red 30", "capacity"},
      {kScene + " --red 1 --faults sneeze", "unknown fault 'sneeze'"},
      {kScene + " < /dev/null", "no order"},
  };
  for (const Case& c : cases) {
    const auto r = RunBrickkit("run" + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
  }
}

TEST(RunCommand, FrankaWithoutLibfrankaExitsThree) {
  const auto r = RunBrickkit("run" + kScene + " --red 1 --backend franka");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("built without libfranka"), std::string::npos) << r.output;
}

TEST(RunCommand, AKitInSimulationWritesItsReport) {
  const auto dir = testing::TempDir("run_report");
  const std::string report = (dir / "report.json").string();
  const auto r = RunBrickkit("run" + kScene + " --red 1 --blue 1 --seed 31 --report " + report +
                             " --frames " + (dir / "frames").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("pick 1: red"), std::string::npos) << r.output;
  std::ifstream in(report);
  const nlohmann::json j = nlohmann::json::parse(in);
  for (const char* k : {"order", "fulfilled", "delivered", "bin_truth", "picks", "sim_time_s",
                        "wall_time_s", "mean_cycle_s", "limit_violations", "errors"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_TRUE(j["fulfilled"].get<bool>());
  EXPECT_EQ(j["bin_truth"], j["order"]);
  for (const char* phase : {"perceive", "plan", "approach", "grasp", "lift", "transfer", "release"})
    EXPECT_TRUE(j["picks"][0]["phases_s"].contains(phase)) << phase;
  EXPECT_FALSE(std::filesystem::is_empty(dir / "frames"));
}

TEST(RunCommand, AVideoOfTheRunIsWrittenWhole) {
  const auto dir = testing::TempDir("run_video");
  const std::string video = (dir / "run.mp4").string();
  const auto r = RunBrickkit("run" + kScene + " --red 1 --seed 32 --video " + video);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_GT(std::filesystem::file_size(video), 10000u);
  // Nothing but the video is left in the folder (no temporary file).
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1);
}

}  // namespace
}  // namespace brickkit
