// IK and FK benchmarks: brickkit's top-down IK against KDL's ChainIkSolverPos_LMA on the same
// poses, both built from models/panda/panda.urdf.
//   build-kin/brickkit_bench --benchmark_filter='Ik|Fk'
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include "brickkit/inverse_kinematics.hpp"
#include "brickkit/kinematics.hpp"
#include "brickkit/panda.hpp"
#include "brickkit/paths.hpp"

#ifdef BRICKKIT_HAVE_KDL
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/frames.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>
#endif

namespace brickkit {
namespace {

constexpr double kSuccessPosition = 1e-4;                 // m (0.1 mm)
constexpr double kSuccessOrientation = 0.1 * M_PI / 180;  // rad (0.1 deg)

const Chain& Panda() {
  static const Chain chain = Chain::FromUrdfFile(ProjectPath("models/panda/panda.urdf"));
  return chain;
}

JointVector Home() { return JointVector(panda::kHomeQ.data()); }

struct Target {
  Eigen::Vector3d p;
  double yaw;  // in [-pi/2, pi/2): one representative modulo pi
};

// Error of a top-down pose, orientation modulo pi about the TCP z.
bool Within(const Target& t, const JointVector& q) {
  const Eigen::Isometry3d X = ForwardKinematics(Panda(), q);
  const Eigen::Matrix3d R = TopDownPose(t.p, t.yaw).linear();
  const Eigen::Matrix3d R_flip = R * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ());
  const double angle = std::min(Eigen::AngleAxisd(R.transpose() * X.linear()).angle(),
                                Eigen::AngleAxisd(R_flip.transpose() * X.linear()).angle());
  return (X.translation() - t.p).norm() <= kSuccessPosition && angle <= kSuccessOrientation;
}

// 1000 random top-down poses over the table in front of the robot, each kept only if it is
// reachable: a thorough solve (1000 restarts, another seed) reaches it within the limits.
const std::vector<Target>& Targets() {
  static const std::vector<Target> targets = [] {
    std::mt19937_64 rng(20261214);
    std::uniform_real_distribution<double> x(0.3, 0.7), y(-0.3, 0.3), z(0.02, 0.25),
        yaw(-M_PI / 2, M_PI / 2);
    IkOptions thorough;
    thorough.max_restarts = 1000;
    thorough.seed = 99;
    std::vector<Target> out;
    int rejected = 0;
    while (out.size() < 1000) {
      const Target t{Eigen::Vector3d(x(rng), y(rng), z(rng)), yaw(rng)};
      if (SolveTopDownIk(Panda(), t.p, t.yaw, Home(), thorough).status == IkStatus::kSolved) {
        out.push_back(t);
      } else {
        ++rejected;
      }
    }
    std::fprintf(stderr, "IK targets: 1000 reachable, %d unreachable samples rejected\n", rejected);
    return out;
  }();
  return targets;
}

void ReportTimes(benchmark::State& state, std::vector<double>* us, int solved, int within_limits) {
  std::sort(us->begin(), us->end());
  const double n = static_cast<double>(us->size());
  state.counters["success"] = solved / n;
  state.counters["within_limits"] = within_limits / n;
  state.counters["median_us"] = (*us)[us->size() / 2];
  state.counters["p99_us"] = (*us)[static_cast<size_t>(0.99 * n)];
  state.counters["poses"] = static_cast<double>(Targets().size());
}

// One iteration = one solve; the poses are cycled, every pose from the home pose.
void BM_IkBrickkit(benchmark::State& state) {
  const auto& targets = Targets();
  std::vector<double> us;
  int solved = 0, within_limits = 0;
  size_t k = 0;
  for (auto _ : state) {
    const Target& t = targets[k % targets.size()];
    const auto start = std::chrono::steady_clock::now();
    const IkResult r = SolveTopDownIk(Panda(), t.p, t.yaw, Home());
    const auto stop = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(r);
    if (k < targets.size()) {
      us.push_back(std::chrono::duration<double, std::micro>(stop - start).count());
      solved += Within(t, r.q);
      within_limits += Panda().WithinLimits(r.q);
    }
    ++k;
  }
  if (us.size() == targets.size()) ReportTimes(state, &us, solved, within_limits);
}
BENCHMARK(BM_IkBrickkit)->Iterations(3000)->Unit(benchmark::kMicrosecond);

#ifdef BRICKKIT_HAVE_KDL
// KDL's Levenberg-Marquardt solver with equal weights on position and orientation, its
// default precision (1e-5) and iteration budget (500), from the home pose.
void BM_IkKdl(benchmark::State& state) {
  KDL::Tree tree;
  if (!kdl_parser::treeFromFile(ProjectPath("models/panda/panda.urdf"), tree)) {
    state.SkipWithError("kdl_parser could not read the URDF");
    return;
  }
  KDL::Chain chain;
  tree.getChain("panda_link0", "panda_hand_tcp", chain);
  Eigen::Matrix<double, 6, 1> weights = Eigen::Matrix<double, 6, 1>::Ones();
  KDL::ChainIkSolverPos_LMA solver(chain, weights, 1e-5, 500, 1e-15);
  const auto& targets = Targets();
  KDL::JntArray seed(7), out(7);
  for (int i = 0; i < 7; ++i) seed(i) = panda::kHomeQ[i];
  std::vector<double> us;
  int solved = 0, within_limits = 0;
  size_t k = 0;
  for (auto _ : state) {
    const Target& t = targets[k % targets.size()];
    const Eigen::Isometry3d X = TopDownPose(t.p, t.yaw);
    const Eigen::Matrix3d& R = X.linear();
    const KDL::Frame frame(KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2),
                                         R(2, 0), R(2, 1), R(2, 2)),
                           KDL::Vector(t.p.x(), t.p.y(), t.p.z()));
    const auto start = std::chrono::steady_clock::now();
    const int rc = solver.CartToJnt(seed, frame, out);
    const auto stop = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(rc);
    if (k < targets.size()) {
      us.push_back(std::chrono::duration<double, std::micro>(stop - start).count());
      JointVector q;
      for (int i = 0; i < 7; ++i) q[i] = out(i);
      solved += Within(t, q);
      within_limits += Panda().WithinLimits(q);
    }
    ++k;
  }
  if (us.size() == targets.size()) ReportTimes(state, &us, solved, within_limits);
}
BENCHMARK(BM_IkKdl)->Iterations(1000)->Unit(benchmark::kMicrosecond);
#endif

void BM_Fk(benchmark::State& state) {
  std::mt19937_64 rng(5);
  std::vector<JointVector> qs(1024);
  for (auto& q : qs) {
    for (int i = 0; i < kChainDof; ++i) {
      q[i] = std::uniform_real_distribution<double>(Panda().limits()[i].lower,
                                                    Panda().limits()[i].upper)(rng);
    }
  }
  size_t k = 0;
  Eigen::Isometry3d X;
  Jacobian J;
  for (auto _ : state) {
    if (state.range(0) != 0) {
      ForwardKinematics(Panda(), qs[k++ & 1023], &X, &J);
      benchmark::DoNotOptimize(J);
    } else {
      ForwardKinematics(Panda(), qs[k++ & 1023], &X, nullptr);
    }
    benchmark::DoNotOptimize(X);
  }
}
BENCHMARK(BM_Fk)->Arg(0)->Arg(1)->ArgName("jacobian");

}  // namespace
}  // namespace brickkit
