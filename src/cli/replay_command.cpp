// brickkit replay DIR [--cell FILE] [--strategy leftmost|nearest] [--report FILE.json]
// Runs today's perception, target choice and pick planning on a recording made by
// `brickkit run --record DIR`; prints the differences as JSON on stdout and a summary on
// stderr. Exit 0: every decision is made alike; 1: some differ; 2: bad input.
#include <iostream>

#include "brickkit/recording.hpp"
#include "cli/cli_util.hpp"
#include "cli/commands.hpp"
#include "core/atomic_file.hpp"

namespace brickkit::cli {

int ReplayMain(int argc, char** argv) {
  CLI::App app{"Replay a recording: where would today's code decide differently?", "replay"};
  std::string dir, cell_file, strategy, report_file;
  app.add_option("DIR", dir, "a recording (brickkit run --record DIR)")->required();
  app.add_option("--cell", cell_file,
                 "cell limits and behaviour to replay with (YAML; the recorded layout is kept)");
  app.add_option("--strategy", strategy, "leftmost or nearest (instead of the recorded one)");
  app.add_option("--report", report_file, "also write the JSON here");
  return RunCommand(app, argc, argv, [&]() -> int {
    ReplayOptions options;
    if (!cell_file.empty()) options.cell = LoadCellConfig(cell_file);
    if (!strategy.empty())
      ThrowUnless(strategy == "leftmost" || strategy == "nearest",
                  "--strategy: unknown strategy '" + strategy + "' (leftmost or nearest)");
    options.strategy = strategy;
    nlohmann::json result;
    try {
      result = ReplayRecording(dir, options);
    } catch (const nlohmann::json::exception& e) {  // a field of the wrong type
      throw InputError(dir + ": malformed recording (" + e.what() + ")");
    }
    std::cout << result.dump(2) << "\n";
    if (!report_file.empty()) WriteFileAtomically(report_file, result.dump(2) + "\n");
    const auto& differences = result["differences"];
    std::cerr << "replay: " << result["frames"] << " frames, " << result["decisions"]
              << " decisions recorded; compared";
    for (const auto& [kind, n] : result["compared"].items()) std::cerr << " " << kind << " " << n;
    std::cerr << " (" << result["elapsed_s"].get<double>() << " s): "
              << (differences.empty() ? "no differences"
                                      : std::to_string(differences.size()) + " differ")
              << "\n";
    for (const auto& d : differences)
      std::cerr << "  frame " << d["frame"] << " " << d["kind"].get<std::string>() << ": "
                << d["what"].get<std::string>() << "\n";
    return differences.empty() ? 0 : 1;
  });
}

}  // namespace brickkit::cli
