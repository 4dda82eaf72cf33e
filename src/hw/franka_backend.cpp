// The one place where the build decides whether libfranka is there; controller code chooses
// the backend at run time and never tests BRICKKIT_HAVE_FRANKA.
#include "brickkit/franka_backend.hpp"

#include "brickkit/errors.hpp"

#if BRICKKIT_HAVE_FRANKA
#include "brickkit/franka_config.hpp"
#include "brickkit/kinematics.hpp"
#include "brickkit/opencv_camera.hpp"
#include "brickkit/paths.hpp"
#include "hw/franka/franka_arm.hpp"
#include "hw/franka/franka_gripper.hpp"
#endif

namespace brickkit {

#if BRICKKIT_HAVE_FRANKA

bool BuiltWithFranka() { return true; }

FrankaBackend MakeFrankaBackend(const std::string& config_file) {
  const FrankaConfig config = LoadFrankaConfig(config_file);
  const Chain chain = Chain::FromUrdfFile(ProjectPath("models/panda/panda.urdf"));
  FrankaBackend b;
  b.arm = std::make_unique<FrankaArm>(config, chain.limits());
  b.gripper = std::make_unique<FrankaGripper>(config);
  if (!config.camera_source.empty()) {
    b.camera = std::make_unique<OpenCvCamera>(config.camera_source, config.camera_file);
  }
  return b;
}

#else

bool BuiltWithFranka() { return false; }

FrankaBackend MakeFrankaBackend(const std::string& /*config_file*/) {
  throw BackendError(kBuiltWithoutFrankaMessage);
}

#endif

}  // namespace brickkit
