// The subcommands of the brickkit program. Each parses its own arguments (argv[0] is the
// subcommand's name) and returns the process exit code of DESIGN.md: 0 success, 1 not
// fulfilled, 2 bad input, 3 backend or hardware fault.
#pragma once

namespace brickkit::cli {

int RenderMain(int argc, char** argv);
int RunMain(int argc, char** argv);
int DetectMain(int argc, char** argv);
int CampaignMain(int argc, char** argv);
int CalibrateMain(int argc, char** argv);
int ReplayMain(int argc, char** argv);

}  // namespace brickkit::cli
