// When the hardware arm may run libfranka's automatic error recovery: only after an error that
// is not a collision, at most once per command, and every decision is logged. A collision is
// never recovered automatically: a person must look at the cell first.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace brickkit {

// What stopped a motion on the robot, from franka::Errors (see src/hw/franka/).
enum class RobotErrorKind {
  kCollision,      // joint_reflex / cartesian_reflex: contact beyond the collision thresholds
  kReflex,         // a motion-generator limit or discontinuity reflex, start pose invalid, ...
  kCommunication,  // communication_constraints_violation (20 cycles lost in a row)
  kOther,          // anything else the robot reported (power limit, instability, ...)
};
const char* ToString(RobotErrorKind kind);

enum class RecoveryAction {
  kRecoverAndRetry,  // run automatic error recovery, then try the command again
  kFail,             // leave the robot as it is and report the error
};

class RecoveryPolicy {
 public:
  using Logger = std::function<void(const std::string&)>;
  // `enabled`: false never recovers (configuration motion.automatic_error_recovery). `logger`
  // receives every decision (default: stderr).
  explicit RecoveryPolicy(bool enabled = true, Logger logger = nullptr);

  // A new command (one Arm::Execute) starts: the one recovery is available again.
  void BeginCommand() { used_ = false; }
  // The robot stopped `command` (e.g. "Execute") with an error; decides and logs.
  RecoveryAction OnError(RobotErrorKind kind, const std::string& command,
                         const std::string& message);

  // A lost link: may the arm open a new session and clear the communication reflex? Only if
  // automatic recovery is enabled; decides and logs.
  bool MayReconnect(const std::string& message);
  // The outcome of a reconnect, logged.
  void OnReconnect(bool ok, const std::string& message);

  const std::vector<std::string>& log() const { return log_; }  // every decision, in order
  int recoveries() const { return recoveries_; }                // since construction

 private:
  void Log(const std::string& line);
  bool enabled_;
  Logger logger_;
  bool used_ = false;
  int recoveries_ = 0;
  std::vector<std::string> log_;
};

}  // namespace brickkit
