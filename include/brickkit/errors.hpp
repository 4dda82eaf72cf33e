// The exception tree of brickkit, shallow as libfranka's. Expected outcomes (an unreachable
// pose, a missed grasp) are values, not exceptions.
#pragma once

#include <stdexcept>
#include <string>

namespace brickkit {

// Bad input from a person: a file, a field, an argument. The CLI maps it to exit code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The backend or hardware failed (simulator, renderer, robot). The CLI maps it to exit code 3.
class BackendError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws InputError(message) unless condition holds; for checking user input.
inline void ThrowUnless(bool condition, const std::string& message) {
  if (!condition) throw InputError(message);
}

}  // namespace brickkit
