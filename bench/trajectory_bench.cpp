// Trajectory generation: a synchronised joint move, a vertical Cartesian move and a whole pick
// plan, all sampled at 1 kHz.
//   build-kin/brickkit_bench --benchmark_filter=Trajectory
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "brickkit/inverse_kinematics.hpp"
#include "brickkit/panda.hpp"
#include "brickkit/paths.hpp"
#include "brickkit/pick_motion.hpp"
#include "brickkit/trajectory.hpp"

namespace brickkit {
namespace {

const Chain& Panda() {
  static const Chain chain = Chain::FromUrdfFile(ProjectPath("models/panda/panda.urdf"));
  return chain;
}

// Home to random hover poses over the table (IK done up front).
void BM_Trajectory(benchmark::State& state) {
  const JointVector home(panda::kHomeQ.data());
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> x(0.3, 0.65), y(-0.3, 0.3), yaw(-M_PI / 2, M_PI / 2);
  std::vector<JointVector> goals;
  while (goals.size() < 64) {
    const IkResult r =
        SolveTopDownIk(Panda(), Eigen::Vector3d(x(rng), y(rng), 0.2), yaw(rng), home);
    if (r.status == IkStatus::kSolved) goals.push_back(r.q);
  }
  size_t k = 0;
  double samples = 0;
  for (auto _ : state) {
    const JointTrajectory t = PlanJointMove(Panda(), home, goals[k++ % goals.size()]);
    samples += static_cast<double>(t.positions.size());
    benchmark::DoNotOptimize(t.positions.data());
  }
  state.counters["samples_per_move"] = samples / static_cast<double>(state.iterations());
}
BENCHMARK(BM_Trajectory)->Unit(benchmark::kMicrosecond);

// A 0.19 m straight descent with exact IK at every 1 kHz sample.
void BM_TrajectoryVertical(benchmark::State& state) {
  const IkResult hover = SolveTopDownIk(Panda(), Eigen::Vector3d(0.5, 0.1, 0.2), 0.3,
                                        JointVector(panda::kHomeQ.data()));
  for (auto _ : state) {
    JointTrajectory t;
    benchmark::DoNotOptimize(PlanVerticalMove(Panda(), hover.q, -0.19, {}, &t));
    benchmark::DoNotOptimize(t.positions.data());
  }
}
BENCHMARK(BM_TrajectoryVertical)->Unit(benchmark::kMicrosecond);

// One pick cycle, brick 0.4 m from the bin, home to home; counter motion_s is its duration.
void BM_TrajectoryPickCycle(benchmark::State& state) {
  PickMotionOptions options;
  options.bin_B = Eigen::Vector3d(0.5, -0.2, 0);
  options.motion.cobot = state.range(0) != 0;
  const PickTarget brick{Eigen::Vector3d(0.5, 0.2, 0.01), 0.7};
  double duration = 0;
  for (auto _ : state) {
    const PickPlan plan = PlanPicks(Panda(), JointVector(panda::kHomeQ.data()), {brick}, options);
    duration = plan.duration();
    benchmark::DoNotOptimize(plan.segments.data());
  }
  state.counters["motion_s"] = duration;
}
BENCHMARK(BM_TrajectoryPickCycle)->Arg(0)->Arg(1)->ArgName("cobot")->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace brickkit
