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

// The link to a device dropped, or the device stopped answering (a network loss, a timeout):
// the device itself may be fine. Arm::Reconnect (Gripper::Reconnect) may bring it back; every
// other BackendError needs a person.
class ConnectionLost : public BackendError {
 public:
  using BackendError::BackendError;
};

// Throws InputError(message) unless condition holds; for checking user input.
inline void ThrowUnless(bool condition, const std::string& message) {
  if (!condition) throw InputError(message);
}

}  // namespace brickkit
