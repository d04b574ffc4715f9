#pragma once
// Grasping mugs (open loop, T = 1), as the paper sets it up (docs/TASKS.md): one 128 x 128 overhead depth
// image (arm out of view), action (x, y, z, yaw) of the grasp; the arm moves
// 5 cm above, opens, descends, closes and lifts. Success (cost 0): the mug's
// centre of mass rises 10 cm and the palm never touched the mug.
#include "core/tasks/mug.h"
#include "core/tasks/task.h"

namespace pac {

// The object of a grasp environment (procedural or imported), in its mug
// frame, with its mass; imported files are decomposed once per file and scale.
MugModel GraspObjectModel(const EnvSpec& spec, double* mass_kg = nullptr);

class GraspTask : public Task {
 public:
  // With options.objects_dir, every mesh file there replaces the procedural
  // mugs (scaled by options.object_scale); throws UsageError naming a missing
  // or empty folder or an unreadable or un-mug-like file.
  explicit GraspTask(const TaskOptions& options = {});
  std::string name() const override { return "grasp"; }
  EnvSpec Sample(std::uint64_t seed, std::int64_t index) const override;
  std::unique_ptr<Environment> Make(const EnvSpec& spec, Renderer* renderer) const override;
  // Grasps the rim at one of five places spread around it, away from the handle.
  Eigen::VectorXd ExpertAction(Environment& env, int demo) const override;
  int demos_per_env() const override { return 5; }
  // (x, y, z) normalised, the yaw as (sin 2 yaw, cos 2 yaw).
  ActionCoding action_coding() const override { return {0, 3, true}; }
  nlohmann::json prior_architecture() const override;
  bool rotation_symmetric() const override { return true; }
  bool one_decision() const override { return true; }
  // The grasps' angles about the mug's axis: their circular spread and how many 45-degree sectors they hit.
  nlohmann::json DescribeSampledActions(const EnvSpec& spec, const std::vector<Eigen::VectorXd>& actions) const override;
  Viewpoint SamplesView(const EnvSpec& spec) const override;
  ScaleBar SamplesScaleBar(const EnvSpec& spec) const override;
  Viewpoint VideoView() const override;

 private:
  TaskOptions options_;
  std::vector<std::string> objects_;  // mesh files, sorted
};

}  // namespace pac
