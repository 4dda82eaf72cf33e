// The probing pushes of one kit run, and what they showed. Touching bricks can look like one
// brick, or like no brick at all; the controller pushes one half or one end of such a blob and
// looks again: one brick moves whole, a pair comes apart. PushLog remembers each push (where,
// which way, what it was seen as, where it should have gone) and answers the controller's
// questions about a blob seen later: how often it was pushed (following it where it went),
// whether it may be pushed again, whether a probe showed it to be two bricks. It holds no
// motion and no backend, so its rules are tested on hand-made detections
// (tests/control/push_log_test.cpp).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "brickkit/perception.hpp"

namespace brickkit {

class PushLog {
 public:
  // A blob found within this of where one was pushed, or of where that one went, is that blob.
  static constexpr double kSameBlob = 0.03;  // m

  struct Push {
    Eigen::Vector2d at;  // where it was pushed
    Eigen::Vector2d to;  // about where it went if it moved whole
    std::string size;    // the size it was seen as ("" for a blob of no brick size)
    std::string colour;
    bool along = false;  // pushed along (side by side) or across (end to end)
    int count = 1;       // how often that blob had been pushed, this one too
    int held = -1;       // 1 held together, 0 came apart, -1 not judged yet
    // Whether xy is within r of where it was pushed or of where it went.
    bool Near(const Eigen::Vector2d& xy, double r) const {
      return (at - xy).norm() < r || (to - xy).norm() < r;
    }
  };

  // Records a push of the blob at `at`, seen as `size` of `colour`, expected to end about `to`.
  void Add(const Eigen::Vector2d& at, const Eigen::Vector2d& to, const std::string& size,
           const std::string& colour, bool along);
  void Clear() { pushes_.clear(); }
  const std::vector<Push>& pushes() const { return pushes_; }

  // After a look at the table: whether each push not yet judged held together (one of its size
  // is where it was or went) or came apart (none of its size there, but two bricks of its colour
  // with a gap between). Neither (the arm hides the place, or it slid further): left for a
  // later look.
  void Judge(const DetectionResult& seen);

  // How often the blob at `xy` has been pushed, following it where it went.
  int TimesPushed(const Eigen::Vector2d& xy) const;
  // Whether a blob at `xy` that needs a push along (or across) was pushed near here only the
  // other way: a pair pushed side by side can end up end to end.
  bool PushedOnlyTheOtherWay(const Eigen::Vector2d& xy, bool along) const;
  // Whether a blob of touching bricks at `xy`, read as no one brick, may be pushed `along` (or
  // across): twice at most, or a third time if it was pushed only the other way so far
  // (regression 19114: two 2x4 side by side, pushed along twice, ended end to end).
  bool MayPushBlob(const Eigen::Vector2d& xy, bool along) const;

  // Whether brick `b`, which two touching bricks of `stock` could make (MayBeAPair), is to be
  // probed: true, push one half along; false, push one end across; nullopt, not (again).
  // *push_yaw: the axis to push by (a square blob is pushed along one axis, then the other).
  // *known_pair: set when this blob has been pushed twice, and a push of it as this size came
  // apart or was never seen whole after (never seen to hold together): it is not to be picked
  // as one.
  std::optional<bool> PairProbe(const Brick& b, const std::vector<std::string>& stock,
                                double* push_yaw, bool* known_pair) const;

  // The brick of `size` and `colour` at `xy` has left the table (picked, or dropped on the
  // way): the pushes that showed it to be one brick are forgotten, and no longer vouch for
  // another blob there (demo3_clutter 26043: a 2x4 probed, held together and was kitted; two
  // 1x4 pushed side by side at the same place later looked like a 2x4, were taken for the
  // brick already probed, and were kitted as one).
  void Taken(const Eigen::Vector2d& xy, const std::string& size, const std::string& colour);

  // Where blobs were pushed, and about where each went if it moved whole.
  std::vector<Eigen::Vector2d> Probed() const;

 private:
  std::vector<Push> pushes_;
};

}  // namespace brickkit
