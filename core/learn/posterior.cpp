#include "core/learn/posterior.h"

#include <algorithm>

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

std::vector<CostQuery> SampleQueries(const TrainedPosterior& p, std::int64_t index, int k) {
  const Eigen::VectorXd sigma = (0.5 * p.log_var.array()).exp();
  std::vector<CostQuery> q;
  for (int i = 0; i < k; ++i) q.push_back({index, EpisodeLatent(HashString("samples-view"), i, static_cast<int>(p.mu.size()))});
  for (int i = 0; i < k; ++i) q.push_back({index, p.mu + sigma.cwiseProduct(q[static_cast<std::size_t>(i)].z)});
  return q;
}

SampleSet RollOutSamples(const TrainedPosterior& p, const EnvSpec& spec, int k, int threads, const TaskOptions& options,
                         const std::atomic<bool>* cancel) {
  RolloutPool pool(p.prior, spec.seed, threads, options);
  const auto traces = pool.Run(SampleQueries(p, spec.index, k), cancel);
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

std::vector<EnvComparison> CompareEnvironments(const TrainedPosterior& p, std::uint64_t stream, std::int64_t begin, std::int64_t end, int k,
                                               int threads, const TaskOptions& options, const std::atomic<bool>* cancel,
                                               const std::function<void(std::size_t, std::size_t)>& progress) {
  std::vector<CostQuery> q;
  for (std::int64_t e = begin; e < end; ++e) {
    const auto mine = SampleQueries(p, e, k);
    q.insert(q.end(), mine.begin(), mine.end());
  }
  RolloutPool pool(p.prior, stream, threads, options);
  const auto traces = pool.Run(q, cancel, progress);
  if (cancel != nullptr && *cancel) return {};
  std::vector<EnvComparison> out;
  for (std::int64_t e = begin; e < end; ++e) {
    EnvComparison c{e, 0, 0};
    const std::size_t first = static_cast<std::size_t>(e - begin) * 2 * static_cast<std::size_t>(k);
    for (int i = 0; i < 2 * k; ++i) {
      if (traces[first + static_cast<std::size_t>(i)].success) ++(i < k ? c.prior_successes : c.posterior_successes);
    }
    out.push_back(c);
  }
  std::stable_sort(out.begin(), out.end(), [](const EnvComparison& a, const EnvComparison& b) {
    return a.prior_successes != b.prior_successes ? a.prior_successes < b.prior_successes : a.posterior_successes > b.posterior_successes;
  });
  return out;
}

}  // namespace pac
