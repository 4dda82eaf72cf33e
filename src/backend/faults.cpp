#include "brickkit/faults.hpp"

#include <cmath>

#include "brickkit/errors.hpp"
#include "brickkit/rng.hpp"

namespace brickkit {

namespace {

struct KindName {
  FaultKind kind;
  const char* name;
};
constexpr KindName kKinds[] = {
    {FaultKind::kSlip, "slip"},         {FaultKind::kDrop, "drop"},
    {FaultKind::kBlackout, "blackout"}, {FaultKind::kFreeze, "freeze"},
    {FaultKind::kNoise, "noise"},       {FaultKind::kAdd, "add"},
    {FaultKind::kRemove, "remove"},     {FaultKind::kDisconnect, "disconnect"},
    {FaultKind::kTimeout, "timeout"},   {FaultKind::kLatency, "latency"},
    {FaultKind::kTake, "take"},
};

}  // namespace

const char* ToString(FaultKind kind) {
  for (const KindName& k : kKinds)
    if (k.kind == kind) return k.name;
  return "?";
}

FaultSpec ParseFault(const std::string& text) {
  const size_t colon = text.find(':');
  const std::string name = text.substr(0, colon);
  FaultSpec f;
  bool known = false;
  std::string list;
  for (const KindName& k : kKinds) {
    list += (list.empty() ? "" : ", ") + std::string(k.name);
    if (name == k.name) {
      f.kind = k.kind;
      known = true;
    }
  }
  ThrowUnless(known, "--faults: unknown fault '" + text + "' (known: " + list + ")");
  // Early in the transfer, near the table: a brick let go later flies on with the arm.
  if (f.kind == FaultKind::kDrop) f.seconds = 0.1;
  if (colon == std::string::npos) return f;
  const std::string arg = text.substr(colon + 1);
  try {
    size_t used = 0;
    const double v = std::stod(arg, &used);
    ThrowUnless(used == arg.size() && v > 0, "");
    if (f.kind == FaultKind::kLatency || f.kind == FaultKind::kAdd || f.kind == FaultKind::kDrop) {
      f.seconds = v;
    } else {
      ThrowUnless(v == std::floor(v), "");
      f.trigger = static_cast<int>(v);
      f.trigger_given = true;
    }
  } catch (...) {
    throw InputError("--faults: bad argument in '" + text +
                     "' (a positive number: the trigger count, or seconds for latency, add, drop)");
  }
  return f;
}

std::vector<FaultSpec> ParseFaultList(const std::string& text) {
  std::vector<FaultSpec> out;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma - start);
    ThrowUnless(!item.empty(), "--faults: empty entry in '" + text + "'");
    out.push_back(ParseFault(item));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
class FaultInjector::FaultyArm : public Arm {
 public:
  explicit FaultyArm(FaultInjector& f) : f_(f) {}
  ArmState state() override {
    CheckLink();
    return f_.cell_.arm().state();
  }
  void Stop() override { f_.cell_.arm().Stop(); }
  // The link comes back after a new session is opened (kReconnectSeconds of sim time); the arm
  // stayed where it was brought to rest.
  bool Reconnect() override {
    if (!f_.link_lost_) return true;
    f_.cell_.Wait(kReconnectSeconds);
    f_.link_lost_ = false;
    return f_.cell_.arm().Reconnect();
  }

  ExecutionResult Execute(const JointTrajectory& trajectory,
                          const ExecutionMonitor& monitor) override {
    CheckLink();
    ++f_.moves_;
    const FaultKind kind = f_.fault_.kind;
    const bool lose_link = (kind == FaultKind::kDisconnect || kind == FaultKind::kTimeout) &&
                           f_.moves_ == f_.fault_.trigger && !f_.record_.injected;
    int samples = 0;
    // A drop happens `seconds` into the transfer (the second move after the grasp), or at
    // 80% of a shorter one.
    const bool drop_here = f_.drop_armed_ && f_.moves_ == f_.drop_move_;
    const double drop_at =
        f_.cell_.world().time() + std::min(f_.fault_.seconds, 0.8 * trajectory.duration());
    auto wrapped = [&](const ArmState& s) {
      ++samples;
      if (drop_here && f_.drop_armed_ && s.time_s >= drop_at) {
        f_.drop_armed_ = false;
        f_.cell_.SetPadFriction(0.0);
        f_.Inject("brick released from the fingers during a move");
      }
      if (lose_link && samples == 50) {
        f_.Inject(kind == FaultKind::kDisconnect ? "connection lost" : "no reply from the arm");
        return false;
      }
      return monitor ? monitor(s) : true;
    };
    ExecutionResult r = f_.cell_.arm().Execute(trajectory, wrapped);
    if (lose_link && f_.record_.injected) {
      f_.link_lost_ = true;  // the robot brought itself to rest (the monitor stopped it)
      throw ConnectionLost(kind == FaultKind::kDisconnect
                               ? "arm: connection lost during the move (injected fault)"
                               : "arm: the robot did not answer within 0.1 s (injected fault)");
    }
    return r;
  }

 private:
  void CheckLink() const {
    if (f_.link_lost_) throw ConnectionLost("arm: no connection (injected fault; reconnect first)");
  }

  FaultInjector& f_;
};

class FaultInjector::FaultyGripper : public Gripper {
 public:
  explicit FaultyGripper(FaultInjector& f) : f_(f) {}
  GripperState state() override { return f_.cell_.gripper().state(); }
  void Stop() override { f_.cell_.gripper().Stop(); }

  bool Move(double width, double speed) override {
    f_.cell_.SetPadFriction(f_.normal_friction_);  // a new grasp starts with clean pads
    f_.drop_armed_ = false;
    return f_.cell_.gripper().Move(width, speed);
  }

  bool Grasp(double width, double speed, double force, double epsilon_inner,
             double epsilon_outer) override {
    const bool ok = f_.cell_.gripper().Grasp(width, speed, force, epsilon_inner, epsilon_outer);
    if (!ok || f_.record_.injected) return ok;
    if (++f_.grasps_ != f_.fault_.trigger) return ok;
    if (f_.fault_.kind == FaultKind::kSlip) {
      // No friction left on the pads: the brick slides out as soon as the arm lifts.
      f_.cell_.SetPadFriction(0.0);
      f_.Inject("pads lost their grip after a successful grasp");
    } else if (f_.fault_.kind == FaultKind::kDrop) {
      // Released during the transfer: the move after the lift.
      f_.drop_armed_ = true;
      f_.drop_move_ = f_.moves_ + 2;
    }
    return ok;
  }

 private:
  FaultInjector& f_;
};

class FaultInjector::FaultyCamera : public Camera {
 public:
  explicit FaultyCamera(FaultInjector& f) : f_(f) {}
  const CameraModel& model() const override { return f_.cell_.camera().model(); }

  Frame Capture() override {
    const int n = ++f_.captures_;
    Frame frame = f_.cell_.camera().Capture();
    const FaultSpec& fault = f_.fault_;
    const bool burst = n >= fault.trigger && n < fault.trigger + fault.count;
    switch (fault.kind) {
      case FaultKind::kBlackout:
        if (burst) {
          frame.bgr.setTo(cv::Scalar::all(0));
          if (!frame.depth.empty()) frame.depth.setTo(0);
          if (n == fault.trigger) f_.Inject("black frames from the camera");
        }
        break;
      case FaultKind::kFreeze:
        if (burst && !last_.bgr.empty()) {
          frame = last_;
          // Recorded on the first frame actually repeated: with trigger 1 there is no last
          // frame yet, and the burst starts at the second capture.
          if (!f_.record_.injected) f_.Inject("the camera repeats its last frame");
          return frame;  // the frozen frame does not become the new "last"
        }
        break;
      case FaultKind::kNoise:
        if (burst) {
          AddImageNoise(frame.bgr, 45.0, 77u + static_cast<uint64_t>(n));
          if (n == fault.trigger) f_.Inject("a burst of heavy image noise");
        }
        break;
      case FaultKind::kLatency:
        // The image shows the world as it was; it reaches the controller `seconds` later.
        f_.cell_.Wait(fault.seconds);
        if (n == fault.trigger) f_.Inject("images arrive late");
        break;
      case FaultKind::kRemove:
        if (n == fault.trigger + 1 && !f_.record_.injected) RemoveABrick();
        break;
      case FaultKind::kTake:
        if (n >= fault.trigger && !f_.record_.injected) TakeFromTheBin();
        break;
      case FaultKind::kAdd:
        if (!f_.record_.injected && f_.cell_.world().time() >= fault.seconds)
          f_.Inject("a person dropped a brick onto the table");
        break;
      default:
        break;
    }
    last_ = frame;
    return frame;
  }

 private:
  // A person takes away a brick, after the controller has seen it: the visible one nearest the
  // table's middle.
  void RemoveABrick() {
    SimWorld& w = f_.cell_.world();
    int best = -1;
    double best_d = 1e9;
    for (const BrickTruth& t : f_.cell_.truth().Bricks()) {
      if (t.in_bin) continue;
      const double d = std::abs(t.centre.y()) + (t.visible ? 0.0 : 10.0);
      if (d < best_d) best = t.id, best_d = d;
    }
    if (best < 0) return;
    for (const BrickTruth& t : f_.cell_.truth().Bricks())
      if (t.id == best) {
        f_.record_.xy = t.centre.head<2>();
        f_.record_.colour = t.colour;
      }
    w.MoveBrick(best, {-1.2, 1.0 + 0.05 * best, 0.0049}, 0);
    f_.Inject("brick " + std::to_string(best) + " taken off the table");
  }

  // A person takes a kitted brick back out of the bin, after this frame showed it there: the
  // first brick found in the bin, if any yet.
  void TakeFromTheBin() {
    for (const BrickTruth& t : f_.cell_.truth().Bricks()) {
      if (!t.in_bin) continue;
      f_.record_.xy = t.centre.head<2>();
      f_.record_.colour = t.colour;
      f_.cell_.world().MoveBrick(t.id, {-1.2, 1.0 + 0.05 * t.id, 0.0049}, 0);
      f_.Inject("a kitted " + t.colour + " brick taken out of the bin");
      return;
    }
  }

  FaultInjector& f_;
  Frame last_;
};

// ---------------------------------------------------------------------------------------------
FaultInjector::FaultInjector(SimCell& cell, FaultSpec fault)
    : cell_(cell),
      fault_(fault),
      arm_(std::make_unique<FaultyArm>(*this)),
      gripper_(std::make_unique<FaultyGripper>(*this)),
      camera_(std::make_unique<FaultyCamera>(*this)),
      normal_friction_(cell.pad_friction()) {
  if (fault_.kind == FaultKind::kAdd) {
    // The drop was scheduled in the scene (PrepareScene); it is injected when it happens.
    record_.detail = "a person adds a brick at t = " + std::to_string(fault_.seconds) + " s";
    const auto& events = cell_.world().world().scene.events;
    if (!events.empty() && events.back().time_s == fault_.seconds) {
      record_.xy = events.back().xy;
      record_.colour = events.back().colour;
    }
  }
}

FaultInjector::~FaultInjector() = default;

Arm& FaultInjector::arm() { return *arm_; }
Gripper& FaultInjector::gripper() { return *gripper_; }
Camera& FaultInjector::camera() { return *camera_; }

void FaultInjector::Inject(const std::string& detail) {
  record_.injected = true;
  record_.time_s = cell_.world().time();
  record_.detail = detail;
}

void FaultInjector::PrepareScene(const FaultSpec& fault, const std::vector<std::string>& colours,
                                 uint64_t seed, SceneSpec* scene) {
  if (fault.kind != FaultKind::kAdd || colours.empty()) return;
  Rng rng(seed ^ 0xadd0add0ULL);
  BrickEvent e;
  e.time_s = fault.seconds;
  e.colour = colours[rng.UniformInt(0, static_cast<int>(colours.size()) - 1)];
  e.size = "2x4";
  e.xy = {rng.Uniform(scene->region_x[0], scene->region_x[1]),
          rng.Uniform(scene->region_y[0], scene->region_y[1])};
  e.yaw_deg = rng.Uniform(0, 180);
  scene->events.push_back(e);
}

}  // namespace brickkit
