#include "brickkit/push_log.hpp"

#include <cmath>

#include "brickkit/brick_family.hpp"
#include "brickkit/target_choice.hpp"

namespace brickkit {

namespace {

// The gap between two bricks' top faces along the line between their centres (negative when
// they overlap), m: the centres' distance less each face's half extent along that line.
double GapBetween(const Brick& a, const Brick& b) {
  const Eigen::Vector2d d = (b.centre_B - a.centre_B).head<2>();
  const double n = d.norm();
  if (n < 1e-9) return -1;
  const Eigen::Vector2d u = d / n;
  auto half_extent = [&](const Brick& k) {
    const Eigen::Vector2d axis(std::cos(k.yaw), std::sin(k.yaw));
    return 0.5 * (std::abs(u.dot(axis)) * k.length +
                  std::abs(u.x() * axis.y() - u.y() * axis.x()) * k.width);
  };
  return n - half_extent(a) - half_extent(b);
}

}  // namespace

void PushLog::Add(const Eigen::Vector2d& at, const Eigen::Vector2d& to, const std::string& size,
                  const std::string& colour, bool along) {
  pushes_.push_back({at, to, size, colour, along, TimesPushed(at) + 1, -1});
}

void PushLog::Judge(const DetectionResult& seen) {
  // Held: one of its size where it was or went (beside it there may be a neighbour: regression
  // 19085). Came apart: none of its size, but two bricks of its colour there with a gap between
  // (pieces of one brick that perception tiles touch: a 2x3 moved whole and read as a 2x2 and
  // a 1x2).
  // One piece of a pair may slide on past where the push should have left it, by up to 2 cm
  // (regression 13106); its partner is looked for that much farther out (regression 27024:
  // two 2x2 end to end read as a 2x4 came apart, the far one 4.3 cm from where the push went,
  // the push was never judged, and a later push shoved them together again and they were
  // kitted as one 2x4).
  constexpr double kApart = 0.003;    // m
  constexpr double kSlidesOn = 0.02;  // m
  for (Push& p : pushes_) {
    if (p.held >= 0) continue;
    std::vector<const Brick*> near, around;  // within kSameBlob; within kSameBlob + kSlidesOn
    bool same_size = false;
    for (const Brick& b : seen.bricks) {
      const Eigen::Vector2d xy = b.centre_B.head<2>();
      if (!b.has_pose || b.colour != p.colour || !p.Near(xy, kSameBlob + kSlidesOn)) continue;
      around.push_back(&b);
      if (!p.Near(xy, kSameBlob)) continue;
      near.push_back(&b);
      same_size = same_size || b.size == p.size;
    }
    bool apart = false;
    for (const Brick* a : near)
      for (const Brick* b : around) apart = apart || (a != b && GapBetween(*a, *b) >= kApart);
    if (same_size) {
      p.held = 1;
    } else if (apart) {
      p.held = 0;
    }
  }
}

int PushLog::TimesPushed(const Eigen::Vector2d& xy) const {
  // A blob that moved whole is found again near where it was pushed to: it carries the count
  // of that push (a blob shoved along the table is not pushed again and again).
  int times = 0;
  for (const Push& p : pushes_)
    if (p.Near(xy, kSameBlob)) times = std::max(times, p.count);
  return times;
}

bool PushLog::PushedOnlyTheOtherWay(const Eigen::Vector2d& xy, bool along) const {
  bool any = false;
  for (const Push& p : pushes_)
    if (p.Near(xy, kSameBlob)) {
      if (p.along == along) return false;
      any = true;
    }
  return any;
}

bool PushLog::MayPushBlob(const Eigen::Vector2d& xy, bool along) const {
  const int times = TimesPushed(xy);
  return times < 2 || (times == 2 && PushedOnlyTheOtherWay(xy, along));
}

std::optional<bool> PushLog::PairProbe(const Brick& b, const std::vector<std::string>& stock,
                                       double* push_yaw, bool* known_pair) const {
  *push_yaw = b.yaw;
  *known_pair = false;
  const std::optional<bool> pair = MayBeAPair(b, stock);
  if (!pair) return std::nullopt;
  // A square blob's axes are the image's guess (a square looks the same turned by 90 deg): two
  // 1x2 side by side may have their seam across the axis pushed along, and then both move
  // together as if one 2x2 (regression 13189 kitted both). It is pushed once along each axis.
  const BrickSize& size = BrickSizeByName(b.size);
  if (std::abs(size.length - size.width) < 0.0012) {
    const int times = TimesPushed(b.centre_B.head<2>());
    if (times == 1) *push_yaw = b.yaw + 0.5 * M_PI;
    return times < 2 ? pair : std::nullopt;
  }
  // Probed here as this size and it held together: one brick. Seen as another size since (a
  // 2x2 pushed against a 1x2 now looks like a 2x3; regression 14033 took both as one), it is
  // probed again, up to twice in all. Probed here as this size and it came apart, it is two
  // bricks pushed back together (regression 17119: a 2x3 came apart into a 1x2 and a 2x2, the
  // 2x2's probe shoved it back against the 1x2, and the "2x3" was picked, both bricks with it):
  // probed again, and after two pushes not picked as one.
  // A push of this size here that was never judged (what was seen after it was neither one
  // of its size where it should be nor two bricks apart) vouches for nothing: after two
  // pushes, such a blob is not picked as one either (regression 27024).
  const Eigen::Vector2d xy = b.centre_B.head<2>();
  bool came_apart = false, unjudged = false;
  for (const Push& p : pushes_)
    if (p.Near(xy, 0.045) && p.size == b.size && p.colour == b.colour) {
      if (p.held == 1) return std::nullopt;
      came_apart = came_apart || p.held == 0;
      unjudged = unjudged || p.held < 0;
    }
  if (TimesPushed(xy) < 2) return pair;
  *known_pair = came_apart || unjudged;
  return std::nullopt;
}

void PushLog::Taken(const Eigen::Vector2d& xy, const std::string& size, const std::string& colour) {
  std::erase_if(pushes_, [&](const Push& p) {
    return p.held == 1 && p.size == size && p.colour == colour && (p.to - xy).norm() < kSameBlob;
  });
}

std::vector<Eigen::Vector2d> PushLog::Probed() const {
  std::vector<Eigen::Vector2d> out;
  for (const Push& p : pushes_) out.push_back(p.at);
  for (const Push& p : pushes_) out.push_back(p.to);
  return out;
}

}  // namespace brickkit
