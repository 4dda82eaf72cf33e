// The hardware backend as the CLI asks for it (--backend franka): the Panda arm and hand
// through libfranka and an OpenCV camera, built from config/franka.yaml. In a build without
// libfranka the factory throws BackendError (exit 3) saying how to build with it.
#pragma once

#include <memory>
#include <string>

#include "brickkit/arm.hpp"
#include "brickkit/camera.hpp"
#include "brickkit/gripper.hpp"

namespace brickkit {

struct FrankaBackend {
  std::unique_ptr<Arm> arm;
  std::unique_ptr<Gripper> gripper;
  std::unique_ptr<Camera> camera;  // null when the configuration has no camera section
};

// The message of a build without libfranka.
inline constexpr const char* kBuiltWithoutFrankaMessage =
    "brickkit was built without libfranka: --backend franka needs it; install libfranka "
    "(https://github.com/frankaemika/libfranka) and rebuild with -DBRICKKIT_WITH_FRANKA=ON";

// True when this build has the libfranka backend (BRICKKIT_HAVE_FRANKA).
bool BuiltWithFranka();

// Connects to the robot and hand named in `config_file` and opens its camera. Throws
// InputError for a bad configuration, BackendError when the robot cannot be reached or when
// built without libfranka.
FrankaBackend MakeFrankaBackend(const std::string& config_file);

}  // namespace brickkit
