// NOT COMPILED HERE (no libfranka on the development machine); see franka_gripper.hpp.
#include "hw/franka/franka_gripper.hpp"

#include <franka/exception.h>
#include <franka/gripper_state.h>

#include "brickkit/errors.hpp"

namespace brickkit {
namespace {

template <typename F>
auto Call(const char* what, F&& f) {
  try {
    return f();
  } catch (const franka::NetworkException& e) {
    throw ConnectionLost(std::string("franka gripper: ") + what + ": network: " + e.what());
  } catch (const franka::Exception& e) {
    throw BackendError(std::string("franka gripper: ") + what + ": " + e.what());
  }
}

}  // namespace

bool LibfrankaHand::Move(double width, double speed) {
  return Call("move", [&] { return gripper_.move(width, speed); });
}

bool LibfrankaHand::Grasp(double width, double speed, double force, double epsilon_inner,
                          double epsilon_outer) {
  return Call("grasp",
              [&] { return gripper_.grasp(width, speed, force, epsilon_inner, epsilon_outer); });
}

bool LibfrankaHand::Stop() {
  return Call("stop", [&] { return gripper_.stop(); });
}

GripperReading LibfrankaHand::ReadOnce() {
  return Call("readOnce", [&] {
    const franka::GripperState s = gripper_.readOnce();
    return GripperReading{s.width, s.max_width, s.is_grasped, s.time.toSec()};
  });
}

}  // namespace brickkit
