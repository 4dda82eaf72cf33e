// models/panda/panda.xml as the simulator uses it: included into a generated scene through the
// VFS, the servos hold the home pose, the gripper servo sets the finger width.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "brickkit/panda.hpp"
#include "brickkit/paths.hpp"

namespace brickkit {
namespace {

std::vector<std::string>& Warnings() {
  static std::vector<std::string> warnings;
  return warnings;
}
void RecordWarning(const char* message) { Warnings().emplace_back(message); }

void AddFile(mjVFS* vfs, const std::string& name, const std::string& text) {
  ASSERT_EQ(mj_makeEmptyFileVFS(vfs, name.c_str(), static_cast<int>(text.size())), 0);
  const int i = mj_findFileVFS(vfs, name.c_str());
  ASSERT_GE(i, 0);
  std::memcpy(vfs->filedata[i], text.data(), text.size());
}

// A scene as the generator writes it: the arm included at the top level, a table top at z = 0
// and a free brick.
constexpr const char* kScene = R"(
<mujoco model="scene">
  <include file="panda.xml"/>
  <worldbody>
    <geom name="table" type="plane" size="1 1 0.01"/>
    <body name="brick" pos="0.5 0 0.0048">
      <freejoint/>
      <geom type="box" size="0.0159 0.0079 0.0048" mass="0.0023"/>
    </body>
  </worldbody>
</mujoco>)";

struct Sim {
  mjModel* model = nullptr;
  mjData* data = nullptr;
  ~Sim() {
    if (data) mj_deleteData(data);
    if (model) mj_deleteModel(model);
  }
};

void LoadScene(Sim* sim) {
  std::ifstream in(ProjectPath("models/panda/panda.xml"));
  std::stringstream panda;
  panda << in.rdbuf();
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  AddFile(vfs.get(), "panda.xml", panda.str());
  AddFile(vfs.get(), "scene.xml", kScene);
  Warnings().clear();
  mju_user_warning = RecordWarning;
  char error[1000] = "";
  sim->model = mj_loadXML("scene.xml", vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  ASSERT_NE(sim->model, nullptr) << error;
  sim->data = mj_makeData(sim->model);
}

int Id(const mjModel* m, mjtObj type, const char* name) {
  const int id = mj_name2id(m, type, name);
  EXPECT_GE(id, 0) << name;
  return id;
}

void SetHome(Sim* sim) {
  for (int i = 0; i < panda::kDof; ++i) {
    const std::string joint = "panda_joint" + std::to_string(i + 1);
    const int j = Id(sim->model, mjOBJ_JOINT, joint.c_str());
    sim->data->qpos[sim->model->jnt_qposadr[j]] = panda::kHomeQ[i];
    sim->data->ctrl[Id(sim->model, mjOBJ_ACTUATOR, ("actuator" + std::to_string(i + 1)).c_str())] =
        panda::kHomeQ[i];
  }
  for (const char* finger : {"panda_finger_joint1", "panda_finger_joint2"}) {
    sim->data->qpos[sim->model->jnt_qposadr[Id(sim->model, mjOBJ_JOINT, finger)]] =
        panda::kHomeFinger;
  }
  sim->data->ctrl[Id(sim->model, mjOBJ_ACTUATOR, "gripper")] = 2 * panda::kHomeFinger;
}

TEST(PandaMjcf, IncludedInASceneThroughTheVfs) {
  Sim sim;
  LoadScene(&sim);
  ASSERT_NE(sim.model, nullptr);
  EXPECT_THAT(Warnings(), ::testing::IsEmpty());
  for (const char* body : {"panda_link0", "panda_link7", "panda_hand", "panda_leftfinger",
                           "panda_rightfinger", "brick"}) {
    Id(sim.model, mjOBJ_BODY, body);
  }
  Id(sim.model, mjOBJ_SITE, "tcp");
  Id(sim.model, mjOBJ_TENDON, "finger_width");
  EXPECT_EQ(sim.model->nu, 8);
  const int a5 = Id(sim.model, mjOBJ_ACTUATOR, "actuator5");
  EXPECT_DOUBLE_EQ(sim.model->actuator_forcerange[2 * a5 + 1], 12);
  EXPECT_DOUBLE_EQ(sim.model->actuator_gainprm[a5 * mjNGAIN], 2000);
  EXPECT_DOUBLE_EQ(sim.model->actuator_biasprm[a5 * mjNBIAS + 2], -200);
}

TEST(PandaMjcf, ServosHoldHomeAndTheGripperSetsTheWidth) {
  Sim sim;
  LoadScene(&sim);
  ASSERT_NE(sim.model, nullptr);
  SetHome(&sim);
  mju_user_warning = RecordWarning;
  for (int k = 0; k < 1000; ++k) mj_step(sim.model, sim.data);  // 2 s
  for (int i = 0; i < panda::kDof; ++i) {
    const std::string joint = "panda_joint" + std::to_string(i + 1);
    const int j = Id(sim.model, mjOBJ_JOINT, joint.c_str());
    // The servos sag under gravity by a few mrad (kp 4500 Nm/rad, no gravity compensation).
    EXPECT_NEAR(sim.data->qpos[sim.model->jnt_qposadr[j]], panda::kHomeQ[i], 0.01) << joint;
  }
  // No self-contacts at home: every contact involves the brick or the table.
  const int table = Id(sim.model, mjOBJ_GEOM, "table");
  const int brick = Id(sim.model, mjOBJ_BODY, "brick");
  for (int c = 0; c < sim.data->ncon; ++c) {
    const mjContact& con = sim.data->contact[c];
    const bool world = con.geom1 == table || con.geom2 == table ||
                       sim.model->geom_bodyid[con.geom1] == brick ||
                       sim.model->geom_bodyid[con.geom2] == brick;
    EXPECT_TRUE(world) << mj_id2name(sim.model, mjOBJ_GEOM, con.geom1) << " touches "
                       << mj_id2name(sim.model, mjOBJ_GEOM, con.geom2);
  }
  const int width = Id(sim.model, mjOBJ_TENDON, "finger_width");
  EXPECT_NEAR(sim.data->ten_length[width], 0.08, 1e-3);
  sim.data->ctrl[Id(sim.model, mjOBJ_ACTUATOR, "gripper")] = 0.03;
  for (int k = 0; k < 500; ++k) mj_step(sim.model, sim.data);  // 1 s
  EXPECT_NEAR(sim.data->ten_length[width], 0.03, 1e-3);
  const double f1 =
      sim.data->qpos[sim.model->jnt_qposadr[Id(sim.model, mjOBJ_JOINT, "panda_finger_joint1")]];
  const double f2 =
      sim.data->qpos[sim.model->jnt_qposadr[Id(sim.model, mjOBJ_JOINT, "panda_finger_joint2")]];
  EXPECT_NEAR(f1, f2, 1e-3);
  mju_user_warning = nullptr;
  EXPECT_THAT(Warnings(), ::testing::IsEmpty());
}

}  // namespace
}  // namespace brickkit
