// One simulated kit, end to end: world from (scene, seed), at most one fault drawn from a list
// by the seed, the KitController on the seams, the truth of the bin afterwards. `brickkit run`
// and `brickkit campaign` both go through RunSimTrial, so a campaign trial is a run.
#pragma once

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "brickkit/cell_config.hpp"
#include "brickkit/decision_log.hpp"
#include "brickkit/faults.hpp"
#include "brickkit/kinematics.hpp"
#include "brickkit/order.hpp"
#include "brickkit/perception.hpp"
#include "brickkit/report.hpp"
#include "brickkit/scene.hpp"
#include "brickkit/sim_backend.hpp"

namespace brickkit {

struct TrialSpec {
  SceneSpec scene;               // as loaded; the fault's part is added per trial
  CellConfig cell;               // with the scene's layout applied
  PerceptionConfig perception;   // as given; the trial runs SimPerceptionConfig of it
  const Chain* chain = nullptr;  // the controller's kinematics (from the URDF); shared, const
  Order order;
  uint64_t seed = 0;
  std::vector<FaultSpec> faults;  // one is drawn by the seed; none if empty
  bool cobot = false;
  std::string frames_dir;            // annotated detection images, if set
  std::ostream* progress = nullptr;  // one line per pick
  // Called with the cell before the run starts (e.g. to attach a video recorder) and before
  // the report is final.
  std::function<void(SimCell&)> on_start;
  std::function<void()> on_finish;
  // If set: called with every frame the controller captures and what perception (the
  // controller's configuration) finds in it (e.g. for a live viewer). Detection runs once more
  // for it; the controller's own result is not touched.
  std::function<void(const Frame&, const DetectionResult&)> on_detection;
  // If set: told every frame the controller uses and every decision (run --record).
  DecisionObserver* observer = nullptr;
};

struct TrialResult {
  Report report;      // with bin_truth, meta {scene, seed, fault?} and camera warnings
  int exit_code = 0;  // 0 fulfilled, 1 not, 3 backend fault
  std::optional<FaultSpec> fault;
  FaultRecord fault_record;
  // add: the controller's perception saw the dropped brick on the table afterwards.
  bool fault_seen = false;
};

// The fault a trial of this seed gets from the list (none if the list is empty).
std::optional<FaultSpec> DrawFault(const std::vector<FaultSpec>& faults, uint64_t seed);

// The perception a simulated kit runs with: `base`, its crop from 20 cm before the cell's
// fence (the arm's rest reaches over the table there), its family narrowed to the cell's stock
// (KeepStockedFamily).
PerceptionConfig SimPerceptionConfig(PerceptionConfig base, const CellConfig& cell);

// Runs one kit. BackendError is caught: exit code 3, stop_reason "backend fault".
TrialResult RunSimTrial(const TrialSpec& spec);

}  // namespace brickkit
