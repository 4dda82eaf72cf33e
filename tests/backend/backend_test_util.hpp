// Building sim cells for the backend tests.
#pragma once

#include <memory>

#include "brickkit/panda.hpp"
#include "brickkit/scene.hpp"
#include "brickkit/sim_backend.hpp"
#include "test_util.hpp"

namespace brickkit::testing {

inline Chain PandaChain() { return Chain::FromUrdfFile(SourcePath("models/panda/panda.urdf")); }

// demo1 with the arm at home and `red` red 2x4 bricks on the table.
inline std::unique_ptr<SimCell> HomeCell(int red = 1, uint64_t seed = 3) {
  SceneSpec spec = LoadSceneSpec(SourcePath("scenes/demo1_simple.yaml"));
  spec.robot.q.assign(panda::kHomeQ.begin(), panda::kHomeQ.end());
  spec.bricks = {{"red", {static_cast<double>(red), static_cast<double>(red)}, {"2x4"}, 0}};
  return std::make_unique<SimCell>(GenerateWorld(spec, seed), PandaChain());
}

}  // namespace brickkit::testing
