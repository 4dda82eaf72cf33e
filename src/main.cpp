// brickkit: a collaborative Panda that builds kits of bricks, and the MuJoCo world it is
// tested in. This file only dispatches to the subcommands in src/cli/.
#include <cstring>
#include <iostream>
#include <opencv2/core.hpp>
#include <string>

#include "cli/commands.hpp"

namespace {

struct Subcommand {
  const char* name;
  int (*main)(int, char**);
  const char* summary;
};

constexpr Subcommand kSubcommands[] = {
    {"run", brickkit::cli::RunMain, "build a kit: pick the ordered bricks into the bin"},
    {"render", brickkit::cli::RenderMain, "render a seeded scene: image, depth, truth, camera"},
    {"detect", brickkit::cli::DetectMain, "find bricks in an image: JSON on stdout"},
    {"campaign", brickkit::cli::CampaignMain,
     "many seeded kits in parallel, with faults: trials, summary, HTML report"},
    {"calibrate", brickkit::cli::CalibrateMain,
     "camera intrinsics and pose X_BC from images of a ChArUco board"},
    {"replay", brickkit::cli::ReplayMain,
     "today's perception and planner on a recording (run --record): what decides differently"},
};

int Usage(std::ostream& out) {
  out << "usage: brickkit <subcommand> [options]   (brickkit <subcommand> --help)\n\n";
  for (const Subcommand& s : kSubcommands) out << "  " << s.name << "\t" << s.summary << "\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  // OpenCV's thread pool splits a call's rows across the cores, and perception's calls are on
  // patches a few hundred pixels across: waking the pool cost more than it saved. Detect on
  // the rendered frames, 2 cores, brickkit_bench medians of 3, three alternating pairs: clutter
  // 1.72-1.73 ms on the calling thread against 2.00 ms with the pool (the third pair's
  // calling-thread run was disturbed: 2.26 ms, spread 19%, against 1.85), lighting 0.75-0.76
  // against 0.81-0.85 ms, demo1 0.51-0.52 against 0.55 ms. A campaign's workers are threads
  // too; each keeps its OpenCV work on its own core.
  cv::setNumThreads(1);
  if (argc < 2) return Usage(std::cerr);
  const std::string name = argv[1];
  if (name == "--help" || name == "-h") return Usage(std::cout), 0;
  for (const Subcommand& s : kSubcommands) {
    if (name == s.name) return s.main(argc - 1, argv + 1);
  }
  std::cerr << "brickkit: unknown subcommand '" << name << "'\n";
  return Usage(std::cerr);
}
