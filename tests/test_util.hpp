// Helpers shared by the test suites: paths, running the brickkit binary.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace brickkit::testing {

inline std::string SourcePath(const std::string& relative) {
  return std::string(BRICKKIT_SOURCE_DIR) + "/" + relative;
}

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

// Runs the brickkit binary with the given arguments (a shell-quoted string), the environment
// changed by `env` if given (e.g. "DISPLAY=:3" or "env -u DISPLAY").
inline CommandResult RunBrickkit(const std::string& args, const std::string& env = "") {
  const std::string command =
      (env.empty() ? "" : env + " ") + std::string(BRICKKIT_BINARY) + " " + args + " 2>&1";
  CommandResult r;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// A fresh empty folder under the system's temporary folder. The folders are removed when the
// test binary exits (each run of the suites left about 40 MB of them behind), unless
// BRICKKIT_KEEP_TEST_DIRS is set, to look at what a test wrote.
inline std::filesystem::path TempDir(const std::string& name) {
  struct Made {
    std::vector<std::filesystem::path> dirs;
    ~Made() {
      if (std::getenv("BRICKKIT_KEEP_TEST_DIRS")) return;
      std::error_code ignored;
      for (const auto& d : dirs) std::filesystem::remove_all(d, ignored);
    }
  };
  static Made made;
  const auto dir = std::filesystem::temp_directory_path() /
                   ("brickkit_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  made.dirs.push_back(dir);
  return dir;
}

}  // namespace brickkit::testing
