#include "brickkit/trial.hpp"

#include <memory>

#include "brickkit/camera_monitor.hpp"
#include "brickkit/decision_log.hpp"
#include "brickkit/errors.hpp"
#include "brickkit/kit_controller.hpp"
#include "brickkit/rng.hpp"
#include "brickkit/world.hpp"

namespace brickkit {

namespace {

// A camera that shows each frame it hands out, with its detections, to an observer.
class ObservedCamera : public Camera {
 public:
  ObservedCamera(Camera& inner, Perception perception,
                 const std::function<void(const Frame&, const DetectionResult&)>& observer)
      : inner_(inner), perception_(std::move(perception)), observer_(observer) {}
  Frame Capture() override {
    Frame f = inner_.Capture();
    observer_(f, perception_.Detect(f));
    return f;
  }
  const CameraModel& model() const override { return inner_.model(); }

 private:
  Camera& inner_;
  Perception perception_;
  const std::function<void(const Frame&, const DetectionResult&)>& observer_;
};

// Forwards the controller's frames and decisions to `next` (if any) and watches, after a person
// dropped a brick onto the table (the add fault), whether the controller's own perception saw
// it there: a detection of its colour within a few centimetres of where it was dropped.
class FaultWitness : public DecisionObserver {
 public:
  FaultWitness(DecisionObserver* next, const FaultInjector* injector, bool add)
      : next_(next), injector_(injector), add_(add) {}
  void OnFrame(const std::string& tag, const Frame& frame, const JointVector& q,
               const DetectionResult* detections) override {
    if (add_ && injector_ != nullptr && detections != nullptr) {
      const FaultRecord& r = injector_->record();
      constexpr double kNear = 0.04;  // m: it lands and may bounce off where it was dropped
      if (r.injected && r.xy && frame.timestamp_s >= r.time_s)
        for (const Brick& b : detections->bricks)
          seen_ = seen_ || (b.has_pose && b.colour == r.colour &&
                            (b.centre_B.head<2>() - *r.xy).norm() < kNear);
    }
    if (next_ != nullptr) next_->OnFrame(tag, frame, q, detections);
  }
  void OnHazard(bool hazard) override {
    if (next_ != nullptr) next_->OnHazard(hazard);
  }
  void OnChoice(const ChoiceInputs& inputs, const TargetChoice& choice) override {
    if (next_ != nullptr) next_->OnChoice(inputs, choice);
  }
  void OnPlan(const JointVector& q_start, const PickTarget& target, int slot,
              const PickMotionOptions& motion, const PickPlan& plan) override {
    if (next_ != nullptr) next_->OnPlan(q_start, target, slot, motion, plan);
  }
  void OnGrasp(bool grasped, double width, bool width_ok) override {
    if (next_ != nullptr) next_->OnGrasp(grasped, width, width_ok);
  }
  void OnBinCount(bool final, const Order& counted) override {
    if (next_ != nullptr) next_->OnBinCount(final, counted);
  }
  bool seen() const { return seen_; }

 private:
  DecisionObserver* next_;
  const FaultInjector* injector_;
  bool add_;
  bool seen_ = false;
};

}  // namespace

std::optional<FaultSpec> DrawFault(const std::vector<FaultSpec>& faults, uint64_t seed) {
  if (faults.empty()) return std::nullopt;
  Rng pick(seed ^ 0xfa017ULL);
  FaultSpec f = faults[pick.UniformInt(0, static_cast<int>(faults.size()) - 1)];
  // A lost link strikes in any of the first 16 moves (about three picks): on the way to a
  // brick, with one in the fingers, over the bin. Its recovery is tested in each.
  if ((f.kind == FaultKind::kDisconnect || f.kind == FaultKind::kTimeout) && !f.trigger_given)
    f.trigger = pick.UniformInt(1, 16);
  return f;
}

PerceptionConfig SimPerceptionConfig(PerceptionConfig base, const CellConfig& cell) {
  base.table.x_min = cell.fence_min.x() - 0.2;
  KeepStockedFamily(cell.stock, "the cell's stock", &base);
  return base;
}

TrialResult RunSimTrial(const TrialSpec& spec) {
  ThrowUnless(spec.chain != nullptr, "RunSimTrial: no kinematic chain");
  TrialResult result;
  SceneSpec world_spec = spec.scene;
  result.fault = DrawFault(spec.faults, spec.seed);
  if (result.fault) {
    std::vector<std::string> ordered;
    for (const auto& [c, n] : spec.order) ordered.push_back(c);
    FaultInjector::PrepareScene(*result.fault, ordered, spec.seed, &world_spec);
  }
  SimCell cell_sim(GenerateWorld(world_spec, spec.seed), *spec.chain);
  std::unique_ptr<FaultInjector> injector;
  Backend b{&cell_sim.arm(), &cell_sim.gripper(), &cell_sim.camera(), &cell_sim.truth(), {}};
  if (result.fault) {
    injector = std::make_unique<FaultInjector>(cell_sim, *result.fault);
    b.arm = &injector->arm();
    b.gripper = &injector->gripper();
    b.camera = &injector->camera();
  }
  CameraMonitor monitor(*b.camera);
  b.camera = &monitor;
  if (spec.on_start) spec.on_start(cell_sim);
  // on_finish runs before the cell goes, on every way out of here.
  struct Finally {
    const std::function<void()>& f;
    bool done = false;
    ~Finally() {
      if (!done && f) f();
    }
  } finally{spec.on_finish};

  const PerceptionConfig perception_config = SimPerceptionConfig(spec.perception, spec.cell);
  std::unique_ptr<ObservedCamera> observed;
  if (spec.on_detection) {
    observed = std::make_unique<ObservedCamera>(*b.camera, Perception(perception_config),
                                                spec.on_detection);
    b.camera = observed.get();
  }
  KitController controller(b, *spec.chain, spec.cell, Perception(perception_config),
                           [&](double s) { cell_sim.Wait(s); });
  KitRunOptions options;
  options.cobot = spec.cobot;
  options.frames_dir = spec.frames_dir;
  options.progress = spec.progress;
  FaultWitness witness(spec.observer, injector.get(),
                       result.fault && result.fault->kind == FaultKind::kAdd);
  options.observer = &witness;
  Report& report = result.report;
  try {
    report = controller.Run(spec.order, options);
    result.exit_code = report.fulfilled ? 0 : 1;
  } catch (const BackendError& e) {
    report = Report{};
    report.order = spec.order;
    report.errors.push_back(std::string("backend fault: ") + e.what());
    report.stop_reason = "backend fault";
    result.exit_code = 3;
  }
  report.bin_truth = cell_sim.truth().BinContents();
  for (const std::string& a : monitor.anomalies()) report.warnings.push_back(a);
  report.meta = {{"scene", spec.scene.name},
                 {"seed", spec.seed},
                 {"backend", "sim"},
                 {"speed", spec.cobot ? "cobot" : "full"},
                 {"strategy", spec.cell.strategy}};
  if (result.fault) {
    result.fault_record = injector->record();
    result.fault_seen = witness.seen();
    report.meta["fault"] = {{"kind", ToString(result.fault->kind)},
                            {"injected", result.fault_record.injected},
                            {"detail", result.fault_record.detail}};
  }
  finally.done = true;
  if (spec.on_finish) spec.on_finish();
  return result;
}

}  // namespace brickkit
