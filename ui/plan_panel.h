#pragma once
// The Guarantee planner section (GUI thread): for the Posterior section's
// folder, or for values the user assumes, the training environments N that
// reach a target guarantee (success, or a cost bound), the rollouts and
// time that costs at the posterior's measured rate (or over R MPI ranks),
// or that no N reaches it and the best there is; and the curve of the bound
// against N with the posterior's own N and the answer marked. The
// arithmetic is core/pacbayes/plan.h's, the same as 'pacstudio plan'; it
// takes microseconds, so it runs on the GUI thread, and the posterior's
// files are read again only when they change.
#include <filesystem>
#include <optional>
#include <string>

#include "core/learn/posterior.h"
#include "core/pacbayes/plan.h"
#include "ui/file_watch.h"

namespace pac {

class PlanPanel {
 public:
  // `target` > 0: open at start with that guaranteed-success target.
  explicit PlanPanel(double target = 0.0);
  bool open_at_start() const { return open_at_start_; }
  // `posterior_folder`: the Posterior section's folder (may not hold one yet).
  void Draw(const std::string& posterior_folder);

 private:
  void Reload(const std::filesystem::path& folder);

  bool open_at_start_ = false;
  int scroll_frames_ = 0;      // frames left to scroll the section to this panel (opened at start)
  bool cost_target_ = false;   // else a success target
  float target_ = 0.9f;
  bool assumed_ = false;       // the user's values instead of the posterior's
  float kl_ = 2.0f, emp_failure_ = 0.05f, emp_cost_ = 0.05f;
  bool binary_ = true;
  int samples_ = 50, epochs_ = 50, ranks_ = 1;
  float rate_ = 20.0f;         // rollouts per second, assumed
  // The posterior's values, as PlanInputsOf read them.
  std::string folder_;
  FileWatch posterior_watch_, certificate_watch_;
  std::optional<TrainedPosterior> posterior_;
  std::optional<PosteriorPlan> from_;
  std::string load_problem_;
  std::string logged_;  // the last answer written to the log
};

}  // namespace pac
