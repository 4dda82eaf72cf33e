// Which brick to pick next, and how to take it: the decision KitController::Run makes after
// each look at the table, as a free function of what was seen so that `brickkit replay` can
// make it again on a recorded frame.
//
// Candidates: graspable bricks (score >= cell.min_score) of a colour still needed, inside the
// fence (in height too), measured as one family member, resting on the table (when the frame
// has depth), not where a pick was given up. Among them: red before blue before the rest;
// those with room for the fingers first; then those that cannot be two bricks (a probe push
// costs about 3 s, so a brick that may be a pair waits until no other of its colour is left);
// then the cell's strategy (left-most in the image, or nearest to the TCP).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "brickkit/brick_family.hpp"
#include "brickkit/cell_config.hpp"
#include "brickkit/frame.hpp"
#include "brickkit/order.hpp"
#include "brickkit/perception.hpp"
#include "brickkit/pick_motion.hpp"

namespace brickkit {

// A brick and how to take it.
inline constexpr double kPadReach = 0.009;  // m, the Franka Hand's pads reach below the TCP
// TCP height above the bin floor at the release: the held brick's underside is ~12 mm below
// the TCP and the pads 9 mm, so it is let go about 1.5 cm above the floor.
inline constexpr double kReleaseAboveFloor = 0.028;

// Whether the measured top face of `b` is that of the family member perception matched (each
// side within 4 mm of its size's: two bricks end to end do not read as a longer one).
bool MeasuredAsOneBrick(const Brick& b);
// Whether perception saw `b` lying on its side (the face seen is its length by its height).
bool OnItsSide(const Brick& b);
// The family members the cell holds (`stock` names them; empty: the whole family).
std::vector<BrickSize> StockedSizes(const std::vector<std::string>& stock);
// Whether (x, y) in B lies inside the cell's placement fence.
bool InFence(const CellConfig& cell, const Eigen::Vector2d& xy);
// In the fence and where a pick can reach (cell.reach_min from the base's axis or farther).
bool InReach(const CellConfig& cell, const Eigen::Vector2d& xy);

// Whether two touching bricks of `stock` (empty: the family) could look like `b`, so that only a
// push tells them apart: two of one size side by side (true: push one half along the long axis)
// or two sizes end to end (false: push one end across). nullopt: only one brick looks like
// that, or two equal halves end to end (the grasp takes one half, see ChooseGrasp).
std::optional<bool> MayBeAPair(const Brick& b, const std::vector<std::string>& stock);

struct Target {
  Brick brick;
  double width = 0;    // m, the side the fingers close on: the expected width at the grasp
  double yaw = 0;      // rad, TCP yaw (the brick's yaw, or a quarter turn from it)
  double opening = 0;  // m, finger opening before the descent
  bool clear = true;   // no obstacle seen under the pads
  // Where the TCP comes down (x, y in B): the brick's centre, or the middle of one half of a
  // brick that two of a stocked size could make end to end (two 2x2 look like a 2x4): the
  // fingers then hold one of them, or the whole brick if it is one.
  Eigen::Vector2d at = Eigen::Vector2d::Zero();
  // Centres (x, y in B) of the detections of its colour that touch it: if one of them leaves
  // the table with it, the fingers hold more than this brick.
  std::vector<Eigen::Vector2d> touching;
  // MayBeAPair, unless it was pushed already (then it held together: one brick).
  std::optional<bool> probe;
};

// What the choice depends on besides the image.
struct ChoiceInputs {
  Order need;                                       // bricks still to pick, per colour
  std::vector<Eigen::Vector2d> given_up;            // places (x, y in B) where a pick was given up
  Eigen::Vector3d tcp_B = Eigen::Vector3d::Zero();  // the TCP when the frame was taken
  std::vector<Eigen::Vector2d> probed;  // blobs pushed already, before and after (x, y in B)
};

struct TargetChoice {
  std::vector<Target> candidates;
  int chosen = -1;  // index into candidates; -1 when there is none
  const Target* target() const { return chosen < 0 ? nullptr : &candidates[chosen]; }
};

// How to take brick `b`: across its width or (a short brick) its length, at the usual or a
// tight opening, at one half first when two bricks of `stock` (empty: the family) could make it
// end to end: the first with nothing under the pads in the frame's depth and, given the other
// detections `others`, none wider than `b` where the closing fingers pass beyond its ends.
Target ChooseGrasp(const Brick& b, const Frame& frame, const std::vector<std::string>& stock = {},
                   const std::vector<Brick>* others = nullptr);

// Whether fingers closing on a side `side` wide, centred at `at` (x, y in B) with the pads
// along `yaw` and opened `opening` apart, meet a brick of `others` (not `b`) before `b`: some
// of it lies between the pads, outside b's side (a wider brick touching b's end).
bool FingersMeetAnother(const Brick& b, const Eigen::Vector2d& at, double yaw, double side,
                        double opening, const std::vector<Brick>& others);

// Whether two bricks of one size in `stock` (empty: the family) end to end look like `size`.
bool TwoEndToEnd(const std::string& size, const std::vector<std::string>& stock);

// The next target among the detections `seen` in `frame`.
TargetChoice ChooseTarget(const DetectionResult& seen, const Frame& frame, const CellConfig& cell,
                          const ChoiceInputs& inputs);

// Where in the bin the k-th released brick is let go (x, y in B).
Eigen::Vector2d BinSlot(const CellConfig& cell, int k);

// The pick motion's options for this cell (bin_B is set per pick: PlanKitPickOverSlot).
PickMotionOptions KitPickMotion(const CellConfig& cell, bool cobot);

// Whether the TCP, and what hangs `below` it (m: the pads, a held brick), stays at least 1 cm
// over the bin's walls wherever trajectory `t` is not well inside the bin.
bool ClearsBinWalls(const Chain& chain, const CellConfig& cell, const JointTrajectory& t,
                    double below);

// The kit's pick plan for `target` (PlanPicks with KitPickMotion's heights) with the transfer
// ending as low over the bin as its walls allow, so that the lowering into the slot is short;
// motion->bin_release_z is set to the height used.
PickPlan PlanKitPick(const Chain& chain, const CellConfig& cell, const JointVector& q,
                     const PickTarget& target, PickMotionOptions* motion);

// Where the centre of a brick held as `plan` holds it (taken with the TCP at target.grasp_B, its
// centre at `centre`) is, from the TCP at the end of the transfer (x, y in B): the offset turned
// as the hand turns between the grasp and the release.
Eigen::Vector2d HeldOffsetAtRelease(const Chain& chain, const PickPlan& plan,
                                    const PickTarget& target, const Eigen::Vector3d& centre);

// PlanKitPick for a brick whose centre is to come down over `slot`: a brick taken off its
// centre (at one half, by design: TwoEndToEnd) is let go with the TCP that far the other way,
// so that it lies in its slot as a brick taken at its centre does. (Regression 27082, lighting
// 26022: a 2x6 taken 13 mm off its centre and let go with the TCP over a slot 34 mm inside a
// wall reached 37 mm that way, and was not in the bin after.) motion->bin_B is set to where
// the TCP lets go, and *lands_at (when the plan is ok) to where the brick's centre comes down.
// Plans with the TCP over the slot where the centred one fails, or where its hand turns the
// other way at the release (then so would the offset).
PickPlan PlanKitPickOverSlot(const Chain& chain, const CellConfig& cell, const JointVector& q,
                             const PickTarget& target, const Eigen::Vector3d& centre,
                             const Eigen::Vector2d& slot, PickMotionOptions* motion,
                             Eigen::Vector2d* lands_at);

}  // namespace brickkit
