#pragma once
// The pipeline's report: results.json, results.md (the paper's table),
// PNG figures drawn offscreen with the studio's plotting and overlay code
// (training curves of the prior, the bound over NES epochs, prior against
// posterior samples in the test environments hardest for the prior), and an index.html that
// shows them together. It reads what the pipeline's stages wrote under
// OUT/TASK/ (prior/, posterior/ with its bound and evaluation).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/pacbayes/plan.h"
#include "core/tasks/task.h"

namespace pac {

struct ReportOptions {
  std::filesystem::path out;            // the pipeline's folder
  std::vector<std::string> tasks;       // those with a folder OUT/TASK
  std::vector<std::string> pending;     // the run's tasks not finished yet: named, not reported
  std::string preset;                   // named in the report
  std::string regime;                   // the regime's name, where the preset is one (named instead)
  int sample_envs = 3;                  // test environments with a samples figure, per task:
  int scan_envs = 50;                   // the hardest for the prior of test environments 0..scan_envs-1
  int samples = 10;                     // K prior and K posterior policies in each
  int threads = 0;                      // rollout workers for the samples (0: one per core)
  nlohmann::json settings;              // the preset's settings, for the report
};

// Writes the report and returns results.json's content. Throws
// std::runtime_error naming the file of a stage that has not finished.
nlohmann::json WriteReport(const ReportOptions& options);

// Two finished runs of one task side by side (`pacstudio compare`): in
// each test environment named, K prior and K posterior policies of each run
// (the Samples view's, with the same eps_k: policy k of one prior faces
// policy k of the other), as one 2 x 2 figure, TASK_compare_envE.png; both
// runs' NES curves on shared axes, TASK_compare_training.png; the counts,
// the runs' hashes and test figures in comparison.json. The environments
// default to `a`'s samples figures' (the hardest for its prior in its
// report's scan), so they are fixed before `b` is looked at.
struct ComparisonOptions {
  std::filesystem::path a, b;            // the runs' folders (a pipeline's OUT, with results.json)
  std::string task;                      // the task both ran; empty: the one task they share
  std::vector<std::int64_t> envs;        // test environments (stream 2); empty: a's samples figures'
  int samples = 10;                      // K policies of each kind
  int threads = 0;                       // rollout workers (0: one per core)
  std::filesystem::path out;             // created
};

// Writes the comparison and returns comparison.json's content. Throws
// InputError for runs that cannot be compared (another task's, other
// environments, a results.json of another posterior than the folder holds).
nlohmann::json WriteComparison(const ComparisonOptions& options);

// The guarantee planner's curve (GuaranteePlanPlot) as a PNG figure, drawn
// offscreen as the report's are ('pacstudio plan --figure').
void SaveGuaranteePlanFigure(const std::filesystem::path& png, const std::vector<PlanPoint>& curve, const PlanTarget& target,
                             std::optional<long long> current_n, std::optional<long long> answer_n);

}  // namespace pac
