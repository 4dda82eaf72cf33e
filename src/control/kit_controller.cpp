#include "brickkit/kit_controller.hpp"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <ostream>
#include <sstream>

#include "brickkit/brick_family.hpp"
#include "brickkit/errors.hpp"
#include "brickkit/limit_checker.hpp"
#include "brickkit/panda.hpp"
#include "brickkit/pick_motion.hpp"
#include "control/grasp_clearance.hpp"
#include "core/atomic_file.hpp"
#include "perception/output.hpp"

namespace brickkit {

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

constexpr double kOpenSpeed = 0.2;  // m/s, opening the fingers (the hand's maximum)
// Around a target, this far (m) must be in view before it is picked: the longest brick's half
// length and a touching neighbour's width. Higher than kArmAbove (m) is the arm, not a brick.
constexpr double kLookAround = 0.04, kArmAbove = 0.06;
// Positions in B of the chain's joints and tip at q (for masking the arm out of the images).
std::vector<Eigen::Vector3d> ArmPoints(const Chain& chain, const JointVector& q) {
  std::vector<Eigen::Vector3d> points = {Eigen::Vector3d::Zero()};
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int i = 0; i < kChainDof; ++i) {
    X = X * chain.joint_origin(i) * Eigen::AngleAxisd(q[i], chain.joint_axis(i));
    points.push_back(X.translation());
  }
  points.push_back((X * chain.tip_offset()).translation());
  return points;
}

double DistanceToSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

}  // namespace

KitController::KitController(Backend backend, const Chain& chain, CellConfig cell,
                             Perception perception, std::function<void(double)> wait)
    : backend_(backend),
      chain_(chain),
      cell_(std::move(cell)),
      perception_(std::move(perception)),
      wait_(std::move(wait)) {}

// A frame that is no newer than the last shows the cell as it was before: the bin before the
// last release, a brick already taken (regression 22019 with a freeze: the two frames after
// the first pick repeated the first, which showed the bin empty; the pick had taken a red 2x4
// with the red 1x4 beside it, and a third red was placed for an order of two). It is taken
// again while the camera catches up; 1 s of the same frame is a fault of the camera.
constexpr int kStaleRetries = 10;
constexpr double kStaleWait = 0.1;  // s

Frame KitController::CaptureFresh() {
  Frame f = backend_.camera->Capture();
  for (int retry = 0; last_timestamp_s_ && f.timestamp_s <= *last_timestamp_s_; ++retry) {
    if (retry == kStaleRetries)
      throw BackendError("camera: the same frame for " +
                         std::to_string(kStaleRetries * kStaleWait) +
                         " s (its timestamp no newer than the last)");
    wait_(kStaleWait);
    f = backend_.camera->Capture();
  }
  last_timestamp_s_ = f.timestamp_s;
  return f;
}

DetectionResult KitController::Perceive(const KitRunOptions& options, const std::string& tag) {
  last_frame_ = CaptureFresh();
  DetectionResult result = perception_.Detect(last_frame_);
  if (options.observer != nullptr)
    options.observer->OnFrame(tag, last_frame_, backend_.arm->state().q, &result);
  if (!options.frames_dir.empty()) {
    cv::Mat drawn = last_frame_.bgr.clone();
    perception::Annotate(drawn, result);
    char name[64];
    std::snprintf(name, sizeof(name), "/frame_%04d_%s.png", frame_index_, tag.c_str());
    PendingFile out(options.frames_dir + name);
    if (cv::imwrite(out.temp_path(), drawn)) out.Commit();
  }
  ++frame_index_;
  return result;
}

bool KitController::HazardIn(const Frame& f) const {
  if (f.depth.empty()) return false;  // a camera without depth cannot see people: no check
  const CameraModel& c = f.camera;
  const std::vector<Eigen::Vector3d> arm = ArmPoints(chain_, backend_.arm->state().q);
  constexpr int kStep = 4;  // every 4th pixel in each direction
  double area = 0;
  for (int v = 0; v < f.depth.rows; v += kStep) {
    const float* row = f.depth.ptr<float>(v);
    for (int u = 0; u < f.depth.cols; u += kStep) {
      const double d = row[u];
      if (!(d > 0.05)) continue;
      const Eigen::Vector3d p = c.PointAtDepth_B(u, v, d);
      if (p.z() < cell_.hazard_height || p.z() > 1.0) continue;
      if (!InFence(cell_, p.head<2>())) continue;
      bool own_arm = false;
      for (size_t i = 0; i + 1 < arm.size() && !own_arm; ++i)
        own_arm = DistanceToSegment(p, arm[i], arm[i + 1]) < 0.13;
      if (own_arm) continue;
      area += std::pow(kStep * d / c.fx, 2);
    }
  }
  return area > cell_.hazard_min_area;
}

bool KitController::InBin(const Eigen::Vector2d& xy) const {
  const Eigen::Vector2d d = (xy - cell_.bin_centre).cwiseAbs();
  return d.x() < cell_.bin_inner_half.x() + 0.005 && d.y() < cell_.bin_inner_half.y() + 0.005;
}

bool KitController::OnBinSurface(double u, double v) const {
  const cv::Mat& depth = last_frame_.depth;
  if (depth.empty()) return false;
  const CameraModel& cam = last_frame_.camera;
  // A brick lying in the bin shows its top 7.8 mm or more above the floor (a 1x2 on its side)
  // and stands clear of the walls' planes. Within these margins a point is the bin's own.
  constexpr double kFloor = 0.003, kWall = 0.002;  // m
  constexpr int kReach = 2;                        // pixels around (u, v): a 5 x 5 window
  const int cu = static_cast<int>(std::lround(u)), cv_ = static_cast<int>(std::lround(v));
  int points = 0;
  for (int y = cv_ - kReach; y <= cv_ + kReach; ++y) {
    for (int x = cu - kReach; x <= cu + kReach; ++x) {
      if (x < 0 || y < 0 || x >= depth.cols || y >= depth.rows) continue;
      const double d = depth.at<float>(y, x);
      if (!(d > 0)) return false;
      const Eigen::Vector3d p_B = cam.PointAtDepth_B(x, y, d);
      const Eigen::Vector2d inside =
          cell_.bin_inner_half - (p_B.head<2>() - cell_.bin_centre).cwiseAbs();
      const bool floor = p_B.z() < cell_.bin_floor_z + kFloor;
      const bool wall_face = inside.minCoeff() < kWall;  // on an inner face, or past it
      if (!floor && !wall_face) return false;
      ++points;
    }
  }
  return points > 0;
}

bool KitController::RaiseOutOfBin(bool cobot, Report* report) {
  const Eigen::Vector3d p = ForwardKinematics(chain_, backend_.arm->state().q).translation();
  const Eigen::Vector2d d = (p.head<2>() - cell_.bin_centre).cwiseAbs();
  const Eigen::Vector2d outer = cell_.bin_inner_half + Eigen::Vector2d::Constant(0.05);
  if (d.x() > outer.x() || d.y() > outer.y()) return true;
  return RiseTo(KitPickMotion(cell_, cobot).bin_release_z, cobot, report);
}

bool KitController::RiseTo(double z, bool cobot, Report* report) {
  const JointVector q = backend_.arm->state().q;
  const double dz = z - ForwardKinematics(chain_, q).translation().z();
  if (dz < 0.001) return true;
  JointTrajectory up;
  return PlanVerticalMove(chain_, q, dz, KitPickMotion(cell_, cobot).motion, &up) &&
         Move(up, nullptr, report).ok();
}

bool KitController::ClearOfPeople(const Frame& seen, const KitRunOptions& options, Report* report,
                                  bool* stopped) {
  const bool hazard = HazardIn(seen);
  if (options.observer != nullptr) options.observer->OnHazard(hazard);
  *stopped = hazard;
  if (!hazard) return true;
  ++report->protective_stops;
  const double stop_start = backend_.arm->state().time_s;
  while (backend_.arm->state().time_s - stop_start < cell_.wait_s) {
    wait_(0.25);
    const Frame look = CaptureFresh();
    const bool still = HazardIn(look);
    if (options.observer != nullptr) {
      options.observer->OnFrame("hazard", look, backend_.arm->state().q, nullptr);
      options.observer->OnHazard(still);
    }
    if (!still) return true;
  }
  return false;
}

bool KitController::Reconnect(const std::string& why, Report* report) {
  for (int attempt = 1; attempt <= cell_.reconnect_attempts; ++attempt) {
    if (attempt > 1) wait_(CellConfig::kReconnectPause);
    bool ok = backend_.arm->Reconnect();
    if (ok) {
      try {
        backend_.gripper->state();
      } catch (const ConnectionLost&) {  // the hand's link went too
        ok = backend_.gripper->Reconnect();
      }
    }
    if (ok) {
      ++report->reconnects;
      report->warnings.push_back("the link to the robot was lost (" + why +
                                 "); reconnected at attempt " + std::to_string(attempt) +
                                 ", resumed");
      if (progress_ != nullptr) *progress_ << "reconnected after: " << why << "\n" << std::flush;
      return true;
    }
  }
  return false;
}

bool KitController::TouchingStayed(const Target& t, const KitRunOptions& options) {
  const DetectionResult now = Perceive(options, "check");
  const CameraModel& c = last_frame_.camera;
  for (const Eigen::Vector2d& p : t.touching) {
    bool there = false;
    for (const Brick& o : now.bricks)
      there = there || (o.has_pose && o.colour == t.brick.colour &&
                        (o.centre_B.head<2>() - p).norm() < 0.015);
    for (const Rejection& r : now.rejected) {
      if (there || r.colour != t.brick.colour) continue;
      const auto q = c.BackProjectToPlane(r.u, r.v, t.brick.centre_B.z());
      there = q && (q->head<2>() - p).norm() < 0.015;
    }
    if (there) continue;
    // Not seen: gone, unless something (the arm) stands between it and the camera.
    const Eigen::Vector3d top(p.x(), p.y(), kBrickHeight);
    const auto uv = c.Project(top);
    if (!uv || last_frame_.depth.empty()) continue;
    const int u = static_cast<int>(std::lround(uv->x())),
              v = static_cast<int>(std::lround(uv->y()));
    if (u < 0 || v < 0 || u >= last_frame_.depth.cols || v >= last_frame_.depth.rows) continue;
    const double expected = (c.X_BC.inverse() * top).z();
    if (last_frame_.depth.at<float>(v, u) < expected - 0.02) continue;  // hidden
    return false;
  }
  return true;
}

bool KitController::PushApart(const DetectionResult& seen, const Order& need, bool cobot,
                              Report* report) {
  for (const Brick& b : seen.bricks) {
    // A blob that is no one brick as measured, or a connected shape (not graspable).
    if (!b.has_pose || !need.count(b.colour) || (b.graspable && MeasuredAsOneBrick(b))) continue;
    if (b.centre_B.z() > 0.03) continue;             // not a blob lying on the table
    if (b.note == kNoteMayContinueHidden) continue;  // under a hand or an arm, perhaps
    // Side by side (wider than any one brick): push one half along the long axis. End to end:
    // push one end across. Twice at most, or a third time if it was pushed only the other way
    // so far (regression 19114: two 2x4 side by side, pushed along twice, ended end to end).
    const bool along = b.width > 0.020;
    if (!pushes_.MayPushBlob(b.centre_B.head<2>(), along)) continue;
    if (PushBlob(b, along, cobot, "touching bricks, read as no one brick", report)) return true;
  }
  // A blob of a needed colour that perception read as no brick at all (three bricks in a
  // clump, one partly over another): too large for one brick, it is shoved along x through one
  // half of it. A piece smaller than that is one brick seen oddly (on its end, tilted).
  double smallest = std::numeric_limits<double>::infinity();
  for (const BrickSize& s : StockedSizes(cell_.stock))
    smallest = std::min(smallest, s.length * s.width);
  const CameraModel& cam = last_frame_.camera;
  for (const Rejection& r : seen.rejected) {
    // Not a tool or a shadow (clutter seed 16006: a red tool read as no bricks was shoved
    // twice while the robot waited for more red).
    if (!need.count(r.colour) || r.not_bricks) continue;
    const auto p = cam.BackProjectToPlane(r.u, r.v, kBrickHeight + kStudHeight);
    if (!p) continue;
    const Eigen::Vector2d xy = p->head<2>();
    if (!InFence(cell_, xy) || InBin(xy)) continue;
    const double d = (cam.X_BC.inverse() * *p).z();
    const double area = r.area_px * (d / cam.fx) * (d / cam.fy);
    if (area < 1.5 * smallest) continue;
    const auto top = HighestWithin(last_frame_, xy, 0.01);
    if (top && *top > 0.03) continue;  // on something tall: not a blob lying on the table
    if (pushes_.TimesPushed(xy) >= 2) continue;
    Brick b;
    b.colour = r.colour;
    b.has_pose = true;
    b.centre_B = Eigen::Vector3d(xy.x(), xy.y(), top.value_or(kBrickHeight + kStudHeight));
    b.yaw = 0;
    b.length = b.width = std::sqrt(area);
    if (PushBlob(b, true, cobot, "a blob of no brick size", report)) return true;
  }
  return false;
}

std::optional<Eigen::Vector2d> KitController::FreeSpot(const Eigen::Vector2d& from) const {
  constexpr double kStep = 0.03, kRoom = 0.04;  // m
  std::vector<Eigen::Vector2d> spots;
  for (double x = cell_.fence_min.x() + kRoom; x <= cell_.fence_max.x() - kRoom; x += kStep)
    for (double y = cell_.fence_min.y() + kRoom; y <= cell_.fence_max.y() - kRoom; y += kStep) {
      const Eigen::Vector2d p(x, y);
      if (!InReach(cell_, p)) continue;
      const Eigen::Vector2d d = (p - cell_.bin_centre).cwiseAbs();
      if (d.x() < cell_.bin_inner_half.x() + 0.05 && d.y() < cell_.bin_inner_half.y() + 0.05)
        continue;
      spots.push_back(p);
    }
  std::sort(spots.begin(), spots.end(),
            [&](const auto& a, const auto& b) { return (a - from).norm() < (b - from).norm(); });
  for (const Eigen::Vector2d& p : spots) {
    if ((p - from).norm() < 0.06) continue;  // not back onto the pile it came from
    const auto highest = HighestWithin(last_frame_, p, kRoom);
    if (highest && *highest < 0.003) return p;
  }
  return std::nullopt;
}

bool KitController::SetAside(const DetectionResult& seen, const Order& need, bool cobot,
                             Report* report) {
  constexpr int kMaxSetAside = 3;
  if (set_aside_ >= kMaxSetAside) return false;
  for (const Brick& under : seen.bricks) {
    if (!under.has_pose) continue;
    for (const Brick& top : seen.bricks) {
      if (&top == &under || !top.has_pose) continue;
      // A pile with a needed brick in it (on top, maybe tilted, or under): the top one goes.
      if (!need.count(under.colour) && !need.count(top.colour)) continue;
      // Higher by a brick, and over it: lying on it, at least partly.
      if (top.centre_B.z() < under.centre_B.z() + 0.004 || top.centre_B.z() > 0.06) continue;
      if ((top.centre_B - under.centre_B).head<2>().norm() > 0.5 * (top.length + under.length))
        continue;
      const auto spot = FreeSpot(top.centre_B.head<2>());
      if (!spot || !RaiseOutOfBin(cobot, report)) return false;
      ++set_aside_;
      const Target t = ChooseGrasp(top, last_frame_, cell_.stock);
      const Eigen::Vector3d grasp(t.at.x(), t.at.y(), top.centre_B.z() + 0.001);
      PickMotionOptions motion = KitPickMotion(cell_, cobot);
      const PickPlan take = PlanPicks(chain_, backend_.arm->state().q, {{grasp, t.yaw}}, motion);
      if (!take.ok()) return false;
      // Put down with its underside a few millimetres over the table.
      const Eigen::Vector3d down(spot->x(), spot->y(), kBrickHeight + kStudHeight + 0.004);
      if (!Move(take.segments[0].trajectory, nullptr, report).ok()) return false;
      backend_.gripper->Move(t.opening, kOpenSpeed);
      if (!Move(take.segments[1].trajectory, nullptr, report).ok()) return false;
      // Whatever it is (a tilted brick reads narrower than it is): held if the fingers stop
      // on something.
      constexpr double kAnyWidth = 0.02;  // m either side of the expected width
      const bool held = backend_.gripper->Grasp(t.width, cell_.grasp_speed, cell_.grasp_force,
                                                kAnyWidth, kAnyWidth);
      if (!Move(take.segments[2].trajectory, nullptr, report).ok()) return false;
      if (held) {
        const PickPlan put = PlanPicks(chain_, backend_.arm->state().q, {{down, t.yaw}}, motion);
        if (!put.ok() || !Move(put.segments[0].trajectory, nullptr, report).ok() ||
            !Move(put.segments[1].trajectory, nullptr, report).ok())
          return false;
        backend_.gripper->Move(t.opening, kOpenSpeed);
        if (!Move(put.segments[2].trajectory, nullptr, report).ok()) return false;
      } else {
        backend_.gripper->Move(t.opening, kOpenSpeed);
      }
      report->warnings.push_back("set aside the " + top.colour + " brick lying on a " +
                                 under.colour + " one" + (held ? "" : " (the grasp missed)"));
      ++report->set_aside;
      return true;
    }
  }
  return false;
}

bool KitController::PushBlob(const Brick& b, bool along, bool cobot, const std::string& why,
                             Report* report) {
  constexpr double kPushZ = 0.003 + kPadReach;  // TCP height: the pads' bottom 3 mm up
  constexpr double kLeadIn = 0.025;             // m from the blob's edge to the fingers' start
  {
    const Eigen::Vector2d c = b.centre_B.head<2>();
    const bool side_by_side = along;
    const Eigen::Vector2d a(std::cos(b.yaw), std::sin(b.yaw)), n(-a.y(), a.x());
    const Eigen::Vector2d dir = side_by_side ? a : n;
    // The closed fingers are a block 20 mm across the brick's axis and 18 mm along it. Along:
    // the block's edge just past the middle (the seam of a pair), so only one half is pushed.
    // Across: the block overhangs one end and meets only its last 7 mm, less than the shortest
    // brick (a 1x2 is 7.8 mm wide), so it pushes one brick of an end-to-end pair whichever end
    // the short one is at (regression 15116: a 2x2 and a 1x2 seen as a 2x3, pushed across the
    // seam, moved together and were kitted as one blue).
    constexpr double kEndContact = 0.007;  // m
    const Eigen::Vector2d first_off =
        side_by_side ? n * 0.0105 : a * (0.5 * b.length - kEndContact + 0.009);
    const double extent = side_by_side ? b.length : b.width;
    // The fingers meet the blob's edge and carry it `stroke` on: past its middle, or, near the
    // fence, 12 mm (enough to set one of a pair visibly apart from the other).
    constexpr double kShortStroke = 0.012;  // m
    // What stands ahead of the blob: higher than 5 mm over the table (a brick's top is at
    // 11.4 mm), no more than 4 mm from the next (touching), in the corridor the blob sweeps
    // less 2 mm each side (not a brick beside it).
    constexpr double kStanding = 0.005, kTouching = 0.004, kCorridorMargin = 0.002;  // m
    // First the way that leaves the brick farther inside the fence and the reach: a push
    // towards their edge can shove it, or a neighbour ahead of it, out (regression 12164: a
    // 1x2 ahead of a pushed 2x6 ended 0.28 m from the base).
    auto room = [&](const Eigen::Vector2d& p) {
      return std::min({p.x() - cell_.fence_min.x(), cell_.fence_max.x() - p.x(),
                       p.y() - cell_.fence_min.y(), cell_.fence_max.y() - p.y(),
                       p.norm() - cell_.reach_min});
    };
    const double out = room(c + dir * extent) >= room(c - dir * extent) ? 1.0 : -1.0;
    // One half or end first, then the other: near the fence only one of them may have room
    // (regression 19048: a red 2x6 and 1x2 end to end, the 1x2's end 4 cm from the fence).
    for (const double half : {1.0, -1.0})
      for (const auto& [sense, stroke] :
           {std::pair{out, 0.5 * extent + 0.01}, std::pair{-out, 0.5 * extent + 0.01},
            std::pair{out, kShortStroke}, std::pair{-out, kShortStroke}}) {
        const Eigen::Vector2d off = half * first_off;
        const Eigen::Vector2d start = c + off - sense * dir * (0.5 * extent + kLeadIn);
        const Eigen::Vector2d end = c + off + sense * dir * (stroke - 0.5 * extent);
        auto inside = [&](const Eigen::Vector2d& p) { return InFence(cell_, p) && !InBin(p); };
        // The pushed brick ends up about this far along, and must stay a candidate: its centre
        // inside the fence with a centimetre to spare (regression 11023 pushed one out), and
        // within reach (regression 12164 pushed a blue to 0.27 m from the base).
        // The half or end pushed (a brick of a pair) ends up `stroke` on from where it was, or
        // up to 2 cm farther (it slides on: regression 13106).
        const Eigen::Vector2d to = c + sense * dir * stroke;
        const Eigen::Vector2d beyond = to + sense * dir * 0.01;
        const Eigen::Vector2d part_to = c + off + sense * dir * stroke;
        if (!inside(start) || !inside(end) || !inside(beyond) || !InReach(cell_, beyond) ||
            !InReach(cell_, to) || !InReach(cell_, part_to + sense * dir * 0.02))
          continue;
        // Bricks touching the blob ahead of it are shoved as far, and must stay candidates too
        // (regression 21025: a red 2x3 end to end with a pushed 2x4 ended 1 mm past the fence).
        const double across = side_by_side ? b.width : b.length;
        const Eigen::Vector2d front = c + sense * dir * (0.5 * extent);
        if (const auto ahead = ShovedAhead(last_frame_, front, sense * dir,
                                           0.5 * across - kCorridorMargin, kTouching, kStanding);
            ahead && *ahead > 0) {
          const Eigen::Vector2d far = front + sense * dir * (*ahead + stroke);
          if (!inside(far) || !InReach(cell_, far)) continue;
        }
        const auto at_start = HighestUnderPads(last_frame_, start, b.yaw, 0.0);
        if (at_start && *at_start > 0.002) continue;  // something where the fingers come down
        if (!RaiseOutOfBin(cobot, report))
          throw BackendError("the arm stopped on its way up out of the bin");
        PickMotionOptions motion;
        motion.hover_z = cell_.clearance_z;
        motion.motion.cobot = cobot;
        const Eigen::Vector3d from(start.x(), start.y(), kPushZ);
        const PickPlan plan = PlanPicks(chain_, backend_.arm->state().q, {{from, b.yaw}}, motion);
        if (!plan.ok()) continue;
        MotionOptions slow = motion.motion;
        slow.speed_scale = 0.2;
        JointTrajectory push, up;
        const JointVector& q_down = plan.segments[1].trajectory.positions.back();
        if (!PlanStraightMove(chain_, q_down,
                              Eigen::Vector3d((end - start).x(), (end - start).y(), 0), slow,
                              &push) ||
            !PlanVerticalMove(chain_, push.positions.back(), cell_.clearance_z - kPushZ,
                              motion.motion, &up))
          continue;
        backend_.gripper->Move(0.0, kOpenSpeed);
        if (!Move(plan.segments[0].trajectory, nullptr, report).ok() ||
            !Move(plan.segments[1].trajectory, nullptr, report).ok() ||
            !Move(push, nullptr, report).ok() || !Move(up, nullptr, report).ok())
          throw BackendError("the arm stopped while pushing touching bricks apart");
        // Out of the way of the camera for the next look: where the arm waits after a release,
        // over the bin (from its rest posture the next approach would be twice as long).
        if (over_bin_q_) {
          MotionOptions mo;
          mo.cobot = cobot;
          const JointTrajectory back =
              PlanJointMove(chain_, backend_.arm->state().q, *over_bin_q_, mo);
          if (ClearsBinWalls(chain_, cell_, back, kPadReach) && !Move(back, nullptr, report).ok())
            throw BackendError("the arm stopped on its way back from a push");
        }
        // Where it was and, if it moved whole (stuck bricks), about where it is now, and which
        // way: a blob pushed twice is not pushed again that way wherever it went.
        pushes_.Add(c, to, b.size, b.colour, along);
        ++report->pushes;
        if (progress_ != nullptr) {
          std::ostringstream line;
          line << std::fixed << std::setprecision(3) << "push: " << b.colour << " "
               << (b.size.empty() ? "blob" : b.size) << " at (" << c.x() << ", " << c.y() << "), "
               << (along ? "one half along" : "one end across") << ": " << why;
          *progress_ << line.str() << "\n" << std::flush;
        }
        return true;
      }
  }
  return false;
}

Order KitController::CountBin(const DetectionResult& detections,
                              std::vector<std::string>* left_out) const {
  // Only released bricks are in the bin, each let go low over its own slot (slots are >= 5.7
  // cm apart). Every blob of a brick colour there is part of one: a detection, or a blob that
  // perception did not report as a brick (one on its side or tilted looks too small or too
  // elongated). Blobs of a colour closer than kSameBrick are pieces of one brick (a tilted
  // brick can be split in two).
  constexpr double kSameBrick = 0.03;  // m
  struct Blob {
    std::string colour;
    Eigen::Vector2d xy;
    double area = 0;     // m^2 seen of it from above
    bool whole = false;  // a detection measured as one whole family member
    std::string size;    // the member it measured as, if whole
  };
  // Less than this (m^2) is not a brick: a few pixels of a shadow tinted a brick's colour. The
  // smallest face of the family (a 1x2's end, 7.8 x 9.6 mm) shows more than twice as much.
  constexpr double kNotABrick = 0.3e-4;
  const CameraModel& cam = last_frame_.camera;
  std::vector<Blob> blobs;
  int bin_surface = 0;  // regions left out as the bin's own surface
  for (const Brick& b : detections.bricks) {
    if (!b.has_pose || !InBin(b.centre_B.head<2>())) continue;
    // A detection whose middle depth puts on the bin's floor or walls is a speck of the bin's
    // surface read as a brick (regression 19090: a blue "1x2" on a wall's top).
    if (OnBinSurface(b.u, b.v)) {
      ++bin_surface;
      continue;
    }
    const bool whole = MeasuredAsOneBrick(b);
    blobs.push_back(
        {b.colour, b.centre_B.head<2>(), b.length * b.width, whole, whole ? b.size : ""});
  }
  // A region of a brick colour four times the largest brick is not bricks in their slots: part
  // of the bin's own surface in a coloured light (regression 17119: 79 cm^2 of "blue" along a
  // wall counted as ten bricks). It is left out, and said so.
  double largest_brick = 0;
  for (const BrickSize& s : StockedSizes(cell_.stock))
    largest_brick = std::max(largest_brick, s.length * s.width);
  for (const Rejection& r : detections.rejected) {
    const auto p = cam.BackProjectToPlane(r.u, r.v, cell_.bin_floor_z + 0.01);
    if (!p || !InBin(p->head<2>())) continue;
    const double d = (cam.X_BC.inverse() * *p).z();  // a pixel there is d/fx wide
    const double area = r.area_px * (d / cam.fx) * (d / cam.fy);
    if (area > 4 * largest_brick) {
      if (left_out != nullptr) {
        std::ostringstream note;
        note << "a " << r.colour << " region of " << std::lround(area * 1e4)
             << " cm^2 in the bin is not bricks (four times the largest): not counted";
        if (std::find(left_out->begin(), left_out->end(), note.str()) == left_out->end())
          left_out->push_back(note.str());
      }
      continue;
    }
    // A smaller region of a brick colour that depth puts on the bin's floor or walls is the
    // bin's surface under a coloured light (a wall's shadow, tinted), not a brick: regression
    // 19090 counted 25 such specks as six fallen blue bricks.
    if (OnBinSurface(r.u, r.v)) {
      bin_surface += area >= kNotABrick;
      continue;
    }
    blobs.push_back({r.colour, p->head<2>(), area, false, ""});
  }
  if (bin_surface > 0 && left_out != nullptr) {
    const std::string note =
        "regions of a brick colour that depth puts on the bin's floor or walls are not bricks: "
        "not counted";
    if (std::find(left_out->begin(), left_out->end(), note) == left_out->end())
      left_out->push_back(note);
  }
  // Single-link groups per colour: a blob joins every group it is near (merging them).
  std::vector<int> group(blobs.size());
  for (size_t i = 0; i < blobs.size(); ++i) group[i] = static_cast<int>(i);
  for (size_t i = 0; i < blobs.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (blobs[i].colour == blobs[j].colour && (blobs[i].xy - blobs[j].xy).norm() < kSameBrick) {
        const int from = group[i], to = group[j];
        for (int& g : group)
          if (g == from) g = to;
      }
  struct Group {
    std::string colour;
    Eigen::Vector2d xy = Eigen::Vector2d::Zero();
    double area = 0;
    int whole = 0;                    // whole bricks seen in it
    int pieces = 0;                   // other blobs in it that are not specks
    std::vector<double> whole_areas;  // m^2, of each whole brick
    std::vector<std::string> whole_sizes;
  };
  std::map<int, Group> groups;
  for (size_t i = 0; i < blobs.size(); ++i) {
    Group& g = groups[group[i]];
    g.colour = blobs[i].colour;
    g.xy = blobs[i].xy;
    g.area += blobs[i].area;
    if (blobs[i].whole) {
      ++g.whole;
      g.whole_areas.push_back(blobs[i].area);
      g.whole_sizes.push_back(blobs[i].size);
    } else if (blobs[i].area >= 0.3e-4)
      ++g.pieces;
  }
  // A group seen much larger than the brick released at its slot is more than one brick
  // (two that came up together land as one blob): each brick's worth of area counts.
  constexpr double kSecondBrick = 1.6;  // area ratio; a tilted brick shows up to ~1.3x
  Order found;
  // Each brick let go is matched to one group at most, and each group to one brick, nearest
  // pairs first: a brick that slid from its slot towards a neighbour's is not taken for that
  // neighbour (regression 14186: a 2x6 ended 4 cm from a 2x3's slot and counted as two 2x3).
  constexpr double kMatch = 0.055;  // m, under the slots' 5.7 cm spacing
  std::map<int, const Released*> match;
  {
    struct Candidate {
      double distance;
      int group;
      const Released* released;
    };
    std::vector<Candidate> candidates;
    for (const auto& [id, g] : groups)
      for (const Released& r : released_)
        if (g.area >= kNotABrick && r.colour == g.colour && (r.slot - g.xy).norm() < kMatch)
          candidates.push_back({(r.slot - g.xy).norm(), id, &r});
    std::sort(candidates.begin(), candidates.end(),
              [](const Candidate& a, const Candidate& b) { return a.distance < b.distance; });
    std::vector<const Released*> used;
    for (const Candidate& c : candidates)
      if (!match.count(c.group) && std::find(used.begin(), used.end(), c.released) == used.end()) {
        match[c.group] = c.released;
        used.push_back(c.released);
      }
  }
  for (auto& [id, g] : groups) {
    if (g.area < kNotABrick) continue;
    const Released* nearest = match.count(id) ? match.at(id) : nullptr;
    // A whole brick larger than the one let go here, with no side the fingers closed on, is
    // not part of it: another brick (one that fell from the fingers and landed beside the
    // slot). It counts one, and the rest of the group is weighed against the brick let go
    // (regression 19068: a fallen 2x3 beside a 1x2's slot, weighed against the 1x2, had counted
    // as four).
    int others = 0;
    if (nearest && nearest->grip_width > 0 && nearest->area > 0) {
      constexpr double kSideTolerance = 0.0012;  // m, as LetGo matches the fingers' side
      for (size_t k = 0; k < g.whole_sizes.size();) {
        const BrickSize& s = BrickSizeByName(g.whole_sizes[k]);
        const bool has_grip_side = std::abs(s.width - nearest->grip_width) <= kSideTolerance ||
                                   std::abs(s.length - nearest->grip_width) <= kSideTolerance;
        if (has_grip_side || s.length * s.width <= nearest->area) {
          ++k;
          continue;
        }
        ++others;
        g.area -= g.whole_areas[k];
        --g.whole;
        g.whole_areas.erase(g.whole_areas.begin() + k);
        g.whole_sizes.erase(g.whole_sizes.begin() + k);
      }
      if (others > 0 && g.area < kNotABrick) {
        found[g.colour] += others;
        continue;
      }
    }
    int n = 1;
    // A narrow brick (1x4, 1x2) can land on its side, showing more than its top (and, near the
    // bin's walls, some of a side face in perspective): that is one brick, not two.
    constexpr double kSecondBrickOverSide = 1.25;
    // One blob alone is weighed against the largest brick that may have gone in (the fingers
    // measured only one of its sides); pieces against the brick as it was seen.
    const bool alone = g.whole + g.pieces <= 1;
    const double area = nearest ? (alone ? nearest->largest_area : nearest->area) : 0;
    const double side_area =
        nearest ? (alone ? nearest->largest_side_area : nearest->side_area) : 0;
    if (nearest && area > 0 && g.area > kSecondBrick * area &&
        g.area > kSecondBrickOverSide * side_area)
      n = std::max(2, static_cast<int>(std::lround(g.area / area)));
    // The brick let go there seen whole, beside other pieces of its colour: a tilted brick
    // shows in pieces, but not also whole, so each piece beside it is another brick (one that
    // came up with it standing on its end, say; regression 11134). Whole bricks smaller than
    // the one let go are pieces of it that perception took for bricks (a 1x4 read as two 1x2
    // end to end, regression 11010): the area rule above counts those.
    if (!nearest) {
      // No brick was let go here: one fell in (dropped on the way). Its pieces are weighed
      // against the largest brick the cell holds (regression 12062: a 2x6 leaning on a wall,
      // seen as a 1x4 and a 1x2, had counted as two).
      if (largest_brick > 0 && g.area > kSecondBrick * largest_brick)
        n = std::max(2, static_cast<int>(std::lround(g.area / largest_brick)));
      found[g.colour] += n;
      continue;
    }
    const bool released_seen_whole =
        nearest->area <= 0 ||
        std::any_of(g.whole_areas.begin(), g.whole_areas.end(),
                    [&](double a) { return std::abs(a - nearest->area) <= 0.2 * nearest->area; });
    if (g.whole > 0 && released_seen_whole) n = std::max(n, g.whole + g.pieces);
    found[g.colour] += n + others;
  }
  return found;
}

ExecutionResult KitController::Move(const JointTrajectory& t, const ExecutionMonitor& monitor,
                                    Report* report) {
  // The limits are checked again here, whatever the planner promised.
  if (const auto v = LimitChecker(chain_.limits()).Check(t.positions)) {
    ++report->limit_violations;
    report->errors.push_back("planned move breaks a limit, not executed: " + v->Describe());
    ExecutionResult r;
    r.status = ExecutionResult::Status::kRejected;
    return r;
  }
  const double speed_limit = cobot_ ? cell_.cobot_tcp_speed : cell_.max_tcp_speed;
  Eigen::Vector3d previous = ForwardKinematics(chain_, t.positions.front()).translation();
  for (size_t i = 10; i < t.positions.size(); i += 10) {
    const Eigen::Vector3d p = ForwardKinematics(chain_, t.positions[i]).translation();
    const double speed = (p - previous).norm() / (10 * t.dt);
    previous = p;
    if (speed > speed_limit * 1.02) {
      ++report->limit_violations;
      report->errors.push_back("planned move exceeds the TCP speed limit (" +
                               std::to_string(speed) + " m/s), not executed");
      ExecutionResult r;
      r.status = ExecutionResult::Status::kRejected;
      return r;
    }
  }
  ExecutionResult r = backend_.arm->Execute(t, monitor);
  if (r.status == ExecutionResult::Status::kRejected) {
    ++report->limit_violations;
    report->errors.push_back("the arm rejected a move: " + r.message);
  }
  return r;
}

JointVector KitController::Home() const {
  if (cell_.home_q.size() == static_cast<size_t>(kChainDof))
    return JointVector(cell_.home_q.data());
  return JointVector(panda::kHomeQ.data());
}

KitController::Released KitController::LetGo(const Target& target,
                                             const Eigen::Vector2d& slot) const {
  const Brick& b = target.brick;
  Released let_go{slot, b.colour};
  let_go.grip_width = target.width;
  if (b.size.empty()) return let_go;
  // A size the cell does not stock was a misreading (part of the brick hidden): it is the
  // smallest stocked size at least that large, as the bin will show it.
  const BrickSize* size = &BrickSizeByName(b.size);
  if (!cell_.stock.empty() &&
      std::find(cell_.stock.begin(), cell_.stock.end(), b.size) == cell_.stock.end()) {
    const BrickSize* larger = nullptr;
    for (const std::string& name : cell_.stock) {
      const BrickSize& s = BrickSizeByName(name);
      if (s.length * s.width >= size->length * size->width &&
          (!larger || s.length * s.width < larger->length * larger->width))
        larger = &s;
    }
    if (larger) size = larger;
  }
  let_go.area = size->length * size->width;
  let_go.side_area = size->length * (size->height + kStudHeight);
  // The fingers measured one side (target.width); the other came from an image that may have
  // seen only part of the brick (the arm over it: demo2 1409 took a 2x2 for a 1x2). Any
  // stocked brick with that side may be the one that went in.
  let_go.largest_area = let_go.area, let_go.largest_side_area = let_go.side_area;
  for (const BrickSize& s : StockedSizes(cell_.stock)) {
    if (std::abs(s.width - target.width) > 0.0012 && std::abs(s.length - target.width) > 0.0012)
      continue;
    let_go.largest_area = std::max(let_go.largest_area, s.length * s.width);
    let_go.largest_side_area =
        std::max(let_go.largest_side_area, s.length * (s.height + kStudHeight));
  }
  return let_go;
}

Report KitController::Run(const Order& order, const KitRunOptions& options) {
  const auto wall0 = Clock::now();
  cobot_ = options.cobot;
  Report report;
  report.order = order;
  released_.clear();
  pushes_.Clear();
  over_bin_q_.reset();
  progress_ = options.progress;
  set_aside_ = 0;
  const double t0 = backend_.arm->state().time_s;
  auto now = [&] { return backend_.arm->state().time_s; };

  PickMotionOptions motion = KitPickMotion(cell_, options.cobot);
  Eigen::Vector2d lands_at;  // where the brick being kitted comes down (PlanKitPickOverSlot)

  // The bin is seen only when the arm is not above it: a release is verified by the next image
  // taken with the arm elsewhere (over the next brick, or at home at the end).
  Order in_bin;   // verified by an image of the bin
  Order pending;  // released since the last verification
  // Bricks dropped on the way, maybe into the bin: per colour, how many may have fallen (the
  // one held, and those that touched it and may have come up with it).
  Order dropped_near_bin;
  Order released;                         // let go over the bin, or seen to fall into it
  std::vector<Eigen::Vector2d> given_up;  // places where a brick could not be picked
  // Bricks put back because a touching piece came up with them, and those tried once more.
  std::vector<Eigen::Vector2d> put_back, retried;
  double idle_since = now();
  int attempts_here = 0;
  Eigen::Vector2d last_target(1e9, 1e9);
  // Bin slots taken: one per brick let go, and one per brick dropped on its way there (it may
  // lie in the slot it was carried to: regression 22068 let the next brick go on top of a
  // fallen 2x2, which then showed as two pieces and was counted twice).
  int slots_used = 0;
  bool home_needed = false;
  bool counted_at_home = false;  // the bin's last count was taken with the arm at home

  auto remaining = [&] {
    Order r;
    for (const auto& [c, n] : order)
      if (n > in_bin[c] + pending[c]) r[c] = n - in_bin[c] - pending[c];
    return r;
  };
  // Every pick in the report, and its progress line (placed or not).
  auto record = [&](const PickRecord& pick) {
    report.picks.push_back(pick);
    if (options.progress == nullptr) return;
    std::ostringstream line;
    line << std::fixed << std::setprecision(2) << "pick " << report.picks.size() << ": "
         << pick.colour << " " << (pick.size.empty() ? "brick" : pick.size) << " at ("
         << std::setprecision(3) << pick.target_B[0] << ", " << pick.target_B[1]
         << std::setprecision(2) << ") attempt " << pick.attempts << " " << pick.outcome;
    for (const auto& [phase, t] : pick.phases_s) line << " " << phase << " " << t;
    line << " s | to go: " << Describe(remaining());
    *options.progress << line.str() << "\n" << std::flush;
  };

  // Counts the bin. `final`: trust the count whatever it says (the arm is out of the way);
  // otherwise a lower count than expected (the arm may hide part of the bin) leaves the
  // releases pending until a later look.
  auto verify_bin = [&](bool final) {
    if (pending.empty() && dropped_near_bin.empty() && !final) return;
    const Order counted =
        CountBin(Perceive(options, final ? "bin_final" : "bin"), &report.warnings);
    if (options.observer != nullptr) options.observer->OnBinCount(final, counted);
    // A brick dropped on the way may have fallen into the bin: one more of its colour than
    // expected is that brick, part of the kit; more, up to the bricks that touched it, are
    // those that came up with it and fell too. Those not seen yet may be seen by a later
    // count (the arm hid them).
    for (auto it = dropped_near_bin.begin(); it != dropped_near_bin.end();) {
      auto& [c, n] = *it;
      const int extra = (counted.count(c) ? counted.at(c) : 0) - in_bin[c] - pending[c];
      if (extra > 0) {
        const int fell = std::min(extra, n);
        pending[c] += fell;
        released[c] += fell;
        report.warnings.push_back(
            fell == 1 ? "a " + c + " brick that fell from the fingers is in the bin: counted"
                      : std::to_string(fell) + " " + c +
                            " bricks that fell from the fingers are in the bin: counted");
        n -= fell;
      }
      if (n <= 0) {
        it = dropped_near_bin.erase(it);
      } else {
        ++it;
      }
    }
    if (pending.empty() && !final) return;
    bool all_seen = true;
    for (const auto& [c, n] : pending)
      all_seen = all_seen && counted.count(c) && counted.at(c) >= in_bin[c] + n;
    if (!all_seen && !final) return;
    if (!final) {
      // The arm may hide part of the bin: a partly seen brick can look like two. Mid-run, a
      // count only confirms what was released; the count at home is the one that decides.
      Order confirmed = in_bin;
      for (const auto& [c, n] : pending) confirmed[c] += n;
      in_bin = confirmed;
      pending.clear();
      return;
    }
    if (!all_seen)
      for (const auto& [c, n] : pending)
        if (n > 0 && (!counted.count(c) || counted.at(c) < in_bin[c] + n))
          report.errors.push_back("released " + c + " bricks not all in the bin: it shows " +
                                  std::to_string(counted.count(c) ? counted.at(c) : 0) +
                                  ", expected " + std::to_string(in_bin[c] + n));
    in_bin = counted;
    pending.clear();
    counted_at_home = !home_needed;
    for (const auto& [c, n] : counted) {
      const int asked = order.count(c) ? order.at(c) : 0;
      if (n > asked)
        report.errors.push_back("the bin holds " + std::to_string(n) + " " + c + " (ordered " +
                                std::to_string(asked) + ")");
    }
  };

  // To the rest posture, out of the camera's view; false if the arm stopped on the way.
  auto go_home = [&] {
    if (!RaiseOutOfBin(options.cobot, &report)) return false;
    MotionOptions mo;
    mo.cobot = options.cobot;
    return Move(PlanJointMove(chain_, backend_.arm->state().q, Home(), mo), nullptr, &report).ok();
  };

  // The brick in the fingers, from a good grasp until it is let go or lost: what a resume after
  // a lost link needs to finish the pick.
  struct Holding {
    Target target;
    PickRecord pick;
    double pick_start = 0;
  };
  std::optional<Holding> holding;
  bool resume = false;  // the link came back: look, rise, then finish what was under way

  // The pick from the transfer on: carries the brick in the fingers to the bin along
  // `transfer`, lets it go and accounts for it. False: the arm stopped, the run ends.
  auto deliver = [&](const Target& target, const JointTrajectory& transfer, PickRecord& pick,
                     double pick_start) {
    const Brick& b = target.brick;
    const Eigen::Vector2d xy = b.centre_B.head<2>();
    const Eigen::Vector3d grasp(target.at.x(), target.at.y(), b.centre_B.z() + 0.001);
    // Transfer, watching the fingers: a drop stops the arm.
    double ts = now();
    bool dropped = false;
    const ExecutionResult tr = Move(
        transfer,
        [&](const ArmState&) {
          dropped = !backend_.gripper->state().is_grasped;
          return !dropped;
        },
        &report);
    pick.phases_s["transfer"] += now() - ts;
    if (tr.status == ExecutionResult::Status::kRejected) return false;
    ts = now();
    // Over the bin the table is in view. A brick that touched this one and has gone too
    // left with it: the fingers hold a connected shape (L, T) or bricks stuck together, not
    // one brick of the order. It goes back where it came from and is left there.
    if (!dropped && !target.touching.empty() && !TouchingStayed(target, options)) {
      holding.reset();  // not for the kit: a resume must not carry it to the bin
      const std::string where = "(" + std::to_string(xy.x()) + ", " + std::to_string(xy.y()) + ")";
      if (!RaiseOutOfBin(options.cobot, &report)) return false;
      const PickPlan back =
          PlanPicks(chain_, backend_.arm->state().q, {{grasp, target.yaw}}, motion);
      auto back_segment = [&](const char* phase) -> const JointTrajectory& {
        for (const TrajectorySegment& seg : back.segments)
          if (seg.phase == phase) return seg.trajectory;
        throw BackendError(std::string("put-back plan has no ") + phase + " move");
      };
      if (!back.ok() || !Move(back_segment("approach"), nullptr, &report).ok() ||
          !Move(back_segment("descend"), nullptr, &report).ok())
        return false;
      backend_.gripper->Move(target.opening, kOpenSpeed);
      if (!Move(back_segment("lift"), nullptr, &report).ok()) return false;
      given_up.push_back(xy);
      // The piece that came up with it hung from it over the bin and may have fallen in: one
      // more of its colour in the bin is that piece, part of the kit (demo3 1408).
      ++dropped_near_bin[b.colour];
      verify_bin(false);  // the arm is over the table now: count before choosing again
      const bool tried_before = std::any_of(retried.begin(), retried.end(),
                                            [&](const auto& p) { return (p - xy).norm() < 0.01; });
      if (!tried_before) put_back.push_back(xy);
      pick.outcome = "put_back";
      pick.phases_s["release"] = now() - ts;
      report.warnings.push_back("the " + b.colour + " object at " + where +
                                " came up with a touching piece (a connected shape or stuck " +
                                "bricks): put back, not kitted");
      pick.cycle_s = now() - pick_start;
      record(pick);
      return true;
    }
    // Lower straight down into the slot before letting go: a brick dropped from a few mm
    // lands flat where it was put instead of bouncing into its neighbours. Back up after.
    // A brick taken off its centre (at one half of what may be a pair) may have swung down in
    // the pads: its far end then hangs the offset and half its length below the TCP, not the
    // 12 mm of a brick held flat. It is lowered only so far as leaves that end as high over the
    // floor (regression 23048: a 2x6 taken at one half hung upright, met the floor and was
    // thrown out of the bin).
    constexpr double kHeldFlatBelowTcp = 0.012, kOffCentre = 0.002;  // m
    const double offset = (target.at - xy).norm();
    const double hang =
        offset > kOffCentre ? std::max(0.0, offset + 0.5 * b.length - kHeldFlatBelowTcp) : 0.0;
    const double low_z = cell_.bin_floor_z + kReleaseAboveFloor + hang;
    JointTrajectory lower;
    const double release_z = motion.bin_release_z;
    const bool low_release =
        !dropped && low_z < release_z &&
        PlanVerticalMove(chain_, backend_.arm->state().q, low_z - release_z, motion.motion, &lower);
    if (low_release) {
      // The fingers losing the brick down here (it met the floor or a brick in the bin and
      // turned in the pads) let it go a few centimetres over its slot: it is in the bin, and
      // the arm stops lowering.
      bool let_go = false;
      const ExecutionResult lr = Move(
          lower,
          [&](const ArmState&) {
            let_go = !backend_.gripper->state().is_grasped;
            return !let_go;
          },
          &report);
      if (lr.status == ExecutionResult::Status::kRejected) return false;
    }
    // Open just enough to let go: the next brick of the same size needs no other opening.
    backend_.gripper->Move(target.opening, kOpenSpeed);
    holding.reset();
    pushes_.Taken(xy, b.size, b.colour);  // off the table, into the bin or on the way
    if (dropped) {
      pick.outcome = "dropped";
      // A brick that touched it may have come up with it and fallen too (regression 19068: a
      // blue 1x4 lifted with the 2x4 beside it, both fell into the bin; the 2x4, hidden by the
      // arm at the first count and seen at the next, was not counted, and the kit got a third
      // blue).
      dropped_near_bin[b.colour] += 1 + static_cast<int>(target.touching.size());
      ++slots_used;
      verify_bin(false);  // the arm is over the table now: count before choosing again
      // Not seen in the bin: the arm, still near it, may hide it (regression 24177 with a drop:
      // the red 2x2 lay in the bin under the arm, the approach to the next red hid it again,
      // and a second red was placed beside it). Count again from home, where the bin is in
      // full view, before choosing what to pick.
      if (dropped_near_bin.count(b.colour) && go_home()) verify_bin(false);
      pick.phases_s["release"] = now() - ts;
      pick.cycle_s = now() - pick_start;
      record(pick);
      return true;
    }
    // Accounted for as soon as it is let go: a lost link on the way up must not lose it.
    released_.push_back(LetGo(target, lands_at));
    ++slots_used;
    ++pending[b.colour];
    ++released[b.colour];
    pick.outcome = "placed";
    if (low_release) {  // from wherever the lowering ended (it stops on a drop)
      const JointVector q = backend_.arm->state().q;
      JointTrajectory raise;
      // Up to where the empty fingers clear the walls (the transfer may have ended lower).
      const double up = std::max(release_z, cell_.bin_top_z + 0.025) -
                        ForwardKinematics(chain_, q).translation().z();
      if (up > 0.001 && (!PlanVerticalMove(chain_, q, up, motion.motion, &raise) ||
                         !Move(raise, nullptr, &report).ok())) {
        record(pick);
        return false;
      }
    }
    pick.phases_s["release"] = now() - ts;
    over_bin_q_ = backend_.arm->state().q;
    idle_since = now();
    pick.cycle_s = now() - pick_start;
    record(pick);
    return true;
  };

  for (;;) {
    PickRecord pick;
    double pick_start = 0;
    const size_t picks_before = report.picks.size();
    try {
      if (resume) {
        // The link came back where the arm was stopped. Nothing moves before the camera has
        // shown no one in the cell; then straight up to the hover plane, clear of everything.
        resume = false;
        Perceive(options, "resume");
        bool stopped = false;
        if (!ClearOfPeople(last_frame_, options, &report, &stopped)) {
          report.stop_reason = "an unknown object (a person?) stayed in the work area";
          break;
        }
        if (!RiseTo(motion.hover_z, options.cobot, &report)) {
          report.errors.push_back("after the lost link, the arm could not rise straight up");
          break;
        }
        const bool held = backend_.gripper->state().is_grasped;
        if (held && !holding) {
          // A brick set aside or being put back: not for the kit, and nowhere planned for it.
          throw BackendError(
              "after the lost link the fingers hold a piece that is not for the kit: a person "
              "must take it");
        }
        if (holding) {
          const Holding h = *holding;
          pick = h.pick;
          pick_start = h.pick_start;
          if (!held) {  // lost while the arm stopped
            holding.reset();
            backend_.gripper->Move(h.target.opening, kOpenSpeed);
            pick.outcome = "dropped";
            ++dropped_near_bin[pick.colour];
            pick.cycle_s = now() - pick_start;
            record(pick);
            continue;
          }
          // On to the bin, from the hover plane, at the usual release height.
          motion.bin_release_z = KitPickMotion(cell_, options.cobot).bin_release_z;
          const JointVector q = backend_.arm->state().q;
          const Eigen::Vector3d over_bin(motion.bin_B.x(), motion.bin_B.y(), motion.bin_release_z);
          const IkResult to_bin = SolveTopDownIk(chain_, over_bin, motion.bin_yaw, q, motion.ik);
          if (to_bin.status != IkStatus::kSolved) {
            report.errors.push_back("after the lost link, no way to the bin with the " +
                                    pick.colour + " brick");
            break;
          }
          if (!deliver(h.target, PlanJointMove(chain_, q, to_bin.q, motion.motion), pick,
                       pick_start))
            break;
          continue;
        }
      }
      if (remaining().empty()) {
        // All released: home, where the bin is in full view, and count it.
        if (home_needed) {
          go_home();
          home_needed = false;
        }
        // Let go over the bin, and seen to fall into it: a fallen brick the count found mid-run
        // can lie where the camera at home hardly sees it (regression 22008 with a drop: a 1x2
        // beside a 2x2 showed as a 6 px speck, and a third red was added for the "missing" one).
        int let_go = 0;
        for (const auto& [c, n] : released) let_go += n;
        verify_bin(true);
        if (remaining().empty()) break;
        int seen_in_bin = 0;
        for (const auto& [c, n] : in_bin) seen_in_bin += n;
        if (seen_in_bin < let_go) {
          // Either a brick bounced out or the bin's count is wrong; adding more could over-fill
          // the kit, so stop and say so.
          report.stop_reason = "the bin shows " + std::to_string(seen_in_bin) + " bricks after " +
                               std::to_string(let_go) + " were released";
          break;
        }
        continue;
      }
      pick_start = now();
      auto phase_start = Clock::now();
      const DetectionResult seen = Perceive(options, "perceive");
      pick.phases_s["perceive"] = Since(phase_start);
      pushes_.Judge(seen);

      // A person in the cell: a protective stop until the way is clear.
      bool stopped = false;
      if (!ClearOfPeople(last_frame_, options, &report, &stopped)) {
        report.stop_reason = "an unknown object (a person?) stayed in the work area";
        break;
      }
      if (stopped) continue;

      // Candidates and the target (src/control/target_choice.cpp, shared with brickkit replay).
      const ChoiceInputs choice_inputs{
          remaining(), given_up, ForwardKinematics(chain_, backend_.arm->state().q).translation(),
          pushes_.Probed()};
      const TargetChoice choice = ChooseTarget(seen, last_frame_, cell_, choice_inputs);
      if (options.observer != nullptr) options.observer->OnChoice(choice_inputs, choice);
      if (choice.candidates.empty()) {
        if (home_needed) {
          // The arm, up by the bin, can hide much of the table: look again from out of view.
          if (!go_home()) break;
          home_needed = false;
          continue;
        }
        if (!counted_at_home) {
          // From out of view the bin is seen whole: its count decides what is still needed (a
          // release the arm hid, or a brick that was not the one chosen, is settled here before
          // waiting for bricks that may not be needed at all).
          verify_bin(true);
          continue;
        }
        // A brick put back because its neighbour came up with it may be free now that the
        // neighbour has been taken alone: try each such place once more before waiting.
        if (!put_back.empty()) {
          for (const Eigen::Vector2d& p : put_back) {
            std::erase_if(given_up,
                          [&](const Eigen::Vector2d& g) { return (g - p).norm() < 1e-9; });
            retried.push_back(p);
          }
          put_back.clear();
          continue;
        }
        if (SetAside(seen, choice_inputs.need, options.cobot, &report)) {
          home_needed = true;
          counted_at_home = false;
          idle_since = now();
          continue;
        }
        if (PushApart(seen, choice_inputs.need, options.cobot, &report)) {
          home_needed = true;
          counted_at_home = false;
          idle_since = now();
          continue;
        }
        if (now() - idle_since >= cell_.wait_s) {
          report.stop_reason = "not enough bricks on the table: waited " +
                               std::to_string(cell_.wait_s) + " s for more";
          break;
        }
        wait_(0.5);  // a person may add bricks
        continue;
      }
      const Target* target = choice.target();
      // The arm (over the bin, or up after a push) may stand between the camera and what lies
      // around the target: a touching brick there would not be seen, and could come up with it.
      // Look again from out of view first.
      if (home_needed) {
        const auto highest =
            HighestWithin(last_frame_, target->brick.centre_B.head<2>(), kLookAround);
        if (highest && *highest > kArmAbove) {
          if (!go_home()) break;
          home_needed = false;
          continue;
        }
      }
      // Two bricks touching can look like one: two 1x4 side by side like a 2x4, a 2x4 and a 2x2
      // end to end like a 2x6. Push one half first; one brick moves whole (and is then known
      // to be one), a pair comes apart.
      double push_yaw = 0;
      bool known_pair = false;
      const auto along = pushes_.PairProbe(target->brick, cell_.stock, &push_yaw, &known_pair);
      if (known_pair) {
        const Eigen::Vector2d xy = target->brick.centre_B.head<2>();
        report.warnings.push_back("the " + target->brick.colour + " " + target->brick.size +
                                  " was pushed twice and not seen to hold together (it came "
                                  "apart, or was not seen whole after): two bricks, not "
                                  "picked as one");
        given_up.push_back(xy);
        continue;
      }
      if (along) {
        Brick pushed = target->brick;
        pushed.yaw = push_yaw;
        if (PushBlob(pushed, *along, options.cobot,
                     *along ? "may be two bricks side by side" : "may be two bricks end to end",
                     &report)) {
          home_needed = true;
          counted_at_home = false;
          continue;
        }
        // No free, reachable way to push it: taken as one brick, and said so.
        report.warnings.push_back(
            "the " + target->brick.colour + " " + target->brick.size +
            " may be two bricks and could not be pushed to tell: taken as one");
      }
      const Brick& b = target->brick;
      const Eigen::Vector2d xy = b.centre_B.head<2>();
      if ((xy - last_target).norm() < 0.01) {
        ++attempts_here;
      } else {
        attempts_here = 1;
        last_target = xy;
      }
      pick.colour = b.colour;
      pick.size = b.size;
      pick.attempts = attempts_here;

      // Plan: TCP 1 mm above the top face, fingers across the brick.
      phase_start = Clock::now();
      const Eigen::Vector2d slot = BinSlot(cell_, slots_used);
      const Eigen::Vector3d grasp(target->at.x(), target->at.y(), b.centre_B.z() + 0.001);
      pick.target_B = {grasp.x(), grasp.y(), grasp.z()};
      // From low over the bin (after a release) the approach must rise clear of the walls.
      // lands_at: where the brick's centre comes down (its slot, or beside it if it could not
      // be centred).
      PickPlan plan =
          PlanKitPickOverSlot(chain_, cell_, backend_.arm->state().q, {grasp, target->yaw},
                              b.centre_B, slot, &motion, &lands_at);
      if (plan.ok() &&
          !ClearsBinWalls(chain_, cell_, plan.segments.front().trajectory, kPadReach)) {
        if (!RaiseOutOfBin(options.cobot, &report)) break;
        plan = PlanKitPickOverSlot(chain_, cell_, backend_.arm->state().q, {grasp, target->yaw},
                                   b.centre_B, slot, &motion, &lands_at);
      }
      const JointVector q_plan = backend_.arm->state().q;
      if (options.observer != nullptr)
        options.observer->OnPlan(q_plan, {grasp, target->yaw}, slots_used, motion, plan);
      pick.phases_s["plan"] = Since(phase_start);
      if (!plan.ok()) {
        report.errors.push_back("cannot plan a pick of the " + b.colour + " brick at (" +
                                std::to_string(xy.x()) + ", " + std::to_string(xy.y()) +
                                "): " + plan.failure);
        given_up.push_back(xy);
        pick.outcome = "unreachable";
        pick.cycle_s = now() - pick_start;
        record(pick);
        continue;
      }
      auto segment = [&](const char* phase) -> const JointTrajectory& {
        for (const TrajectorySegment& s : plan.segments)
          if (s.phase == phase) return s.trajectory;
        throw BackendError(std::string("pick plan has no ") + phase + " move");
      };
      home_needed = true;
      counted_at_home = false;

      // Approach, open to the brick's width plus room for the fingers, descend, grasp.
      double ts = now();
      if (!Move(segment("approach"), nullptr, &report).ok()) break;
      verify_bin(false);  // the arm is away from the bin now
      if (!remaining().count(b.colour)) {
        // That count found the bin already holds this colour's share: a brick dropped on the
        // way fell in. One more would over-fill the kit (regression 19068 put a red 1x2 in
        // after a fallen 2x3 was counted here), so this one stays on the table.
        pick.outcome = "not_needed";
        pick.phases_s["approach"] = now() - ts;
        pick.cycle_s = now() - pick_start;
        record(pick);
        continue;
      }
      if (std::abs(backend_.gripper->state().width - target->opening) > 0.002)
        backend_.gripper->Move(target->opening, kOpenSpeed);
      pick.phases_s["approach"] = now() - ts;
      ts = now();
      if (!Move(segment("descend"), nullptr, &report).ok()) break;
      const bool grasped =
          backend_.gripper->Grasp(target->width, cell_.grasp_speed, cell_.grasp_force,
                                  cell_.epsilon_inner, cell_.epsilon_outer);
      const double width = backend_.gripper->state().width;
      const bool width_ok =
          std::abs(width - target->width) <= std::max(cell_.epsilon_inner, cell_.epsilon_outer);
      if (options.observer != nullptr) options.observer->OnGrasp(grasped, width, width_ok);
      pick.phases_s["grasp"] = now() - ts;
      ts = now();
      if (!grasped || !width_ok) {
        // A miss: open, go back up and look again.
        backend_.gripper->Move(0.08, kOpenSpeed);
        Move(segment("lift"), nullptr, &report);
        pick.phases_s["lift"] = now() - ts;
        pick.outcome = "missed";
        if (attempts_here >= cell_.max_attempts) {
          given_up.push_back(xy);
          pick.outcome = "gave_up";
          report.errors.push_back("gave up on the " + b.colour + " brick at (" +
                                  std::to_string(xy.x()) + ", " + std::to_string(xy.y()) +
                                  ") after " + std::to_string(attempts_here) + " attempts");
        }
        pick.cycle_s = now() - pick_start;
        record(pick);
        continue;
      }
      holding = Holding{*target, pick, pick_start};
      if (!Move(segment("lift"), nullptr, &report).ok()) break;
      pick.phases_s["lift"] = now() - ts;
      if (!backend_.gripper->state().is_grasped) {
        holding.reset();
        backend_.gripper->Move(0.08, kOpenSpeed);
        pick.outcome = "slipped";
        pick.cycle_s = now() - pick_start;
        record(pick);
        continue;
      }
      if (!deliver(*target, segment("transfer"), pick, pick_start)) break;
    } catch (const ConnectionLost& e) {
      if (!Reconnect(e.what(), &report)) throw;
      home_needed = true;
      counted_at_home = false;
      resume = true;
      if (holding) {
        holding->pick = pick;  // the phases so far
      } else if (!pick.colour.empty() && report.picks.size() == picks_before) {
        pick.outcome = "interrupted";
        record(pick);
      }
    }
  }

  if (home_needed) go_home();  // stopped early: still go home
  if (!counted_at_home) verify_bin(true);
  backend_.gripper->Move(0.08, kOpenSpeed);

  report.delivered = in_bin;
  report.shortfall = remaining();
  report.fulfilled = report.shortfall.empty();
  for (const auto& [c, n] : in_bin)
    if (n > (order.count(c) ? order.at(c) : 0)) report.fulfilled = false;
  // More let go than the bin shows: one may lie there unseen (under another, against a wall),
  // and then the bin holds more than ordered. The kit is not verified (regression 12171).
  // What was let go is reported delivered then: the bin is not shown to hold fewer.
  for (const auto& [c, n] : released) {
    const int shown = in_bin.count(c) ? in_bin.at(c) : 0;
    if (n <= shown) continue;
    report.delivered[c] = n;
    report.errors.push_back("the kit is not verified: " + std::to_string(n) + " " + c +
                            " let go into the bin, it shows " + std::to_string(shown));
    const int asked = order.count(c) ? order.at(c) : 0;
    if (n > asked)  // then the bin may hold more than ordered: said as an over-fill
      report.errors.push_back("the bin holds " + std::to_string(n) + " " + c + " (ordered " +
                              std::to_string(asked) + "), by what was let go into it");
    if (!report.fulfilled) continue;
    report.fulfilled = false;
    report.stop_reason = report.errors.back();
  }
  if (report.fulfilled && report.stop_reason.empty()) report.stop_reason = "order fulfilled";
  if (!report.fulfilled && report.stop_reason.empty()) report.stop_reason = "stopped";
  report.sim_time_s = now() - t0;
  report.wall_time_s = Since(wall0);
  double cycles = 0;
  int n = 0;
  for (const PickRecord& p : report.picks)
    if (p.outcome == "placed") cycles += p.cycle_s, ++n;
  report.mean_cycle_s = n ? cycles / n : 0;
  return report;
}

}  // namespace brickkit
