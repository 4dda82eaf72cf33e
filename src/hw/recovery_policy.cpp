#include "brickkit/recovery_policy.hpp"

#include <iostream>

namespace brickkit {

const char* ToString(RobotErrorKind kind) {
  switch (kind) {
    case RobotErrorKind::kCollision:
      return "collision";
    case RobotErrorKind::kReflex:
      return "reflex";
    case RobotErrorKind::kCommunication:
      return "communication";
    case RobotErrorKind::kOther:
      return "error";
  }
  return "?";
}

RecoveryPolicy::RecoveryPolicy(bool enabled, Logger logger)
    : enabled_(enabled), logger_(std::move(logger)) {}

void RecoveryPolicy::Log(const std::string& line) {
  log_.push_back(line);
  if (logger_) {
    logger_(line);
  } else {
    std::cerr << "brickkit: franka: " << line << "\n";
  }
}

RecoveryAction RecoveryPolicy::OnError(RobotErrorKind kind, const std::string& command,
                                       const std::string& message) {
  const std::string what = command + " stopped by a " + ToString(kind) + ": " + message;
  if (kind == RobotErrorKind::kCollision) {
    Log(what + "; a collision is never recovered automatically");
    return RecoveryAction::kFail;
  }
  if (!enabled_) {
    Log(what + "; automatic error recovery is disabled in the configuration");
    return RecoveryAction::kFail;
  }
  if (used_) {
    Log(what + "; automatic error recovery was already used once for this command");
    return RecoveryAction::kFail;
  }
  used_ = true;
  ++recoveries_;
  Log(what + "; running automatic error recovery (once for this command)");
  return RecoveryAction::kRecoverAndRetry;
}

bool RecoveryPolicy::MayReconnect(const std::string& message) {
  if (!enabled_) {
    Log(message + "; no reconnect: automatic error recovery is disabled in the configuration");
    return false;
  }
  Log(message + "; opening a new session with the robot");
  return true;
}

void RecoveryPolicy::OnReconnect(bool ok, const std::string& message) {
  if (ok) ++recoveries_;
  Log(ok ? "reconnected, errors cleared" : "reconnect failed: " + message);
}

}  // namespace brickkit
