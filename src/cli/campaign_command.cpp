// brickkit campaign --scene FILE --trials N [--seed0 S] [--jobs J] [--shard K/N]
//                   [--faults SPEC] [--red N] [--blue M] [--cell FILE] --out DIR
// brickkit campaign --merge DIR... --out DIR
//
// Trials are seeds seed0 .. seed0+N-1 (the shard K/N, 0 <= K < N, keeps those whose index i
// has i % N == K). Each trial is one `brickkit run` of the scene with that seed: its own
// SimCell (MuJoCo model, data and OSMesa context) on one of J worker threads. Without
// --red/--blue, each seed's order is drawn: for every colour of the scene's brick groups,
// 1 .. (the group's smallest count) bricks, so the table always holds enough.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "brickkit/paths.hpp"
#include "brickkit/rng.hpp"
#include "brickkit/trial.hpp"
#include "cli/campaign_summary.hpp"
#include "cli/cli_util.hpp"
#include "cli/commands.hpp"
#include "core/atomic_file.hpp"

namespace brickkit::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

int ParsePositive(const std::string& text, const std::string& flag) {
  try {
    size_t used = 0;
    const long v = std::stol(text, &used);
    ThrowUnless(used == text.size() && v >= 1 && v <= 1000000, "");
    return static_cast<int>(v);
  } catch (...) {
    throw InputError(flag + ": expected a whole number >= 1, got '" + text + "'");
  }
}

// "K/N" with 0 <= K < N.
std::pair<int, int> ParseShard(const std::string& text) {
  const std::string bad = "--shard: expected K/N with 0 <= K < N (e.g. 0/4), got '" + text + "'";
  const size_t slash = text.find('/');
  ThrowUnless(slash != std::string::npos, bad);
  try {
    size_t a = 0, b = 0;
    const int k = std::stoi(text.substr(0, slash), &a);
    const int n = std::stoi(text.substr(slash + 1), &b);
    ThrowUnless(
        a == slash && b == text.size() - slash - 1 && text[0] != '-' && k >= 0 && n >= 1 && k < n,
        "");
    return {k, n};
  } catch (...) {
    throw InputError(bad);
  }
}

// The order of a seed: 1 .. min count of each colour's groups.
Order DrawOrder(const SceneSpec& scene, uint64_t seed) {
  std::map<std::string, int> least;
  for (const BrickGroup& g : scene.bricks) least[g.colour] += static_cast<int>(g.count[0]);
  Rng rng(seed ^ 0x0dde4ULL);
  Order order;
  for (const auto& [c, n] : least)
    if (n >= 1) order[c] = rng.UniformInt(1, n);
  return order;
}

std::string Clock(double s) {
  const int t = static_cast<int>(std::lround(std::max(0.0, s)));
  std::ostringstream o;
  o << t / 60 << ":" << std::setw(2) << std::setfill('0') << t % 60;
  return o.str();
}

void WriteOutputs(const std::string& out, const std::vector<json>& trials, json summary) {
  std::string lines;
  for (const json& t : trials) lines += t.dump() + "\n";
  WriteFileAtomically(out + "/trials.jsonl", lines);
  WriteFileAtomically(out + "/summary.json", summary.dump(2) + "\n");
  WriteFileAtomically(out + "/report.html", RenderHtml(summary, trials, out));
}

int Verdict(const json& summary, const std::string& out) {
  std::cerr << "campaign: " << summary["fulfilled"] << "/" << summary["trials"] << " fulfilled, "
            << summary["wrong_kits"] << " wrong kits, mean cycle " << std::fixed
            << std::setprecision(2) << summary["mean_cycle_s"].get<double>() << " s (p95 "
            << summary["p95_cycle_s"].get<double>() << "), faults " << summary["faults_injected"]
            << " injected / " << summary["faults_undetected"] << " undetected\n  outputs: " << out
            << "/{trials.jsonl,summary.json,report.html}\n";
  return summary["fulfilled"] == summary["trials"] && summary["wrong_kits"] == 0 ? 0 : 1;
}

int Merge(const std::vector<std::string>& dirs, const std::string& out) {
  std::vector<json> trials;
  std::map<uint64_t, std::string> seen;  // seed -> shard folder
  for (const std::string& dir : dirs) {
    const std::string file = dir + "/trials.jsonl";
    std::ifstream in(file);
    ThrowUnless(in.good(), "--merge: " + file + ": no such file (not a campaign folder?)");
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
      if (line.empty()) continue;
      json t;
      try {
        t = json::parse(line);
        (void)t.at("seed"), (void)t.at("outcome"), (void)t.at("cycle_s");
      } catch (const std::exception& e) {
        throw InputError("--merge: " + file + ":" + std::to_string(number) + ": " + e.what());
      }
      const uint64_t seed = t["seed"];
      if (const auto it = seen.find(seed); it != seen.end())
        throw InputError("--merge: seed " + std::to_string(seed) + " is in both " + it->second +
                         " and " + dir + " (overlapping shards?)");
      seen[seed] = dir;
      if (!t["frame"].is_null()) {  // bring the frame along: the merged folder stands alone
        const fs::path from = fs::path(dir) / t["frame"].get<std::string>();
        const std::string to = "frames/" + from.filename().string();
        std::error_code ec;
        if (fs::absolute(from) != fs::absolute(fs::path(out) / to))
          fs::copy_file(from, fs::path(out) / to, fs::copy_options::overwrite_existing, ec);
        t["frame"] = ec ? json() : json(to);
      }
      trials.push_back(std::move(t));
    }
  }
  std::sort(trials.begin(), trials.end(),
            [](const json& a, const json& b) { return a["seed"] < b["seed"]; });
  json summary = Summarise(trials);
  summary["merged_from"] = dirs;
  WriteOutputs(out, trials, summary);
  return Verdict(summary, out);
}

}  // namespace

int CampaignMain(int argc, char** argv) {
  CLI::App app{"Run many seeded kits in parallel and summarise them.", "campaign"};
  std::string scene_file, trials_text, seed0_text = "0", jobs_text = "1", shard_text = "0/1";
  std::string faults_text, out_dir, red_text, blue_text;
  std::string cell_file = ProjectPath("config/cell.yaml");
  std::vector<std::string> merge_dirs;
  app.add_option("--scene", scene_file, "scene file of the family");
  app.add_option("--trials", trials_text, "number of seeds (before sharding)");
  app.add_option("--seed0", seed0_text, "first seed");
  app.add_option("--jobs", jobs_text, "worker threads, each with its own simulator");
  app.add_option("--shard", shard_text, "K/N: run the K-th (from 0) of N slices of the seeds");
  app.add_option("--faults", faults_text, "one fault per trial, drawn from this list by seed");
  app.add_option("--red", red_text, "red bricks per order (default: drawn per seed)");
  app.add_option("--blue", blue_text, "blue bricks per order (default: drawn per seed)");
  app.add_option("--cell", cell_file, "cell limits and behaviour (YAML)");
  app.add_option("--merge", merge_dirs, "merge these campaign folders (shards) into --out");
  app.add_option("--out", out_dir, "output folder")->required();

  return RunCommand(app, argc, argv, [&]() -> int {
    try {
      fs::create_directories(out_dir + "/frames");
    } catch (const fs::filesystem_error& e) {
      throw InputError("--out: cannot make the folder " + out_dir + ": " + e.code().message());
    }
    if (!merge_dirs.empty()) {
      ThrowUnless(scene_file.empty() && trials_text.empty(),
                  "--merge: give only the folders and --out (no --scene or --trials)");
      return Merge(merge_dirs, out_dir);
    }
    ThrowUnless(!scene_file.empty(), "--scene: required (or --merge DIR...)");
    ThrowUnless(!trials_text.empty(), "--trials: required");
    const int trials = ParsePositive(trials_text, "--trials");
    const int jobs = ParsePositive(jobs_text, "--jobs");
    const uint64_t seed0 = ParseSeed(seed0_text, "--seed0");
    const auto [shard_k, shard_n] = ParseShard(shard_text);
    std::vector<FaultSpec> faults;
    try {
      if (!faults_text.empty()) faults = ParseFaultList(faults_text);
    } catch (const InputError& e) {
      throw InputError(std::string("--faults: ") + e.what());
    }
    SceneSpec scene;
    try {
      scene = LoadSceneSpec(scene_file);
    } catch (const InputError& e) {
      throw InputError(std::string("--scene: ") + e.what());
    }
    CellConfig cell = LoadCellConfig(cell_file);
    ApplyLayout(scene, &cell);
    const PerceptionConfig perception = DefaultPerceptionConfig();
    std::vector<std::string> colours;
    for (const ColourClass& c : perception.colours) colours.push_back(c.name);
    Order fixed;
    if (!red_text.empty()) fixed["red"] = ParseCount("--red", red_text);
    if (!blue_text.empty()) fixed["blue"] = ParseCount("--blue", blue_text);

    std::vector<uint64_t> seeds;
    std::vector<Order> orders;
    for (int i = 0; i < trials; ++i) {
      if (i % shard_n != shard_k) continue;
      const uint64_t seed = seed0 + static_cast<uint64_t>(i);
      Order order = fixed.empty() ? DrawOrder(scene, seed) : fixed;
      for (auto it = order.begin(); it != order.end();)
        it = it->second == 0 ? order.erase(it) : ++it;
      ValidateOrder(order, colours, cell.bin_capacity,
                    fixed.empty() ? scene_file + " (drawn order)" : "--red/--blue");
      seeds.push_back(seed);
      orders.push_back(order);
    }
    ThrowUnless(!seeds.empty(), "--shard: " + shard_text + " of " + std::to_string(trials) +
                                    " trials holds no seed");
    const std::string scratch = out_dir + "/.scratch";
    const Chain chain = Chain::FromUrdfFile(ProjectPath("models/panda/panda.urdf"));

    std::vector<json> records(seeds.size());
    std::atomic<size_t> next{0};
    std::mutex mu;
    size_t done = 0, ok = 0;
    const auto t0 = std::chrono::steady_clock::now();
    const bool tty = ::isatty(2) == 1;
    const int workers = std::min<int>(jobs, static_cast<int>(seeds.size()));
    std::cerr << "campaign: " << seeds.size() << " trials of " << scene.name << " (seeds " << seed0
              << ".." << seed0 + trials - 1 << ", shard " << shard_k << "/" << shard_n << "), "
              << workers << " jobs\n";
    auto progress = [&] {
      const double el =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double eta = el / static_cast<double>(done) * static_cast<double>(seeds.size() - done);
      const int width = 30, filled = static_cast<int>(width * done / seeds.size());
      std::cerr << (tty ? "\r" : "") << "[" << std::string(filled, '#')
                << std::string(width - filled, '.') << "] " << done << "/" << seeds.size()
                << " fulfilled " << ok << " | " << std::fixed << std::setprecision(1)
                << 60.0 * done / std::max(el, 1e-9) << " trials/min | elapsed " << Clock(el)
                << " ETA " << Clock(eta) << (tty && done < seeds.size() ? "" : "\n") << std::flush;
    };
    auto worker = [&] {
      for (size_t i; (i = next++) < seeds.size();) {
        const uint64_t seed = seeds[i];
        const std::string frames = scratch + "/seed_" + std::to_string(seed);
        fs::remove_all(frames);
        fs::create_directories(frames);
        TrialSpec spec;
        spec.scene = scene;
        spec.cell = cell;
        spec.perception = perception;
        spec.chain = &chain;
        spec.order = orders[i];
        spec.seed = seed;
        spec.faults = faults;
        spec.frames_dir = frames;
        json rec;
        try {
          const TrialResult result = RunSimTrial(spec);
          // Keep only a failure's last annotated frame (the bin at the end, usually).
          std::string frame;
          const bool failed = !result.report.fulfilled || IsWrongKit(ToJson(result.report));
          if (failed) {
            std::set<fs::path> pngs;
            for (const auto& e : fs::directory_iterator(frames)) pngs.insert(e.path());
            if (!pngs.empty()) {
              frame =
                  "frames/seed_" + std::to_string(seed) + "_" + pngs.rbegin()->filename().string();
              fs::copy_file(*pngs.rbegin(), out_dir + "/" + frame,
                            fs::copy_options::overwrite_existing);
            }
          }
          rec = TrialRecord(result, scene.family, frame);
        } catch (const std::exception& e) {  // a trial that could not run is a failed trial
          rec = {{"seed", seed},
                 {"scene", scene.name},
                 {"family", scene.family},
                 {"order", spec.order},
                 {"outcome", "error"},
                 {"exit_code", 2},
                 {"fulfilled", false},
                 {"wrong_kit", false},
                 {"bin_truth", nullptr},
                 {"picks", json::array()},
                 {"cycle_s", json::array()},
                 {"mean_cycle_s", 0.0},
                 {"wall_time_s", 0.0},
                 {"fault", nullptr},
                 {"frame", nullptr},
                 {"reason", std::string("trial did not run: ") + e.what()}};
        }
        fs::remove_all(frames);
        std::lock_guard<std::mutex> lock(mu);
        ok += rec["outcome"] == "fulfilled";
        records[i] = std::move(rec);
        ++done;
        progress();
      }
    };
    std::vector<std::thread> pool;
    for (int w = 0; w < workers; ++w) pool.emplace_back(worker);
    for (std::thread& t : pool) t.join();
    fs::remove_all(scratch);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    json summary = Summarise(records);
    summary["scene"] = scene.name;
    summary["seed0"] = seed0;
    summary["shard"] = std::to_string(shard_k) + "/" + std::to_string(shard_n);
    summary["jobs"] = workers;
    summary["faults"] = faults_text;
    summary["wall_time_s"] = wall;
    summary["trials_per_minute"] = 60.0 * static_cast<double>(records.size()) / wall;
    WriteOutputs(out_dir, records, summary);
    return Verdict(summary, out_dir);
  });
}

}  // namespace brickkit::cli
