// One backend as the controller sees it: an arm, a gripper, a camera, and in simulation only a
// source of truth. The views are non-owning; `owner` keeps whatever provides them alive.
#pragma once

#include <memory>

#include "brickkit/arm.hpp"
#include "brickkit/camera.hpp"
#include "brickkit/gripper.hpp"
#include "brickkit/truth_source.hpp"

namespace brickkit {

struct Backend {
  Arm* arm = nullptr;
  Gripper* gripper = nullptr;
  Camera* camera = nullptr;
  TruthSource* truth = nullptr;  // null on hardware: the controller never reads it
  std::shared_ptr<void> owner;
};

}  // namespace brickkit
