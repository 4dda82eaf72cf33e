#include "brickkit/fake_backend.hpp"

#include <algorithm>

#include "brickkit/errors.hpp"

namespace brickkit {

FakeArm::FakeArm(const Chain& chain, const JointVector& q0) : checker_(chain.limits()) {
  state_.q = q0;
}

ExecutionResult FakeArm::Execute(const JointTrajectory& trajectory,
                                 const ExecutionMonitor& monitor) {
  ExecutionResult r;
  const auto& p = trajectory.positions;
  if (p.empty()) return r;
  if ((p.front() - state_.q).cwiseAbs().maxCoeff() > 0.01) {
    r.status = ExecutionResult::Status::kRejected;
    r.message = "trajectory does not start at the arm's joints";
    return r;
  }
  if (const auto v = checker_.Check(p)) {
    r.status = ExecutionResult::Status::kRejected;
    r.message = "limit check: " + v->Describe();
    return r;
  }
  for (size_t i = 0; i < p.size(); ++i) {
    state_.dq = i == 0 ? JointVector::Zero() : JointVector((p[i] - p[i - 1]) / trajectory.dt);
    state_.q = p[i];
    state_.time_s += trajectory.dt;
    r.samples_commanded = i + 1;
    if (monitor && !monitor(state_)) {
      r.status = ExecutionResult::Status::kStopped;
      r.message = "stopped by the monitor";
      break;
    }
  }
  state_.dq.setZero();
  return r;
}

bool FakeGripper::Move(double width, double speed) {
  if (!(width >= 0 && width <= 0.08) || !(speed > 0 && speed <= 0.2))
    throw BackendError("gripper: width or speed out of range");
  time_ += std::abs(width - width_) / speed;
  width_ = width;
  window_.reset();
  return true;
}

bool FakeGripper::Grasp(double width, double speed, double force, double epsilon_inner,
                        double epsilon_outer) {
  if (!(width >= 0 && width <= 0.08) || !(speed > 0 && speed <= 0.2) || !(force > 0))
    throw BackendError("gripper: width, speed or force out of range");
  const double stop = object_ ? std::min(*object_, width_) : 0.0;
  time_ += std::abs(width_ - stop) / speed;
  width_ = stop;
  window_ = {width - epsilon_inner, width + epsilon_outer};
  return width_ >= window_->first && width_ <= window_->second;
}

GripperState FakeGripper::state() {
  GripperState s;
  s.width = width_;
  s.is_grasped = window_ && width_ >= window_->first && width_ <= window_->second;
  s.time_s = time_;
  return s;
}

Frame FakeCamera::Capture() {
  if (frames_.empty()) throw BackendError("fake camera: no frames to give");
  Frame f;
  f.bgr = frames_.front().clone();
  if (frames_.size() > 1) frames_.pop_front();
  f.camera = model_;
  f.timestamp_s = time_;
  time_ += 1.0 / 30;
  return f;
}

}  // namespace brickkit
