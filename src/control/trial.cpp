#include "brickkit/trial.hpp"

#include <memory>

#include "brickkit/camera_monitor.hpp"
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

}  // namespace

std::optional<FaultSpec> DrawFault(const std::vector<FaultSpec>& faults, uint64_t seed) {
  if (faults.empty()) return std::nullopt;
  Rng pick(seed ^ 0xfa017ULL);
  return faults[pick.UniformInt(0, static_cast<int>(faults.size()) - 1)];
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

  PerceptionConfig perception_config = spec.perception;
  perception_config.table.x_min = spec.cell.fence_min.x() - 0.2;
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
  options.observer = spec.observer;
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
  report.warnings = monitor.anomalies();
  report.meta = {{"scene", spec.scene.name},
                 {"seed", spec.seed},
                 {"backend", "sim"},
                 {"speed", spec.cobot ? "cobot" : "full"},
                 {"strategy", spec.cell.strategy}};
  if (result.fault) {
    result.fault_record = injector->record();
    report.meta["fault"] = {{"kind", ToString(result.fault->kind)},
                            {"injected", result.fault_record.injected},
                            {"detail", result.fault_record.detail}};
  }
  finally.done = true;
  if (spec.on_finish) spec.on_finish();
  return result;
}

}  // namespace brickkit
