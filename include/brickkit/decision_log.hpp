// What KitController tells an observer as it runs (e.g. `brickkit run --record`): every frame
// it uses and every decision it takes, with what the decision depended on. The controller
// calls these hooks and never reads anything back; an observer must not throw.
#pragma once

#include <string>

#include "brickkit/frame.hpp"
#include "brickkit/kinematics.hpp"
#include "brickkit/order.hpp"
#include "brickkit/perception.hpp"
#include "brickkit/pick_motion.hpp"
#include "brickkit/target_choice.hpp"

namespace brickkit {

class DecisionObserver {
 public:
  virtual ~DecisionObserver() = default;
  // A frame the controller captured, and the arm's joints then. `tag` is why it was taken
  // ("perceive", "check", "bin", "bin_final", "hazard"); `detections` is what perception found
  // (null for a frame only checked for a person in the cell).
  virtual void OnFrame(const std::string& tag, const Frame& frame, const JointVector& q,
                       const DetectionResult* detections) = 0;
  // Whether the last frame showed an unknown object in the work area.
  virtual void OnHazard(bool hazard) = 0;
  // The target chosen on the last "perceive" frame (possibly none).
  virtual void OnChoice(const ChoiceInputs& inputs, const TargetChoice& choice) = 0;
  // The pick planned for the chosen target: from q_start, to the grasp at `target`, released at
  // slot `slot` (motion.bin_B).
  virtual void OnPlan(const JointVector& q_start, const PickTarget& target, int slot,
                      const PickMotionOptions& motion, const PickPlan& plan) = 0;
  // The grasp's result: the hand's answer, the finger width after it (m), and the verdict.
  virtual void OnGrasp(bool grasped, double width, bool width_ok) = 0;
  // The bin counted on the last frame.
  virtual void OnBinCount(bool final, const Order& counted) = 0;
};

}  // namespace brickkit
