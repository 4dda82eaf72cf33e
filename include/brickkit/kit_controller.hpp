// KitController: the behaviour of brickkit. It turns an order into a verified kit through the
// seams only (Arm, Gripper, Camera); it never reads the simulator's truth.
//
// One pick: perceive -> choose a brick (the course project's left-most rule, red before blue,
// or nearest first) -> plan the pick motion -> approach over the 20 cm plane -> descend and
// grasp (verified by the grasp result and the finger width) -> lift -> transfer (a dropped
// brick stops the arm) -> release into the bin -> re-image the bin and count what is in it.
#pragma once

#include <functional>
#include <iosfwd>
#include <map>
#include <optional>
#include <string>

#include "brickkit/backend.hpp"
#include "brickkit/cell_config.hpp"
#include "brickkit/decision_log.hpp"
#include "brickkit/kinematics.hpp"
#include "brickkit/order.hpp"
#include "brickkit/perception.hpp"
#include "brickkit/push_log.hpp"
#include "brickkit/report.hpp"
#include "brickkit/target_choice.hpp"

namespace brickkit {

struct KitRunOptions {
  bool cobot = false;                // TCP at most cell.cobot_tcp_speed
  std::string frames_dir;            // annotated detection images, if set
  std::ostream* progress = nullptr;  // one line per pick
  // If set: told every frame used and every decision taken (brickkit run --record).
  DecisionObserver* observer = nullptr;
};

class KitController {
 public:
  // `wait` lets time pass on the backend (the simulator steps; hardware sleeps).
  KitController(Backend backend, const Chain& chain, CellConfig cell, Perception perception,
                std::function<void(double)> wait);
  // Runs the order to its end: fulfilled, or not (the report says why). Throws BackendError
  // when the backend fails.
  Report Run(const Order& order, const KitRunOptions& options);

 private:
  // Whether every detection that touched target `t` is still on the table (or hidden from
  // the camera), from a new image.
  bool TouchingStayed(const Target& t, const KitRunOptions& options);
  // When only touching bricks of a needed colour are left (seen as one blob), pushes one of
  // them along the table with the closed fingers so that the next image shows them apart.
  // False if no blob in `seen` can be pushed (or each was pushed twice already).
  bool PushApart(const DetectionResult& seen, const Order& need, bool cobot, Report* report);
  // A brick of a needed colour with another brick lying on it (a person dropped one onto
  // it): takes the one on top off and puts it down on free table. False if there is none, or
  // no free place, or this run has set aside kMaxSetAside already.
  bool SetAside(const DetectionResult& seen, const Order& need, bool cobot, Report* report);
  // The free table nearest `from` (x, y in B): inside the fence, off the bin, nothing within
  // 4 cm in the last frame's depth; nullopt if none.
  std::optional<Eigen::Vector2d> FreeSpot(const Eigen::Vector2d& from) const;
  // Pushes blob `b` with the closed fingers: one half along its long axis (`along`), or one
  // end across it; `why` goes in the progress line. False if there is no free, reachable way
  // to do it.
  bool PushBlob(const Brick& b, bool along, bool cobot, const std::string& why, Report* report);
  DetectionResult Perceive(const KitRunOptions& options, const std::string& tag);
  // A frame newer than the last one captured: one that is not (a camera repeating itself) is
  // captured again, up to kStaleRetries times kStaleWait apart; a camera still repeating
  // itself then is a fault (BackendError).
  Frame CaptureFresh();
  bool HazardIn(const Frame& frame) const;
  bool InBin(const Eigen::Vector2d& xy) const;
  // Whether the last frame's depth puts every point around pixel (u, v) on the bin itself: its
  // floor, a wall's inner face or beyond the walls. False without depth.
  bool OnBinSurface(double u, double v) const;
  // Up to the usual release height if the TCP is low over the bin (after a release), so that a
  // move to anywhere else cannot sweep the fingers through a wall. False if the arm stopped.
  bool RaiseOutOfBin(bool cobot, Report* report);
  // Straight up until the TCP is at height `z` (m), if it is lower. False if the arm stopped.
  bool RiseTo(double z, bool cobot, Report* report);
  // A person in the cell (`seen` shows something tall the arm is not): a protective stop,
  // imaging every 0.25 s, until the way is clear (true; *stopped tells whether it stopped) or
  // cell.wait_s has passed (false).
  bool ClearOfPeople(const Frame& seen, const KitRunOptions& options, Report* report,
                     bool* stopped);
  // After a ConnectionLost (`why`): new sessions with the arm, and with the hand if its link
  // went too, up to cell.reconnect_attempts times, kReconnectPause apart. True once both answer
  // (said in the report's warnings); false if they never did or reconnecting is off.
  bool Reconnect(const std::string& why, Report* report);

  // What the bin holds, by colour, from `detections`; what was left out of the count as not
  // bricks is added to *left_out (once each).
  Order CountBin(const DetectionResult& detections,
                 std::vector<std::string>* left_out = nullptr) const;
  JointVector Home() const;
  ExecutionResult Move(const JointTrajectory& t, const ExecutionMonitor& monitor, Report* report);

  Backend backend_;
  const Chain& chain_;
  CellConfig cell_;
  Perception perception_;
  std::function<void(double)> wait_;
  // Where each brick of this run was let go in the bin, and the areas (m^2) of its top face
  // and of its long side face with the studs (what it shows lying on its side), as seen.
  struct Released {
    Eigen::Vector2d slot;
    std::string colour;
    double area = 0;
    double side_area = 0;
    // The same for the largest stocked brick that has the side the fingers measured.
    double largest_area = 0;
    double largest_side_area = 0;
    double grip_width = 0;  // m, the side the fingers closed on
  };
  // What the bin should show of `target`, let go at `slot`.
  Released LetGo(const Target& target, const Eigen::Vector2d& slot) const;
  std::vector<Released> released_;
  int set_aside_ = 0;                      // bricks taken off others this run
  std::optional<JointVector> over_bin_q_;  // the arm after its last release, over the bin
  PushLog pushes_;                         // the probing pushes of this run
  Frame last_frame_;
  std::optional<double> last_timestamp_s_;  // of the last frame captured
  int frame_index_ = 0;
  bool cobot_ = false;
  std::ostream* progress_ = nullptr;  // KitRunOptions::progress of the run
};

}  // namespace brickkit
