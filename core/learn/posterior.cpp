#include "core/learn/posterior.h"

#include "core/learn/prior.h"
#include "core/learn/rollout_pool.h"
#include "core/pacbayes/bounds.h"
#include "core/pacbayes/nes.h"
#include "core/util/rng.h"

namespace pac {

TrainedPosterior LoadTrainedPosterior(const std::filesystem::path& dir, const std::string& task) {
  TrainedPosterior p;
  p.file = NesTrainer::Read(dir);
  const auto& best = p.file.at("best");
  if (best.is_null()) throw NesError("posterior " + dir.string() + "/posterior.json has no finished epoch yet");
  const auto mu = best.at("mu").get<std::vector<double>>(), lv = best.at("log_var").get<std::vector<double>>();
  p.mu = Eigen::Map<const Eigen::VectorXd>(mu.data(), static_cast<Eigen::Index>(mu.size()));
  p.log_var = Eigen::Map<const Eigen::VectorXd>(lv.data(), static_cast<Eigen::Index>(lv.size()));
  p.kl = GaussianKlToStandard(p.mu, p.log_var);
  p.n_envs = p.file.at("config").at("n_envs").get<long long>();
  const auto& meta = p.file.at("metadata");
  p.task = meta.at("task").get<std::string>();
  p.prior = meta.at("prior").get<std::string>();
  if (!task.empty() && task != p.task) throw NesError("posterior " + dir.string() + " is a " + p.task + " posterior, not " + task);
  if (HashFile(std::filesystem::path(p.prior) / "prior.pt") != meta.at("prior_hash").get<std::uint64_t>()) {
    throw NesError("posterior " + dir.string() + ": its prior " + p.prior + " has changed since fine-tuning (prior.pt's hash differs)");
  }
  return p;
}

SampleSet RollOutSamples(const TrainedPosterior& p, const EnvSpec& spec, int k, int threads, const TaskOptions& options,
                         const std::atomic<bool>* cancel) {
  RolloutPool pool(p.prior, spec.seed, threads, options);
  const Eigen::VectorXd sigma = (0.5 * p.log_var.array()).exp();
  std::vector<CostQuery> q;
  for (int i = 0; i < k; ++i) q.push_back({spec.index, EpisodeLatent(HashString("samples-view"), i, pool.latent_dim())});
  for (int i = 0; i < k; ++i) q.push_back({spec.index, p.mu + sigma.cwiseProduct(q[static_cast<std::size_t>(i)].z)});
  const auto traces = pool.Run(q, cancel);
  SampleSet set;
  if (cancel != nullptr && *cancel) return set;
  set.k = k;
  for (std::size_t i = 0; i < traces.size(); ++i) {
    SampleDraw d;
    d.posterior = i >= static_cast<std::size_t>(k);
    d.success = traces[i].success;
    d.path = traces[i].path;
    if (pool.task() == "grasp" && !traces[i].actions.empty()) d.grasp = traces[i].actions.front();
    (d.posterior ? set.posterior_successes : set.prior_successes) += d.success ? 1 : 0;
    set.draws.push_back(std::move(d));
  }
  return set;
}

}  // namespace pac
