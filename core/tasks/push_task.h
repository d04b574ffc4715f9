#pragma once
// Planar box pushing (closed loop, 5 Hz), as the paper sets it up (docs/TASKS.md). Observation: the 150 x 150
// overhead depth image and the tool's x, y with a 5-step history; action: a
// relative (dx, dy) of the tool, tracked by the arm at a fixed finger height
// with the gripper 3 cm open. Success: the box's centre inside the target
// region; the cost grows with its distance from the region.
#include "core/tasks/task.h"

namespace pac {

class PushTask : public Task {
 public:
  explicit PushTask(bool hard) : hard_(hard) {}
  std::string name() const override { return hard_ ? "push-hard" : "push-easy"; }
  EnvSpec Sample(std::uint64_t seed, std::int64_t index) const override;
  std::unique_ptr<Environment> Make(const EnvSpec& spec, Renderer* renderer) const override;
  // Two strategies: push the face of the box that faces away from the target
  // at its centre (demo 0), or near a corner, turning the box as it goes (demo 1).
  Eigen::VectorXd ExpertAction(Environment& env, int demo) const override;
  int demos_per_env() const override { return 2; }
  // The cost is the distance short of the target region over 0.2 m: a near miss costs less than 1.
  bool cost_is_failure() const override { return false; }
  ActionCoding action_coding() const override { return {0, 2, false}; }  // (dx, dy), normalised
  nlohmann::json prior_architecture() const override;
  Viewpoint SamplesView(const EnvSpec& spec) const override;
  ScaleBar SamplesScaleBar(const EnvSpec& spec) const override;
  Viewpoint VideoView() const override;
  // The simulated person aims behind the box and pushes it towards the target (docs/OPERATOR.md).
  std::unique_ptr<OperatorIntent> MakeOperatorIntent() const override;

 private:
  bool hard_;
};

}  // namespace pac
