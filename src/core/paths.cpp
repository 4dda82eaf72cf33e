#include "brickkit/paths.hpp"

#include <cstdlib>

namespace brickkit {

std::string ProjectRoot() {
  if (const char* env = std::getenv("BRICKKIT_ROOT"); env != nullptr && *env != '\0') return env;
  return BRICKKIT_SOURCE_DIR;
}

std::string ProjectPath(const std::string& relative) { return ProjectRoot() + "/" + relative; }

}  // namespace brickkit
