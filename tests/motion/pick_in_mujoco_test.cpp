// The planned pick cycle, commanded at 1 kHz to the position servos of models/panda/panda.xml:
// the simulated arm follows it closely and does not hit itself.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <string>

#include "brickkit/panda.hpp"
#include "brickkit/paths.hpp"
#include "brickkit/pick_motion.hpp"

namespace brickkit {
namespace {

TEST(PickInMujoco, ServosTrackThePickCycle) {
  const Chain chain = Chain::FromUrdfFile(ProjectPath("models/panda/panda.urdf"));
  PickMotionOptions options;
  options.bin_B = Eigen::Vector3d(0.5, -0.2, 0);
  const PickPlan plan = PlanPicks(chain, JointVector(panda::kHomeQ.data()),
                                  {{Eigen::Vector3d(0.5, 0.2, 0.05), 0.7}}, options);
  ASSERT_TRUE(plan.ok()) << plan.failure;

  char error[1000] = "";
  mjModel* m =
      mj_loadXML(ProjectPath("models/panda/panda.xml").c_str(), nullptr, error, sizeof(error));
  ASSERT_NE(m, nullptr) << error;
  m->opt.timestep = 0.001;  // one physics step per command
  mjData* d = mj_makeData(m);
  std::array<int, kChainDof> adr, act;
  for (int i = 0; i < kChainDof; ++i) {
    adr[i] = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, chain.joint_names()[i].c_str())];
    act[i] = mj_name2id(m, mjOBJ_ACTUATOR, ("actuator" + std::to_string(i + 1)).c_str());
    d->qpos[adr[i]] = panda::kHomeQ[i];
  }
  const int site = mj_name2id(m, mjOBJ_SITE, "tcp");
  d->ctrl[mj_name2id(m, mjOBJ_ACTUATOR, "gripper")] = 0.08;
  mj_forward(m, d);
  double worst = 0;
  std::string worst_phase;
  int self_contacts = 0;
  JointVector joint_worst = JointVector::Zero();
  for (const auto& segment : plan.segments) {
    const auto& samples = segment.trajectory.positions;
    for (size_t k = 0; k < samples.size(); ++k) {
      const JointVector& q = samples[k];
      // The servo's damping acts on the joint velocity, so without a lead it lags by
      // (kv / kp) qdot: command q + (kv / kp) qdot_ref (qdot_ref by backward difference).
      const JointVector qdot =
          k == 0 ? JointVector::Zero() : JointVector((q - samples[k - 1]) / 0.001);
      for (int i = 0; i < kChainDof; ++i) {
        const double kp = m->actuator_gainprm[act[i] * mjNGAIN];
        const double kv = -m->actuator_biasprm[act[i] * mjNBIAS + 2];
        d->ctrl[act[i]] = q[i] + kv / kp * qdot[i];
      }
      mj_step(m, d);
      self_contacts += d->ncon;
      const Eigen::Vector3d p_sim(d->site_xpos + 3 * site);
      const double e = (p_sim - ForwardKinematics(chain, q).translation()).norm();
      for (int i = 0; i < kChainDof; ++i) {
        joint_worst[i] = std::max(joint_worst[i], std::abs(d->qpos[adr[i]] - q[i]));
      }
      if (e > worst) {
        worst = e;
        worst_phase = segment.phase;
      }
    }
  }
  std::printf("MuJoCo servo tracking of the pick cycle: worst TCP error %.2f mm (%s)\n",
              worst * 1e3, worst_phase.c_str());
  std::printf("worst joint errors (rad): ");
  for (int i = 0; i < kChainDof; ++i) std::printf("%.4f ", joint_worst[i]);
  std::printf("; contacts %d\n", self_contacts);
  // Gravity sag (no gravity compensation) and acceleration lag: measured 10.9 mm at full speed
  // (without the velocity lead: 130 mm).
  EXPECT_LT(worst, 0.015);
  EXPECT_EQ(self_contacts, 0);
  mj_deleteData(d);
  mj_deleteModel(m);
}

}  // namespace
}  // namespace brickkit
