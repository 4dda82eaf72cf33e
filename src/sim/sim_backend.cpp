#include "brickkit/sim_backend.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "brickkit/errors.hpp"
#include "brickkit/limit_checker.hpp"
#include "brickkit/rng.hpp"

namespace brickkit {

namespace {

constexpr double kMaxGripperForce = 20.0;  // N, the model's gripper force range
constexpr double kMaxGripperSpeed = 0.2;   // m/s, the Franka Hand's limit (panda.md)

}  // namespace

// ---------------------------------------------------------------------------------------------
class SimArm : public Arm {
 public:
  explicit SimArm(SimCell& cell) : cell_(cell), checker_(cell.chain().limits()) {}

  ArmState state() override { return {cell_.MeasuredQ(), cell_.MeasuredDq(), cell_.world_.time()}; }

  ExecutionResult Execute(const JointTrajectory& trajectory,
                          const ExecutionMonitor& monitor) override {
    ExecutionResult result;
    const std::vector<JointVector>& p = trajectory.positions;
    if (p.empty()) return result;
    if (std::abs(trajectory.dt - kControlPeriod) > 1e-12) {
      result.status = ExecutionResult::Status::kRejected;
      result.message = "trajectory is not sampled at 1 kHz";
      return result;
    }
    // Like the real robot, a stream must start where the arm is commanded to be (or is).
    const double start_error = std::min((p.front() - cell_.MeasuredQ()).cwiseAbs().maxCoeff(),
                                        (p.front() - cell_.hold_q_).cwiseAbs().maxCoeff());
    if (start_error > 0.01) {
      result.status = ExecutionResult::Status::kRejected;
      result.message =
          "trajectory starts " + std::to_string(start_error) + " rad away from the arm's joints";
      return result;
    }
    if (const auto violation = checker_.Check(p)) {
      result.status = ExecutionResult::Status::kRejected;
      result.message = "limit check: " + violation->Describe();
      return result;
    }

    const double h = cell_.world_.model()->opt.timestep;
    const double dt = trajectory.dt;
    const auto last = static_cast<double>(p.size() - 1);
    // Trajectory time advances at rate 1, or falls to 0 over kStopTime after a stop request
    // (a controlled deceleration along the path, like the robot's protective stop).
    constexpr double kStopTime = 0.25;
    // A move is over when the joints are this slow (rad/s, norm): the TCP then creeps at
    // under a centimetre per second, within half a millimetre of the last command.
    constexpr double kSettledSpeed = 0.01;
    double tau = 0, rate = 1;
    bool stopping = false;
    auto sample = [&](double t, JointVector* q, JointVector* dq, JointVector* ddq) {
      const double x = std::clamp(t / dt, 0.0, last);
      const auto i = static_cast<size_t>(std::floor(x));
      const size_t j = std::min(i + 1, p.size() - 1);
      const double f = x - static_cast<double>(i);
      *q = (1 - f) * p[i] + f * p[j];
      const size_t a = i == 0 ? 0 : i - 1, b = std::min(i + 1, p.size() - 1);
      *dq = rate * (p[b] - p[a]) / (dt * static_cast<double>(std::max<size_t>(b - a, 1)));
      *ddq = rate * rate * (p[b] - 2 * p[i] + p[a]) / (dt * dt);
      if (b == i || a == i) ddq->setZero();
    };
    JointVector q, dq, ddq;
    while (tau < last * dt) {
      tau += rate * h;
      if (stopping) rate = std::max(0.0, rate - h / kStopTime);
      sample(tau, &q, &dq, &ddq);
      cell_.StepTowards(q, dq, ddq);
      result.samples_commanded =
          std::min(p.size(), static_cast<size_t>(std::floor(tau / dt + 1e-9)) + 1);
      result.max_joint_error =
          std::max(result.max_joint_error, (q - cell_.MeasuredQ()).cwiseAbs().maxCoeff());
      const Eigen::Vector3d tcp_cmd = ForwardKinematics(cell_.chain(), q).translation();
      result.max_tcp_error = std::max(result.max_tcp_error, (tcp_cmd - cell_.TcpPosition()).norm());
      if (!stopping && monitor && !monitor(state())) stopping = true;
      if (stopping && rate <= 0) break;
    }
    // Come to rest at the last command.
    for (int k = 0; k < static_cast<int>(0.3 / h) && cell_.MeasuredDq().norm() > kSettledSpeed; ++k)
      cell_.StepTowards(q, JointVector::Zero(), JointVector::Zero());
    result.status =
        stopping ? ExecutionResult::Status::kStopped : ExecutionResult::Status::kCompleted;
    if (stopping) result.message = "stopped by the monitor";
    return result;
  }

  void Stop() override { cell_.Wait(0.0); }
  bool Reconnect() override { return true; }  // the simulated link never drops by itself

 private:
  SimCell& cell_;
  LimitChecker checker_;
};

// ---------------------------------------------------------------------------------------------
class SimGripper : public Gripper {
 public:
  explicit SimGripper(SimCell& cell) : cell_(cell) {}

  bool Move(double width, double speed) override {
    Validate(width, speed, kMaxGripperForce);
    grasp_.reset();
    SetForce(kMaxGripperForce);
    Ramp(width, speed);
    return std::abs(cell_.GripperWidth() - width) < 0.002;
  }

  bool Grasp(double width, double speed, double force, double epsilon_inner,
             double epsilon_outer) override {
    Validate(width, speed, force);
    if (epsilon_inner < 0 || epsilon_outer < 0)
      throw BackendError("gripper: epsilons must be >= 0");
    SetForce(force);
    // Close past the expected width; the force limit decides where the fingers stop.
    Ramp(std::max(0.0, width - epsilon_inner - 0.01), speed);
    grasp_ = Window{width - epsilon_inner, width + epsilon_outer};
    const double w = cell_.GripperWidth();
    return w >= grasp_->lo && w <= grasp_->hi;
  }

  GripperState state() override {
    GripperState s;
    s.width = cell_.GripperWidth();
    s.is_grasped = grasp_ && s.width >= grasp_->lo && s.width <= grasp_->hi;
    s.time_s = cell_.world_.time();
    return s;
  }

  bool Reconnect() override { return true; }

  void Stop() override {
    grasp_.reset();
    SetForce(kMaxGripperForce);
    cell_.world_.SetGripperTarget(cell_.GripperWidth());
  }

 private:
  struct Window {
    double lo, hi;
  };

  static void Validate(double width, double speed, double force) {
    if (!(width >= 0 && width <= 0.08)) throw BackendError("gripper: width outside [0, 0.08] m");
    if (!(speed > 0 && speed <= kMaxGripperSpeed))
      throw BackendError("gripper: speed outside (0, 0.2] m/s");
    if (!(force > 0 && force <= kMaxGripperForce))
      throw BackendError("gripper: force outside (0, 20] N");
  }

  void SetForce(double force) {
    mjModel* m = cell_.world_.mutable_model();
    const int a = mj_name2id(m, mjOBJ_ACTUATOR, "gripper");
    m->actuator_forcerange[2 * a] = -force;
    m->actuator_forcerange[2 * a + 1] = force;
  }

  // Moves the width target at `speed`, then waits until the fingers stop (at most 0.5 s more).
  // Fingers that stall on an object short of the target end the ramp early, as the hand's own
  // grasp does: it returns once the fingers are stopped by the object.
  void Ramp(double target, double speed) {
    const double h = cell_.world_.model()->opt.timestep;
    const int stall_steps = static_cast<int>(0.02 / h);
    // Finger speed below which the fingers count as stopped (m/s): pads pressed on a brick
    // still tremble at a few mm/s.
    constexpr double kStopped = 0.01;
    double w = cell_.GripperWidth();
    int stalled = 0;
    while (std::abs(w - target) > 1e-9 && stalled < stall_steps) {
      w += std::clamp(target - w, -speed * h, speed * h);
      cell_.world_.SetGripperTarget(w);
      cell_.Wait(h);
      const bool blocked =
          std::abs(cell_.GripperWidth() - w) > 0.003 && std::abs(cell_.GripperSpeed()) < kStopped;
      stalled = blocked ? stalled + 1 : 0;
    }
    int still = 0;
    for (int k = 0; k < static_cast<int>(0.5 / h) && still < static_cast<int>(0.03 / h); ++k) {
      cell_.Wait(h);
      still = std::abs(cell_.GripperSpeed()) < kStopped ? still + 1 : 0;
    }
  }

  SimCell& cell_;
  std::optional<Window> grasp_;
};

// ---------------------------------------------------------------------------------------------
class SimCamera : public Camera {
 public:
  explicit SimCamera(SimCell& cell) : cell_(cell), model_(cell.world_.camera()) {}

  Frame Capture() override {
    // A camera delivers each frame once: asked again at the same instant, the next frame comes
    // a frame period later (30 Hz), as a real camera's would.
    constexpr double kFramePeriod = 1.0 / 30.0;
    if (cell_.frames_ > 0 && cell_.world_.time() <= cell_.last_capture_s_ + 1e-9)
      cell_.Wait(kFramePeriod);
    cell_.last_capture_s_ = cell_.world_.time();
    Frame f;
    cell_.renderer_->Render(cell_.world_.model(), cell_.world_.data(), cell_.world_.camera_id(),
                            &f.bgr, &f.depth);
    AddImageNoise(f.bgr, cell_.world_.world().noise_sigma,
                  cell_.world_.world().seed * 1000003u + cell_.frames_);
    ++cell_.frames_;
    f.timestamp_s = cell_.world_.time();
    f.camera = model_;
    return f;
  }
  const CameraModel& model() const override { return model_; }

 private:
  SimCell& cell_;
  CameraModel model_;
};

// ---------------------------------------------------------------------------------------------
class SimTruth : public TruthSource {
 public:
  explicit SimTruth(SimWorld& world) : world_(world) {}
  std::vector<BrickTruth> Bricks() override { return BrickTruths(world_); }
  std::map<std::string, int> BinContents() override { return brickkit::BinContents(world_); }

 private:
  SimWorld& world_;
};

// ---------------------------------------------------------------------------------------------
SimCell::SimCell(World world, Chain chain) : world_(std::move(world)), chain_(std::move(chain)) {
  const mjModel* m = world_.model();
  for (int i = 0; i < 7; ++i) {
    const std::string j = "panda_joint" + std::to_string(i + 1);
    arm_dof_[i] = m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, j.c_str())];
  }
  pad_geoms_ = {mj_name2id(m, mjOBJ_GEOM, "panda_leftfinger_pad"),
                mj_name2id(m, mjOBJ_GEOM, "panda_rightfinger_pad")};
  tcp_site_ = mj_name2id(m, mjOBJ_SITE, "tcp");
  if (pad_geoms_[0] < 0 || pad_geoms_[1] < 0 || tcp_site_ < 0)
    throw BackendError("the arm model has no finger pads or tcp site");
  hold_q_ = MeasuredQ();
  world_.Settle();
  const CameraSpec& camera = world_.world().scene.camera;
  renderer_ =
      std::make_unique<OffscreenRenderer>(m, camera.width, camera.height, camera.supersample);
  arm_ = std::make_unique<SimArm>(*this);
  gripper_ = std::make_unique<SimGripper>(*this);
  camera_ = std::make_unique<SimCamera>(*this);
  truth_ = std::make_unique<SimTruth>(world_);
}

SimCell::~SimCell() = default;

Arm& SimCell::arm() { return *arm_; }
Gripper& SimCell::gripper() { return *gripper_; }
Camera& SimCell::camera() { return *camera_; }
TruthSource& SimCell::truth() { return *truth_; }

void SimCell::StepTowards(const JointVector& q, const JointVector& dq, const JointVector& ddq) {
  const mjModel* m = world_.model();
  mjData* d = world_.data();
  // Feedforward torque M(q) ddq + bias(q, dq) on the arm's joints, from the last forward pass.
  std::vector<mjtNum> acc(m->nv, 0.0), tau(m->nv, 0.0);
  for (int i = 0; i < 7; ++i) acc[arm_dof_[i]] = ddq[i];
  mj_mulM(m, d, tau.data(), acc.data());
  for (int i = 0; i < 7; ++i)
    d->qfrc_applied[arm_dof_[i]] = tau[arm_dof_[i]] + d->qfrc_bias[arm_dof_[i]];
  // The servo is force = kp (ctrl - q) - kv dq: commanding q + (kv / kp) dq adds the velocity
  // feedforward kv dq_desired.
  std::array<double, 7> ctrl;
  for (int i = 0; i < 7; ++i) {
    const int a = mj_name2id(m, mjOBJ_ACTUATOR, ("actuator" + std::to_string(i + 1)).c_str());
    const double kp = m->actuator_gainprm[a * mjNGAIN], kv = -m->actuator_biasprm[a * mjNBIAS + 2];
    ctrl[i] = q[i] + (kv / kp) * dq[i];
  }
  world_.SetArmTarget(ctrl);
  hold_q_ = q;
  world_.Step(1);
  if (observer_) observer_();
}

void SimCell::Wait(double seconds) {
  const double h = world_.model()->opt.timestep;
  const int steps = std::max(1, static_cast<int>(std::lround(seconds / h)));
  for (int k = 0; k < steps; ++k) StepTowards(hold_q_, JointVector::Zero(), JointVector::Zero());
}

JointVector SimCell::MeasuredQ() const {
  JointVector q;
  for (int i = 0; i < 7; ++i)
    q[i] = world_.data()->qpos[world_.model()->jnt_qposadr[world_.model()->dof_jntid[arm_dof_[i]]]];
  return q;
}

JointVector SimCell::MeasuredDq() const {
  JointVector dq;
  for (int i = 0; i < 7; ++i) dq[i] = world_.data()->qvel[arm_dof_[i]];
  return dq;
}

double SimCell::GripperWidth() const {
  const mjModel* m = world_.model();
  const int t = mj_name2id(m, mjOBJ_TENDON, "finger_width");
  return world_.data()->ten_length[t];
}

double SimCell::GripperSpeed() const {
  const mjModel* m = world_.model();
  const int t = mj_name2id(m, mjOBJ_TENDON, "finger_width");
  return world_.data()->ten_velocity[t];
}

Eigen::Vector3d SimCell::TcpPosition() const {
  return Eigen::Map<const Eigen::Vector3d>(world_.data()->site_xpos + 3 * tcp_site_);
}

void SimCell::SetPadFriction(double mu) {
  for (int g : pad_geoms_) world_.mutable_model()->geom_friction[3 * g] = mu;
}

double SimCell::pad_friction() const { return world_.model()->geom_friction[3 * pad_geoms_[0]]; }

int SimCell::HeldBrick() const {
  const mjModel* m = world_.model();
  const mjData* d = world_.data();
  for (const PlacedBrick& b : world_.world().bricks) {
    const int body = world_.brick_body(b.id);
    bool touch[2] = {false, false};
    for (int i = 0; i < d->ncon; ++i) {
      const mjContact& c = d->contact[i];
      for (int k = 0; k < 2; ++k) {
        const bool pair = (c.geom1 == pad_geoms_[k] && m->geom_bodyid[c.geom2] == body) ||
                          (c.geom2 == pad_geoms_[k] && m->geom_bodyid[c.geom1] == body);
        touch[k] = touch[k] || pair;
      }
    }
    if (touch[0] && touch[1]) return b.id;
  }
  return -1;
}

}  // namespace brickkit
