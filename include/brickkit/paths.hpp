// Where the shipped models and scenes are found.
#pragma once

#include <string>

namespace brickkit {

// The project's root folder holding models/ and scenes/: $BRICKKIT_ROOT if set, else the
// source tree the binary was built from.
std::string ProjectRoot();

// ProjectRoot() + "/" + relative.
std::string ProjectPath(const std::string& relative);

}  // namespace brickkit
