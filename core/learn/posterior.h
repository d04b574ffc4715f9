#pragma once
// A trained posterior read back from its train-posterior folder, and the
// Samples view's episodes: K policies of the prior and K of the posterior
// rolled out in one environment (the studio draws them live, the reports
// save them as figures).
#include <Eigen/Core>
#include <atomic>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/pacbayes/certificate.h"
#include "core/pacbayes/nes.h"
#include "core/pacbayes/plan.h"
#include "core/tasks/task.h"

namespace pac {

struct TrainedPosterior {
  nlohmann::json file;             // posterior.json
  Eigen::VectorXd mu, log_var;     // its best epoch's
  int epoch = 0;                   // which epoch that is (1-based)
  std::string hash;                // PosteriorHash(mu, log_var): what a certificate names
  double kl = 0.0;                 // KL(N(mu, sigma^2) || N(0, I))
  long long n_envs = 0;            // N
  std::string task;                // the task it runs on (its training and test environments')
  std::string prior;               // the prior's folder it was fine-tuned from
  std::string prior_task;          // the task of the prior's demonstrations: task, or another (a shifted regime)
};

// Where a posterior's prior is: the folder it was fine-tuned from, as its
// files record it; where that is gone (the run's folder was moved or
// shipped, as docs/results' are), the folder of that name beside the
// posterior's (a pipeline's TASK/prior beside TASK/posterior). Every user
// then checks prior.pt's hash against the recorded one, so the guarantee
// stays tied to the same bytes wherever they lie.
std::filesystem::path PriorOfPosterior(const std::filesystem::path& recorded, const std::filesystem::path& posterior_dir);

// Refuses a prior whose demonstrations came from the training or the test
// stream (prior.json's dataset env_seeds): a guarantee or a test there would
// count environments the prior has seen. Throws PriorError naming the
// stream and the files.
void RequireDemosOffGuaranteeStreams(const std::filesystem::path& prior_dir);

// Throws NesError naming the folder: no posterior.json, no finished epoch,
// a posterior of another task than `task` (when not empty), a prior whose
// weights changed since fine-tuning, or one whose demonstrations came from
// the training or the test stream (RequireDemosOffGuaranteeStreams).
TrainedPosterior LoadTrainedPosterior(const std::filesystem::path& dir, const std::string& task = "");

// Whether DIR/certificate.json certifies the posterior in DIR as it is on
// disk now: its posterior hash is that of posterior.json's best epoch, its
// prior's that of the prior's prior.pt, its task options' that of the
// options (room file, meshes) now, and every bound recomputes from its
// counts. `problems` says what differs; a guarantee is shown only when `ok`.
struct CertificateCheck {
  bool ok = false;
  std::vector<std::string> problems;
  std::optional<Certificate> certificate;  // when the file parses
  std::string Summary() const;             // the problems, joined
};
CertificateCheck CheckCertificate(const std::filesystem::path& posterior_dir);

// What the guarantee planner takes from a posterior in `dir`: its KL and N;
// the empirical rates of its certificate's stated attempt where the
// certificate verifies (and its m, for the independent estimator), else,
// for a task whose cost is its failure indicator, its best NES epoch's
// training rollouts' (rates_known false otherwise, with the reason); its
// NES epochs; and the rate its fine-tuning ran at (rollouts a second,
// 0 if its history has no time). `sources` says where each value came from.
struct PosteriorPlan {
  PlanInputs inputs;
  bool rates_known = false;
  std::string why_not;  // when !rates_known
  int epochs = 50;
  double rollouts_per_second = 0.0;
  std::map<std::string, std::string> sources;  // "kl", "rates", "rate"
};
PosteriorPlan PlanInputsOf(const TrainedPosterior& posterior, const std::filesystem::path& dir);

// One sampled policy's episode.
struct SampleDraw {
  bool posterior = false;                // else the prior
  bool success = false;
  std::vector<Eigen::Vector3d> path;     // push, nav: the end effector's (base's) path
  std::optional<Eigen::VectorXd> grasp;  // grasp: the decoded grasp (x, y, z, yaw)
};

struct SampleSet {
  std::vector<SampleDraw> draws;         // K prior ones, then K posterior ones
  int k = 0, prior_successes = 0, posterior_successes = 0;
};

// The Samples view's policies in environment `index`: K prior ones
// z_k = eps_k, then K posterior ones mu + sigma eps_k (the same eps_k). The
// eps_k do not depend on the environment: policy k is the same in every one.
std::vector<CostQuery> SampleQueries(const TrainedPosterior& posterior, std::int64_t index, int k);

// Those 2 K policies in environment `spec`, on `threads` workers. Empty when cancelled.
SampleSet RollOutSamples(const TrainedPosterior& posterior, const EnvSpec& spec, int k, int threads, const TaskOptions& options,
                         const std::atomic<bool>* cancel = nullptr);

// How many of the Samples view's K prior and K posterior policies succeed in one environment.
struct EnvComparison {
  std::int64_t env = 0;
  int prior_successes = 0, posterior_successes = 0;
  std::vector<bool> prior_outcomes, posterior_outcomes;  // policy k's success here (the same policy k in every environment)
};

// Those counts for environments begin..end-1 of `stream`, rolled out on one
// pool of `threads` workers, hardest for the prior first (fewest prior
// successes, then most posterior ones, then the index): where to look in the
// Samples view. `progress(done, total)` counts rollouts. Empty when cancelled.
std::vector<EnvComparison> CompareEnvironments(const TrainedPosterior& posterior, std::uint64_t stream, std::int64_t begin, std::int64_t end,
                                               int k, int threads, const TaskOptions& options, const std::atomic<bool>* cancel = nullptr,
                                               const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace pac
