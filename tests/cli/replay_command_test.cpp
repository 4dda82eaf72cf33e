// brickkit run --record and brickkit replay through the binary, on a real simulated kit: a
// recording replays with no differences; a changed cell or an edited decision differs (exit
// 1); a broken recording is bad input naming the file (exit 2).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "test_util.hpp"

namespace brickkit {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::RunBrickkit;
using testing::SourcePath;

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The JSON document printed on stdout (RunBrickkit mixes stderr in after it).
json StdoutJson(const std::string& output) {
  const size_t begin = output.find('{');
  const size_t end = output.rfind("\n}");
  EXPECT_NE(begin, std::string::npos) << output;
  EXPECT_NE(end, std::string::npos) << output;
  return json::parse(output.substr(begin, end + 2 - begin));
}

TEST(ReplayCommand, ARecordedKitReplaysAlikeAndChangesAreReported) {
  const fs::path root = testing::TempDir("replay");
  const fs::path rec = root / "rec";
  const auto run = RunBrickkit("run --scene " + SourcePath("scenes/demo1_simple.yaml") +
                               " --red 1 --blue 1 --seed 31 --record " + rec.string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_FALSE(fs::exists(root / "rec.tmp"));
  const json manifest = json::parse(Read(rec / "manifest.json"));
  EXPECT_EQ(manifest["format"], "brickkit-recording");
  const int frames = manifest["frames"].get<int>();
  EXPECT_GE(frames, 3);  // a look before each pick and the bin at the end
  EXPECT_TRUE(fs::exists(rec / "frames/000000.png"));
  EXPECT_TRUE(fs::exists(rec / "frames/000000_depth.tiff"));
  EXPECT_TRUE(fs::exists(rec / "camera.yaml"));

  {  // Today's code on its own recording: the same decisions.
    SCOPED_TRACE("replay as recorded");
    const auto r = RunBrickkit("replay " + rec.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const json j = StdoutJson(r.output);
    EXPECT_TRUE(j["differences"].empty()) << j.dump(2);
    EXPECT_EQ(j["frames"], frames);
    EXPECT_GE(j["compared"]["perception"].get<int>(), 3);
    EXPECT_GE(j["compared"]["choice"].get<int>(), 2);
    EXPECT_GE(j["compared"]["plan"].get<int>(), 2);
    EXPECT_NE(r.output.find("no differences"), std::string::npos) << r.output;
  }
  {  // A stricter cell (no detection scores 1): no target where the run had one.
    SCOPED_TRACE("replay with min_score 1");
    const std::string cell = std::regex_replace(Read(SourcePath("config/cell.yaml")),
                                                std::regex("min_score: [0-9.]+"), "min_score: 1");
    std::ofstream(root / "strict.yaml") << cell;
    const auto r =
        RunBrickkit("replay " + rec.string() + " --cell " + (root / "strict.yaml").string());
    ASSERT_EQ(r.exit_code, 1) << r.output;
    const json j = StdoutJson(r.output);
    ASSERT_FALSE(j["differences"].empty());
    const json& d = j["differences"][0];
    EXPECT_EQ(d["kind"], "choice");
    EXPECT_EQ(d["recorded"]["chosen"]["colour"], "red");  // red before blue
    EXPECT_TRUE(d["today"]["chosen"].is_null()) << d.dump(2);
    EXPECT_EQ(j["min_score"], 1.0);
  }
  // An edited recording: the first choice's target moved 40 px to the right.
  const fs::path edited = root / "edited";
  fs::copy(rec, edited, fs::copy_options::recursive);
  {
    std::stringstream out;
    std::ifstream in(edited / "decisions.jsonl");
    std::string line;
    bool done = false;
    int frame = -1;
    while (std::getline(in, line)) {
      json d = json::parse(line);
      if (!done && d["kind"] == "choice" && !d["chosen"].is_null()) {
        d["chosen"]["u"] = d["chosen"]["u"].get<double>() + 40;
        frame = d["frame"].get<int>();
        done = true;
      }
      out << d.dump() << "\n";
    }
    ASSERT_TRUE(done);
    in.close();
    std::ofstream(edited / "decisions.jsonl") << out.str();
    SCOPED_TRACE("replay of an edited decision");
    const auto r = RunBrickkit("replay " + edited.string());
    ASSERT_EQ(r.exit_code, 1) << r.output;
    const json j = StdoutJson(r.output);
    ASSERT_EQ(j["differences"].size(), 1u) << j.dump(2);
    EXPECT_EQ(j["differences"][0]["kind"], "choice");
    EXPECT_EQ(j["differences"][0]["frame"], frame);
    EXPECT_NEAR(j["differences"][0]["recorded"]["chosen"]["u"].get<double>() -
                    j["differences"][0]["today"]["chosen"]["u"].get<double>(),
                40, 1e-6);
  }
  {  // A frame file gone: bad input naming it.
    SCOPED_TRACE("a missing frame");
    fs::remove(edited / "frames/000001.png");
    const auto r = RunBrickkit("replay " + edited.string());
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("frames/000001.png"), std::string::npos) << r.output;
  }
  {  // A truncated manifest.
    SCOPED_TRACE("a truncated manifest");
    const std::string text = Read(edited / "manifest.json");
    std::ofstream(edited / "manifest.json") << text.substr(0, text.size() / 2);
    const auto r = RunBrickkit("replay " + edited.string());
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("manifest.json"), std::string::npos) << r.output;
  }
}

TEST(ReplayCommand, BadInputExitsTwoAndNamesIt) {
  const fs::path root = testing::TempDir("replay_bad");
  fs::create_directories(root / "half");  // a recording that never got its manifest
  std::ofstream(root / "half" / "frames.jsonl") << "{}\n";
  fs::create_directories(root / "photos");
  std::ofstream(root / "photos" / "a.png") << "x";
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"replay " + (root / "none").string(), (root / "none").string()},
      {"replay " + (root / "half").string(), (root / "half" / "manifest.json").string()},
      {"replay " + (root / "half").string() + " --strategy random", "--strategy"},
      {"run --scene " + SourcePath("scenes/demo1_simple.yaml") + " --red 1 --record " +
           (root / "photos").string(),
       "not a recording"},
      {"run --scene " + SourcePath("scenes/demo1_simple.yaml") + " --red 1 --record " +
           (root / "no" / "such" / "rec").string(),
       "does not exist"},
  };
  for (const Case& c : cases) {
    const auto r = RunBrickkit(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
  }
  EXPECT_TRUE(fs::exists(root / "photos" / "a.png"));
}

}  // namespace
}  // namespace brickkit
