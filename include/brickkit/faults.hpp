// Fault injection for tests and campaigns: wrappers around the sim backend's seams that make
// one thing go wrong, physically where it can (a slipping brick really slides out of the
// fingers), and record what they did so that a campaign can check it was detected.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "brickkit/arm.hpp"
#include "brickkit/camera.hpp"
#include "brickkit/gripper.hpp"
#include "brickkit/scene.hpp"
#include "brickkit/sim_backend.hpp"

namespace brickkit {

enum class FaultKind {
  kSlip,        // the brick slides out of the fingers as the arm lifts (grasp reported true)
  kDrop,        // the brick falls out of the fingers during the transfer
  kBlackout,    // the camera gives black frames
  kFreeze,      // the camera gives the same frame again
  kNoise,       // a burst of heavy sensor noise
  kAdd,         // a person drops an extra brick onto the table mid-order
  kRemove,      // a person takes a brick off the table mid-order
  kDisconnect,  // the arm's connection is lost during a move (back after Reconnect)
  kTimeout,     // the arm stops answering during a move (back after Reconnect)
  kLatency,     // every image arrives late
  kTake,        // a person takes a kitted brick back out of the bin mid-order
};

const char* ToString(FaultKind kind);

struct FaultSpec {
  FaultKind kind = FaultKind::kSlip;
  int trigger = 1;  // on the n-th grasp (slip, drop), capture (camera, remove) or move; take:
                    // the first capture from the n-th on that finds a brick in the bin
  bool trigger_given = false;  // in the text ("disconnect:5"); else a trial may draw one
  int count = 3;               // frames affected (blackout, freeze, noise)
  double seconds =
      0.3;  // delay (latency), time into the transfer (drop: 0.1 unless given), time of an add
};

// "slip", "blackout:2" (trigger 2), "latency:0.5" (seconds); InputError names the bad text and
// lists the kinds.
FaultSpec ParseFault(const std::string& text);
// Comma-separated list of ParseFault.
std::vector<FaultSpec> ParseFaultList(const std::string& text);

// What the injector did.
struct FaultRecord {
  bool injected = false;
  double time_s = 0;  // sim time when it happened
  std::string detail;
  // add, remove, take: the brick a person dropped or took away (x, y in B, m), and its colour.
  std::optional<Eigen::Vector2d> xy;
  std::string colour;
};

class FaultInjector {
 public:
  FaultInjector(SimCell& cell, FaultSpec fault);
  ~FaultInjector();

  Arm& arm();
  Gripper& gripper();
  Camera& camera();
  const FaultSpec& fault() const { return fault_; }
  const FaultRecord& record() const { return record_; }
  // disconnect, timeout: the sim time a reconnect takes (a new session with the robot), s.
  static constexpr double kReconnectSeconds = 2.0;

  // The part of a fault that must be in the world before it is built: an added brick is a
  // scheduled drop (a person's), of one of `colours`, somewhere free in the placement region.
  static void PrepareScene(const FaultSpec& fault, const std::vector<std::string>& colours,
                           uint64_t seed, SceneSpec* scene);

 private:
  class FaultyArm;
  class FaultyGripper;
  class FaultyCamera;
  void Inject(const std::string& detail);

  SimCell& cell_;
  FaultSpec fault_;
  FaultRecord record_;
  std::unique_ptr<FaultyArm> arm_;
  std::unique_ptr<FaultyGripper> gripper_;
  std::unique_ptr<FaultyCamera> camera_;
  int grasps_ = 0, captures_ = 0, moves_ = 0;
  bool link_lost_ = false;  // disconnect, timeout: until Reconnect
  bool drop_armed_ = false;
  int drop_move_ = 0;  // the arm move (counted) in which a drop happens
  double normal_friction_ = 1;
};

}  // namespace brickkit
