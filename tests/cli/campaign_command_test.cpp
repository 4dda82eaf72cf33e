// brickkit campaign through the binary: bad input, the CI gate (12 demo1 trials on 2 jobs),
// shards and their merge; and the summary's rules (wrong kits, detection) on made-up records.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "cli/campaign_summary.hpp"
#include "test_util.hpp"

namespace brickkit {
namespace {

using nlohmann::json;
using testing::RunBrickkit;
using testing::SourcePath;
using testing::TempDir;

const std::string kScene = " --scene " + SourcePath("scenes/demo1_simple.yaml");

json ReadJson(const std::filesystem::path& file) {
  std::ifstream in(file);
  return json::parse(in);
}

std::vector<json> ReadLines(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::vector<json> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(json::parse(line));
  return lines;
}

TEST(CampaignCommand, BadInputExitsTwoAndNamesIt) {
  const std::string out = " --out " + TempDir("campaign_bad").string();
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {kScene + " --trials 0" + out, "--trials"},
      {kScene + " --trials many" + out, "--trials"},
      {kScene + out, "--trials"},
      {" --trials 2" + out, "--scene"},
      {kScene + " --trials 2 --jobs 0" + out, "--jobs"},
      {kScene + " --trials 2 --shard 2/2" + out, "--shard"},
      {kScene + " --trials 2 --shard 1" + out, "--shard"},
      {kScene + " --trials 2 --shard -1/2" + out, "--shard"},
      {kScene + " --trials 1 --shard 1/2" + out, "holds no seed"},
      {kScene + " --trials 2 --faults slip,sneeze" + out, "unknown fault 'sneeze'"},
      {" --scene /nonexistent.yaml --trials 2" + out, "/nonexistent.yaml"},
      {kScene + " --trials 2 --red 30" + out, "capacity"},
      {kScene + " --trials 2", "--out"},
      {kScene + " --trials 2 --out /dev/null/x", "--out"},
      {" --merge /nonexistent_shard" + out, "/nonexistent_shard/trials.jsonl"},
  };
  for (const Case& c : cases) {
    const auto r = RunBrickkit("campaign" + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
  }
}

// The regression gate of CI: a family that passes, with thresholds.
TEST(CampaignCommand, TwelveDemo1TrialsOnTwoJobsPassTheGate) {
  const auto dir = TempDir("campaign_gate");
  const auto r =
      RunBrickkit("campaign" + kScene + " --trials 12 --seed0 1 --jobs 2 --out " + dir.string());
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.output;
  EXPECT_NE(r.output.find("12/12"), std::string::npos) << r.output;  // the progress bar's end
  EXPECT_NE(r.output.find("ETA"), std::string::npos) << r.output;
  const json s = ReadJson(dir / "summary.json");
  EXPECT_EQ(s["trials"], 12);
  EXPECT_GE(s["fulfilled"].get<int>(), 11) << s.dump(2);
  EXPECT_EQ(s["wrong_kits"], 0) << s.dump(2);
  EXPECT_GT(s["mean_cycle_s"].get<double>(), 1.0);
  EXPECT_GE(s["p95_cycle_s"].get<double>(), s["mean_cycle_s"].get<double>());
  EXPECT_EQ(s["by_family"]["demo1"]["trials"], 12);
  const std::vector<json> trials = ReadLines(dir / "trials.jsonl");
  ASSERT_EQ(trials.size(), 12u);
  for (size_t i = 0; i < trials.size(); ++i) {
    EXPECT_EQ(trials[i]["seed"], 1 + i);
    EXPECT_FALSE(trials[i]["order"].empty());
    EXPECT_TRUE(trials[i].contains("bin_truth"));
  }
  std::ifstream html(dir / "report.html");
  const std::string page((std::istreambuf_iterator<char>(html)), {});
  EXPECT_NE(page.find("<svg"), std::string::npos);
  EXPECT_EQ(page.find("src='http"), std::string::npos);  // self-contained
}

// The fault gate of CI: every kind of fault, each detected from the report, no wrong kit.
TEST(CampaignCommand, EightFaultTrialsAreAllDetectedAndNoneGoesWrong) {
  const auto dir = TempDir("campaign_faults");
  const auto r = RunBrickkit("campaign" + kScene +
                             " --trials 8 --seed0 3300 --jobs 2 --red 2 --blue 2"
                             " --faults slip,drop,blackout,freeze,add,remove,disconnect --out " +
                             dir.string());
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.output;
  const json s = ReadJson(dir / "summary.json");
  EXPECT_EQ(s["trials"], 8);
  EXPECT_EQ(s["faults_injected"], 8) << s.dump(2);
  EXPECT_EQ(s["faults_undetected"], 0) << s.dump(2);
  EXPECT_EQ(s["wrong_kits"], 0) << s.dump(2);
  EXPECT_GE(s["fulfilled"].get<int>(), 7) << s.dump(2);
  EXPECT_GE(s["by_fault"].size(), 4u) << "the seeds draw several kinds";
}

TEST(CampaignCommand, ShardsMergeIntoTheWholeCampaign) {
  const auto dir = TempDir("campaign_shards");
  const std::string common = "campaign" + kScene + " --trials 4 --seed0 20 --jobs 2";
  for (const char* k : {"0", "1"}) {
    const auto r = RunBrickkit(common + " --shard " + k + "/2 --out " + (dir / k).string());
    ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.output;
    EXPECT_EQ(ReadJson(dir / k / "summary.json")["trials"], 2);
  }
  const auto r = RunBrickkit("campaign --merge " + (dir / "0").string() + " " +
                             (dir / "1").string() + " --out " + (dir / "all").string());
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.output;
  const json s = ReadJson(dir / "all" / "summary.json");
  EXPECT_EQ(s["trials"], 4);
  EXPECT_EQ(s["fulfilled"].get<int>(),
            ReadJson(dir / "0" / "summary.json")["fulfilled"].get<int>() +
                ReadJson(dir / "1" / "summary.json")["fulfilled"].get<int>());
  std::set<int> seeds;
  for (const json& t : ReadLines(dir / "all" / "trials.jsonl")) seeds.insert(t["seed"].get<int>());
  EXPECT_EQ(seeds, (std::set<int>{20, 21, 22, 23}));
  EXPECT_TRUE(std::filesystem::exists(dir / "all" / "report.html"));

  const auto twice = RunBrickkit("campaign --merge " + (dir / "0").string() + " " +
                                 (dir / "0").string() + " --out " + (dir / "dup").string());
  EXPECT_EQ(twice.exit_code, 2) << twice.output;
  EXPECT_NE(twice.output.find("seed 20 is in both"), std::string::npos) << twice.output;
}

json Record(int seed, const std::string& outcome, bool wrong, json fault = nullptr) {
  return {{"seed", seed},     {"family", "f"},  {"outcome", outcome}, {"wrong_kit", wrong},
          {"cycle_s", {1.0}}, {"fault", fault}, {"reason", outcome}};
}

TEST(CampaignSummary, WrongKitsAreKitsTheReportGotWrong) {
  const json order = {{"red", 2}};
  EXPECT_FALSE(cli::IsWrongKit({{"order", order}, {"fulfilled", true}, {"bin_truth", order}}));
  EXPECT_TRUE(cli::IsWrongKit(
      {{"order", order}, {"fulfilled", true}, {"bin_truth", {{"red", 1}}}}));  // a lie
  EXPECT_TRUE(cli::IsWrongKit(
      {{"order", order}, {"fulfilled", true}, {"bin_truth", {{"red", 2}, {"blue", 1}}}}));
  const json extra = {{"red", 3}};  // not fulfilled, but an extra brick nobody reported
  EXPECT_TRUE(cli::IsWrongKit({{"order", order}, {"fulfilled", false}, {"bin_truth", extra}}));
  EXPECT_FALSE(cli::IsWrongKit({{"order", order},
                                {"fulfilled", false},
                                {"bin_truth", extra},
                                {"errors", {"the bin holds 3 red (ordered 2)"}}}));
  EXPECT_FALSE(cli::IsWrongKit(  // short and says so: a failure, not a wrong kit
      {{"order", order}, {"fulfilled", false}, {"bin_truth", {{"red", 1}}}}));
}

TEST(CampaignSummary, FaultsAreDetectedFromTheReportOnly) {
  const json slipped = {{"picks", {{{"outcome", "slipped"}}, {{"outcome", "placed"}}}}};
  const json clean = {{"picks", {{{"outcome", "placed"}}}}, {"warnings", json::array()}};
  EXPECT_TRUE(cli::FaultDetected("slip", slipped, 0, false));
  EXPECT_FALSE(cli::FaultDetected("drop", clean, 0, false));
  EXPECT_TRUE(cli::FaultDetected("blackout", {{"warnings", {"capture 1: black frame"}}}, 0, false));
  EXPECT_FALSE(cli::FaultDetected("freeze", clean, 0, false));
  EXPECT_TRUE(cli::FaultDetected("disconnect", clean, 3, false));
  // A lost link that was reconnected is detected by the report's count, not by an exit code.
  EXPECT_FALSE(cli::FaultDetected("disconnect", clean, 0, false));
  EXPECT_TRUE(cli::FaultDetected("timeout", {{"reconnects", 1}}, 0, false));
  EXPECT_FALSE(cli::FaultDetected("remove", clean, 0, true));
  // remove: a pick placed from where the brick was taken is a brick counted that was not there.
  FaultRecord removed;
  removed.xy = Eigen::Vector2d(0.40, 0.10);
  const json placed_there = {
      {"picks", {{{"outcome", "placed"}, {"target", {0.405, 0.10, 0.012}}}}}};
  const json missed_there = {{"picks",
                              {{{"outcome", "missed"}, {"target", {0.405, 0.10, 0.012}}},
                               {{"outcome", "placed"}, {"target", {0.50, -0.10, 0.012}}}}}};
  EXPECT_FALSE(cli::FaultDetected("remove", placed_there, 0, false, removed));
  EXPECT_TRUE(cli::FaultDetected("remove", missed_there, 0, false, removed));
  // add: seen by the controller's perception, or counted in the bin; otherwise not.
  EXPECT_TRUE(cli::FaultDetected("add", clean, 0, false, {}, true));
  EXPECT_FALSE(cli::FaultDetected("add", clean, 0, false, {}, false));
  EXPECT_TRUE(cli::FaultDetected("add", {{"errors", {"the bin holds 3 red (ordered 2)"}}}, 0, false,
                                 {}, false));
  EXPECT_FALSE(cli::FaultDetected("latency", clean, 0, false));
  // take: detected unless the kit is claimed whole without the brick taken (a wrong kit).
  EXPECT_TRUE(cli::FaultDetected("take", clean, 1, false));
  EXPECT_FALSE(cli::FaultDetected("take", clean, 0, true));
}

TEST(CampaignSummary, CountsFailuresFaultsAndCycleTimes) {
  const json slip = {{"kind", "slip"}, {"injected", true}, {"detected", true}};
  const json quiet = {{"kind", "drop"}, {"injected", true}, {"detected", false}};
  const json never = {{"kind", "drop"}, {"injected", false}, {"detected", false}};
  const json s =
      cli::Summarise({Record(1, "fulfilled", false, slip), Record(2, "wrong_kit", true, quiet),
                      Record(3, "not_fulfilled", false, never)});
  EXPECT_EQ(s["trials"], 3);
  EXPECT_EQ(s["fulfilled"], 1);
  EXPECT_EQ(s["wrong_kits"], 1);
  EXPECT_EQ(s["failures"].size(), 2u);
  EXPECT_EQ(s["failures"][0]["seed"], 2);
  EXPECT_EQ(s["faults_injected"], 2);
  EXPECT_EQ(s["faults_undetected"], 1);
  EXPECT_EQ(s["by_fault"]["drop"]["trials"], 2);
  EXPECT_EQ(s["by_family"]["f"]["fulfilled"], 1);
  EXPECT_DOUBLE_EQ(s["mean_cycle_s"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(s["p95_cycle_s"].get<double>(), 1.0);
}

}  // namespace
}  // namespace brickkit
