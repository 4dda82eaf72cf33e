#include "brickkit/target_choice.hpp"

#include <algorithm>
#include <cmath>

#include "brickkit/brick_family.hpp"
#include "brickkit/errors.hpp"
#include "control/grasp_clearance.hpp"

namespace brickkit {

namespace {

// Finger openings at a grasp: the grasped side plus this much (room for the pose's error), or,
// when a neighbour stands where a finger would come down, the tighter one.
constexpr double kOpeningRoom = 0.016, kTightOpeningRoom = 0.010;  // m
// A brick whose long side is at most this can also be taken across its length.
constexpr double kMaxAcrossLength = 0.040;  // m

// Colours in the order they are picked: red, then blue, then the rest by name.
int ColourRank(const std::string& c) { return c == "red" ? 0 : c == "blue" ? 1 : 2; }

}  // namespace

bool OnItsSide(const Brick& b) { return b.note == "on its side"; }

bool MeasuredAsOneBrick(const Brick& b) {
  constexpr double kSideTolerance = 0.004;  // m; a stud's pitch is 8 mm
  if (b.size.empty()) return false;
  try {
    const auto size = BrickSizeByName(b.size);
    return std::abs(b.length - size.length) <= kSideTolerance &&
           std::abs(b.width - (OnItsSide(b) ? size.height : size.width)) <= kSideTolerance;
  } catch (const InputError&) {
    return false;
  }
}

namespace {

// Whether the top of `b` (from depth) is where a brick lying on the table has it: at the
// brick's height when flat; on its side, the face seen is its height wide and its top is at
// its width (7.8 or 15.8 mm).
bool RestsOnTable(const Brick& b) {
  const double top = b.centre_B.z();
  if (std::abs(top - kBrickHeight) <= 0.004) return true;
  if (std::abs(b.width - kBrickHeight) > 0.002) return false;
  for (const char* size : {"1x2", "2x2"})
    if (std::abs(top - BrickSizeByName(size).width) <= 0.003) return true;
  return false;
}

}  // namespace

std::vector<BrickSize> StockedSizes(const std::vector<std::string>& stock) {
  std::vector<BrickSize> out;
  for (const BrickSize& s : BrickFamily())
    if (stock.empty() || std::find(stock.begin(), stock.end(), s.name) != stock.end())
      out.push_back(s);
  return out;
}

bool InFence(const CellConfig& cell, const Eigen::Vector2d& xy) {
  return (xy.array() >= cell.fence_min.array()).all() &&
         (xy.array() <= cell.fence_max.array()).all();
}

bool InReach(const CellConfig& cell, const Eigen::Vector2d& xy) {
  return InFence(cell, xy) && xy.norm() >= cell.reach_min;
}

bool TwoEndToEnd(const std::string& size, const std::vector<std::string>& stock) {
  if (size.empty()) return false;
  const BrickSize& me = BrickSizeByName(size);
  constexpr double kSame = 0.0012;  // m; two bricks touch with a fraction of a mm between
  for (const BrickSize& s : StockedSizes(stock))
    if (std::abs(s.width - me.width) < kSame && std::abs(2 * s.length - me.length) < kSame)
      return true;
  return false;
}

std::optional<bool> MayBeAPair(const Brick& b, const std::vector<std::string>& stock) {
  if (b.size.empty() || OnItsSide(b)) return std::nullopt;
  const std::vector<BrickSize> stocked = StockedSizes(stock);
  const BrickSize& me = BrickSizeByName(b.size);
  constexpr double kSame = 0.0012;  // m; two bricks touch with a fraction of a mm between
  auto same = [](double x, double y) { return std::abs(x - y) < kSame; };
  // Two bricks, each turned either way, sharing one of my sides, their other sides adding up
  // to my other side: a 2x3 is a 2x2 and a 1x2 side by side, a 2x6 a 2x4 and a 2x2 end to end.
  bool along = false, across = false;
  for (const BrickSize& s : stocked)
    for (const BrickSize& t : stocked)
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) {
          const double s_shared = i ? s.width : s.length, s_rest = i ? s.length : s.width;
          const double t_shared = j ? t.width : t.length, t_rest = j ? t.length : t.width;
          if (!same(s_shared, t_shared)) continue;
          // Sharing my length, side by side across my width: push one half along.
          if (same(s_shared, me.length) && same(s_rest + t_rest, me.width)) along = true;
          // Sharing my width, end to end along my length: push one end across. Two equal
          // halves need no push: the grasp takes one half (ChooseGrasp).
          if (same(s_shared, me.width) && same(s_rest + t_rest, me.length) && !same(s_rest, t_rest))
            across = true;
        }
  if (along) return true;
  if (across) return false;
  return std::nullopt;
}

bool FingersMeetAnother(const Brick& b, const Eigen::Vector2d& at, double yaw, double side,
                        double opening, const std::vector<Brick>& others) {
  constexpr double kStep = 0.001, kEdge = 0.0005;  // m; points this far inside a footprint
  const FingerFootprint pads;
  const double half_length = 0.5 * pads.pad_length + pads.margin;
  const Eigen::Vector2d along(std::cos(yaw), std::sin(yaw)), across(-along.y(), along.x());
  for (const Brick& o : others) {
    if (&o == &b || !o.has_pose) continue;
    const Eigen::Vector2d c = o.centre_B.head<2>();
    if ((c - at).norm() > 0.5 * (o.length + opening) + half_length) continue;
    const Eigen::Vector2d o_along(std::cos(o.yaw), std::sin(o.yaw));
    auto inside = [&](const Eigen::Vector2d& p) {
      const Eigen::Vector2d d = p - c;
      return std::abs(d.dot(o_along)) <= 0.5 * o.length - kEdge &&
             std::abs(d.x() * o_along.y() - d.y() * o_along.x()) <= 0.5 * o.width - kEdge;
    };
    for (double a = -half_length; a <= half_length + 1e-9; a += kStep)
      for (double s = 0.5 * side + kEdge; s <= 0.5 * opening + 1e-9; s += kStep)
        for (const double sign : {-1.0, 1.0})
          if (inside(at + a * along + sign * s * across)) return true;
  }
  return false;
}

Target ChooseGrasp(const Brick& b, const Frame& frame, const std::vector<std::string>& stock,
                   const std::vector<Brick>* others) {
  double width = b.width, length = b.length;
  try {
    if (!b.size.empty()) {
      const auto size = BrickSizeByName(b.size);
      width = OnItsSide(b) ? size.height : size.width;  // the fingers close on the face seen
      length = size.length;
    }
  } catch (const InputError&) {
  }
  const double pad_bottom = b.centre_B.z() + 0.001 - kPadReach;
  const Eigen::Vector2d centre = b.centre_B.head<2>();
  // One half's middle, a millimetre further out: the 18 mm pads then end at the seam.
  std::vector<Eigen::Vector2d> halves;
  if (!OnItsSide(b) && TwoEndToEnd(b.size, stock)) {
    const Eigen::Vector2d axis(std::cos(b.yaw), std::sin(b.yaw));
    for (double sense : {1.0, -1.0})
      halves.push_back(centre + sense * (0.25 * length + 0.001) * axis);
  }
  Target first;
  bool have_first = false;
  for (int quarter = 0; quarter < 2; ++quarter) {
    if (quarter == 1 && length > kMaxAcrossLength) break;
    const double side = quarter == 0 ? width : length;
    const double yaw = std::fmod(b.yaw + quarter * M_PI / 2, M_PI);
    std::vector<Eigen::Vector2d> places = quarter == 0 ? halves : std::vector<Eigen::Vector2d>{};
    if (places.empty()) places.push_back(centre);  // across a possible pair: not tried
    for (const Eigen::Vector2d& at : places)
      for (double room : {kOpeningRoom, kTightOpeningRoom}) {
        Target t{b, side, yaw, std::min(0.08, side + room), true, at, {}, std::nullopt};
        const auto highest = HighestUnderPads(frame, at, yaw, t.opening);
        t.clear = !highest || *highest < std::max(0.001, pad_bottom);
        // A wider brick against b's end stops the fingers before they reach b (regression
        // 19124: a 1x4 end to end with a 2x4, taken at the 2x4's half, missed three times).
        if (t.clear && others != nullptr)
          t.clear = !FingersMeetAnother(b, at, yaw, side, t.opening, *others);
        if (t.clear) return t;
        if (!have_first) first = t, have_first = true;
      }
  }
  return first;  // nothing clear: the first grasp tried, marked as obstructed
}

TargetChoice ChooseTarget(const DetectionResult& seen, const Frame& frame, const CellConfig& cell,
                          const ChoiceInputs& inputs) {
  TargetChoice choice;
  std::vector<Target>& candidates = choice.candidates;
  for (const Brick& b : seen.bricks) {
    if (!b.has_pose || !b.graspable || b.score < cell.min_score) continue;
    if (!inputs.need.count(b.colour)) continue;
    const Eigen::Vector2d xy = b.centre_B.head<2>();
    // The fence in height too: a brick's top lies within a few centimetres of the table.
    if (b.centre_B.z() < -0.01 || b.centre_B.z() > 0.06) continue;
    if (!InFence(cell, xy)) continue;
    // One brick of the family, as measured: a blob matched to no size, or whose sides are
    // off its size's (two bricks end to end read as a longer one), may be several bricks
    // and would put them all in the kit.
    if (!MeasuredAsOneBrick(b)) continue;

    // Seen in depth, a brick rests on the table (flat or on its side), not on something
    // else (a tool, another brick) that it would bring along.
    // Flat on another brick (a person dropped it there) it can be taken too, if nothing is
    // under the pads: they reach 8 mm down its 11 mm, not the brick below.
    const bool on_a_brick = std::abs(b.centre_B.z() - (2 * kBrickHeight + kStudHeight)) <= 0.003;
    if (!frame.depth.empty() && !RestsOnTable(b) &&
        !(on_a_brick && ChooseGrasp(b, frame, cell.stock, &seen.bricks).clear))
      continue;
    bool blocked = false;
    for (const Eigen::Vector2d& g : inputs.given_up) blocked = blocked || (g - xy).norm() < 0.01;
    if (blocked) continue;
    candidates.push_back(ChooseGrasp(b, frame, cell.stock, &seen.bricks));
    bool probed = false;
    for (const Eigen::Vector2d& p : inputs.probed) probed = probed || (p - xy).norm() < 0.045;
    if (!probed) candidates.back().probe = MayBeAPair(b, cell.stock);
    for (const Brick& o : seen.bricks)
      if (&o != &b && o.has_pose && o.colour == b.colour &&
          (o.centre_B - b.centre_B).head<2>().norm() < 0.5 * (o.length + b.length) + 0.006)
        candidates.back().touching.push_back(o.centre_B.head<2>());
    // A piece of its colour that perception did not take for a brick (one on its end, or
    // mostly hidden) can touch it too: small, so its centre lies within this brick's reach.
    for (const Rejection& r : seen.rejected) {
      if (r.colour != b.colour) continue;
      const auto p = frame.camera.BackProjectToPlane(r.u, r.v, b.centre_B.z());
      if (!p || (p->head<2>() - xy).norm() >= 0.5 * b.length + 0.012) continue;
      // Not a few pixels of noise: at least a third of a 1x2's end face (7.8 x 9.6 mm).
      const double d = (frame.camera.X_BC.inverse() * *p).z();
      const double area = r.area_px * (d / frame.camera.fx) * (d / frame.camera.fy);
      if (area >= 0.25e-4) candidates.back().touching.push_back(p->head<2>());
    }
  }
  if (candidates.empty()) return choice;
  int best_rank = 2;
  for (const Target& t : candidates) best_rank = std::min(best_rank, ColourRank(t.brick.colour));
  // Bricks with room for the fingers first; among those the strategy decides.
  const bool any_clear = std::any_of(candidates.begin(), candidates.end(), [&](const Target& t) {
    return t.clear && ColourRank(t.brick.colour) == best_rank;
  });
  const bool any_sure = std::any_of(candidates.begin(), candidates.end(), [&](const Target& t) {
    return (t.clear || !any_clear) && !t.probe && ColourRank(t.brick.colour) == best_rank;
  });
  for (int i = 0; i < static_cast<int>(candidates.size()); ++i) {
    const Target& t = candidates[i];
    if (ColourRank(t.brick.colour) != best_rank || (any_clear && !t.clear) || (any_sure && t.probe))
      continue;
    if (choice.chosen < 0) {
      choice.chosen = i;
      continue;
    }
    const Target& best = candidates[choice.chosen];
    const bool better = cell.strategy == "nearest"
                            ? (t.brick.centre_B - inputs.tcp_B).head<2>().norm() <
                                  (best.brick.centre_B - inputs.tcp_B).head<2>().norm()
                            : t.brick.u < best.brick.u;  // left-most in the camera image
    if (better) choice.chosen = i;
  }
  return choice;
}

Eigen::Vector2d BinSlot(const CellConfig& c, int k) {
  // A 3 x 4 grid of slots (bricks lie along x, the fingers close along y), so that bricks do
  // not pile up where perception could not count them. The first six are the grid's black
  // squares, none beside another; the next six come down between them. Past twelve, the grid
  // is used again.
  const double sx = 0.64 * c.bin_inner_half.x(), sy = 0.62 * c.bin_inner_half.y();
  const int i = k % 12;
  const int row = (i % 6) / 2;                         // along x: 0, 1, 2
  const int column = 2 * (i % 2) + (row + i / 6) % 2;  // along y: 0 .. 3
  return c.bin_centre + Eigen::Vector2d((row - 1) * sx, (column - 1.5) * sy / 1.5);
}

PickMotionOptions KitPickMotion(const CellConfig& cell, bool cobot) {
  PickMotionOptions motion;
  motion.hover_z = cell.clearance_z;
  motion.bin_release_z = std::max(0.12, cell.bin_floor_z + 0.10);
  motion.motion.cobot = cobot;
  return motion;
}

bool ClearsBinWalls(const Chain& chain, const CellConfig& cell, const JointTrajectory& t,
                    double below) {
  constexpr double kRoom = 0.01;   // m over the walls' top
  constexpr double kReach = 0.03;  // m around the TCP: the fingers, a long brick's ends
  for (size_t k = 0; k < t.positions.size(); k += (k + 4 < t.positions.size() ? 4 : 1)) {
    const Eigen::Vector3d p = ForwardKinematics(chain, t.positions[k]).translation();
    const Eigen::Vector2d d = (p.head<2>() - cell.bin_centre).cwiseAbs();
    const bool well_inside =
        d.x() < cell.bin_inner_half.x() - kReach && d.y() < cell.bin_inner_half.y() - kReach;
    if (!well_inside && p.z() - below < cell.bin_top_z + kRoom) return false;
  }
  return true;
}

PickPlan PlanKitPick(const Chain& chain, const CellConfig& cell, const JointVector& q,
                     const PickTarget& target, PickMotionOptions* motion) {
  // The held brick hangs up to 2 cm below the TCP (one on its side, grasped across its height).
  constexpr double kHeldBelow = 0.02;  // m
  const double usual = KitPickMotion(cell, motion->motion.cobot).bin_release_z;
  for (double above : {-0.01, 0.01, 0.03, 0.04, 0.05}) {
    const double z = cell.bin_top_z + above;
    if (z >= usual || z <= cell.bin_floor_z + kReleaseAboveFloor) continue;
    PickMotionOptions low = *motion;
    low.bin_release_z = z;
    PickPlan plan = PlanPicks(chain, q, {target}, low);
    if (!plan.ok()) continue;
    for (const TrajectorySegment& s : plan.segments)
      if (s.phase == "transfer" && ClearsBinWalls(chain, cell, s.trajectory, kHeldBelow)) {
        *motion = low;
        return plan;
      }
  }
  motion->bin_release_z = usual;
  return PlanPicks(chain, q, {target}, *motion);
}

Eigen::Vector2d HeldOffsetAtRelease(const Chain& chain, const PickPlan& plan,
                                    const PickTarget& target, const Eigen::Vector3d& centre) {
  const JointVector* q_grasp = nullptr;
  const JointVector* q_release = nullptr;
  for (const TrajectorySegment& s : plan.segments) {
    if (s.phase == "descend") q_grasp = &s.trajectory.positions.back();
    if (s.phase == "transfer") q_release = &s.trajectory.positions.back();
  }
  ThrowUnless(q_grasp != nullptr && q_release != nullptr,
              "held offset: the plan has no descend and transfer moves");
  const Eigen::Matrix3d R_grasp = ForwardKinematics(chain, *q_grasp).linear();
  const Eigen::Matrix3d R_release = ForwardKinematics(chain, *q_release).linear();
  const Eigen::Vector3d in_hand = R_grasp.transpose() * (centre - target.grasp_B);
  return (R_release * in_hand).head<2>();
}

PickPlan PlanKitPickOverSlot(const Chain& chain, const CellConfig& cell, const JointVector& q,
                             const PickTarget& target, const Eigen::Vector3d& centre,
                             const Eigen::Vector2d& slot, PickMotionOptions* motion,
                             Eigen::Vector2d* lands_at) {
  // Under a millimetre off its centre, a brick is let go with the TCP over its slot.
  constexpr double kOffCentre = 0.001;  // m
  motion->bin_B = Eigen::Vector3d(slot.x(), slot.y(), 0);
  PickPlan plan = PlanKitPick(chain, cell, q, target, motion);
  if (!plan.ok()) return plan;
  const Eigen::Vector2d held = HeldOffsetAtRelease(chain, plan, target, centre);
  *lands_at = slot + held;
  if ((centre - target.grasp_B).head<2>().norm() < kOffCentre) return plan;
  PickMotionOptions centred = *motion;
  centred.bin_B.head<2>() = slot - held;
  PickPlan again = PlanKitPick(chain, cell, q, target, &centred);
  if (!again.ok()) return plan;
  const Eigen::Vector2d held_again = HeldOffsetAtRelease(chain, again, target, centre);
  if ((held_again - held).norm() > kOffCentre) return plan;
  *motion = centred;
  *lands_at = centred.bin_B.head<2>() + held_again;
  return again;
}

}  // namespace brickkit
