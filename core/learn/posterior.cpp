#include "core/learn/posterior.h"

#include <algorithm>
#include <fstream>

#include "core/learn/prior.h"
#include "core/learn/rollout_pool.h"
#include "core/pacbayes/bounds.h"
#include "core/pacbayes/nes.h"
#include "core/util/rng.h"

namespace pac {

void RequireDemosOffGuaranteeStreams(const std::filesystem::path& dir) {
  const auto file = dir / "prior.json";
  nlohmann::json meta;
  try {
    std::ifstream in(file);
    if (!in) throw PriorError("checkpoint " + file.string() + ": cannot be read (train one with 'pacstudio train-prior')");
    in >> meta;
  } catch (const nlohmann::json::exception& e) {
    throw PriorError("checkpoint " + file.string() + " does not parse: " + e.what());
  }
  const auto& dataset = meta.value("dataset", nlohmann::json::object());
  for (const std::uint64_t s : dataset.value("env_seeds", std::vector<std::uint64_t>{})) {
    if (s == kTrainStream || s == kTestStream) {
      throw PriorError("prior " + dir.string() + " was trained on demonstrations from the " + StreamName(s) + " stream (stream " +
                       std::to_string(s) + ", dataset " + dataset.value("path", std::string("?")) +
                       "): a guarantee or a test there would count environments it has seen; record demonstrations on stream 0");
    }
  }
}

TrainedPosterior LoadTrainedPosterior(const std::filesystem::path& dir, const std::string& task) {
  TrainedPosterior p;
  p.file = NesTrainer::Read(dir);
  const auto& best = p.file.at("best");
  if (best.is_null()) throw NesError("posterior " + dir.string() + "/posterior.json has no finished epoch yet");
  const auto mu = best.at("mu").get<std::vector<double>>(), lv = best.at("log_var").get<std::vector<double>>();
  p.mu = Eigen::Map<const Eigen::VectorXd>(mu.data(), static_cast<Eigen::Index>(mu.size()));
  p.log_var = Eigen::Map<const Eigen::VectorXd>(lv.data(), static_cast<Eigen::Index>(lv.size()));
  p.epoch = p.file.at("best_epoch").get<int>();
  p.hash = PosteriorHash(p.mu, p.log_var);
  p.kl = GaussianKlToStandard(p.mu, p.log_var);
  p.n_envs = p.file.at("config").at("n_envs").get<long long>();
  // NesTrainer::Read checks the fields every posterior has; the metadata is
  // what the product wrote beside them, so a hand-edited key of the wrong
  // kind is refused here, naming the file and the key.
  std::string prior_hash;
  try {
    const nlohmann::json meta = WithHexPriorHash(p.file.at("metadata"));
    p.task = meta.at("task").get<std::string>();
    p.prior_task = meta.value("prior_task", p.task);
    p.prior = meta.at("prior").get<std::string>();
    prior_hash = meta.at("prior_hash").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    throw NesError("posterior " + (dir / "posterior.json").string() +
                   ": its metadata must name the task, the prior and prior_hash as strings (" + e.what() + ")");
  }
  p.prior = PriorOfPosterior(p.prior, dir).string();
  if (!task.empty() && task != p.task) throw UsageError("posterior " + dir.string() + " is a " + p.task + " posterior, not " + task);
  if (HashHex(HashFile(std::filesystem::path(p.prior) / "prior.pt")) != prior_hash) {
    throw NesError("posterior " + dir.string() + ": its prior " + p.prior + " has changed since fine-tuning (prior.pt's hash differs)");
  }
  try {
    RequireDemosOffGuaranteeStreams(p.prior);
  } catch (const PriorError& e) {
    throw NesError("posterior " + dir.string() + ": " + e.what());
  }
  return p;
}

std::filesystem::path PriorOfPosterior(const std::filesystem::path& recorded, const std::filesystem::path& posterior_dir) {
  if (std::filesystem::exists(recorded / "prior.pt")) return recorded;
  const std::filesystem::path sibling = std::filesystem::absolute(posterior_dir).lexically_normal().parent_path() / recorded.filename();
  if (!recorded.filename().empty() && std::filesystem::exists(sibling / "prior.pt")) return sibling;
  return recorded;
}

std::string CertificateCheck::Summary() const {
  std::string s;
  for (const auto& p : problems) s += (s.empty() ? "" : "; ") + p;
  return s;
}

CertificateCheck CheckCertificate(const std::filesystem::path& dir) {
  CertificateCheck check;
  const auto file = dir / "certificate.json";
  if (!std::filesystem::exists(file)) {
    check.problems.push_back("no certificate (" + file.string() + "): run 'pacstudio bound --posterior " + dir.string() + " --samples M'");
    return check;
  }
  try {
    check.certificate = Certificate::Read(file);
  } catch (const InputError& e) {
    check.problems.push_back(e.what());
    return check;
  }
  const Certificate& c = *check.certificate;
  if (c.attempts.empty()) check.problems.push_back("certificate " + file.string() + " holds no finished bound");
  // The posterior as posterior.json holds it now.
  try {
    const nlohmann::json post = NesTrainer::Read(dir);
    const auto& best = post.at("best");
    if (best.is_null()) {
      check.problems.push_back("posterior.json has no finished epoch");
    } else {
      const auto mu = best.at("mu").get<std::vector<double>>(), lv = best.at("log_var").get<std::vector<double>>();
      const std::string now = PosteriorHash(Eigen::Map<const Eigen::VectorXd>(mu.data(), static_cast<Eigen::Index>(mu.size())),
                                            Eigen::Map<const Eigen::VectorXd>(lv.data(), static_cast<Eigen::Index>(lv.size())));
      const int epoch = post.at("best_epoch").get<int>();
      if (now != c.posterior_hash) {
        check.problems.push_back("the posterior's hash differs: the certificate is of epoch " + std::to_string(c.posterior_epoch) + " (" +
                                 c.posterior_hash + "), posterior.json's best epoch is now " + std::to_string(epoch) + " (" + now + ")");
      }
      const std::string prior = post.at("metadata").at("prior").get<std::string>();
      // Compared where they lie now (a moved folder's prior resolves beside it, posterior.json's and the certificate's alike).
      if (PriorOfPosterior(prior, dir).lexically_normal() != PriorOfPosterior(c.prior_path, dir).lexically_normal()) {
        check.problems.push_back("the posterior was fine-tuned from " + prior + ", the certificate names the prior " + c.prior_path);
      }
    }
  } catch (const std::exception& e) {
    check.problems.push_back(std::string("the posterior cannot be read: ") + e.what());
  }
  const std::filesystem::path prior_dir = PriorOfPosterior(c.prior_path, dir);
  const std::string prior_now = HashHex(HashFile(prior_dir / "prior.pt"));
  if (prior_now != c.prior_hash) {
    check.problems.push_back("the prior's hash differs: " + (prior_dir / "prior.pt").string() + " is " + prior_now + ", the certificate's " + c.prior_hash);
  }
  const std::string options_now = HashHex(TaskOptionsHash(TaskOptionsFromJson(c.task_options)));
  if (options_now != c.task_options_hash) {
    check.problems.push_back("the task options' hash differs (a room or mesh file changed): " + options_now + ", the certificate's " +
                             c.task_options_hash);
  }
  for (const auto& p : Recompute(c)) check.problems.push_back("does not recompute: " + p);
  check.ok = check.problems.empty();
  return check;
}

PosteriorPlan PlanInputsOf(const TrainedPosterior& p, const std::filesystem::path& dir) {
  PosteriorPlan plan;
  plan.inputs.kl = p.kl;
  plan.sources["kl"] = "from the posterior's epoch " + std::to_string(p.epoch);
  plan.inputs.costs_binary = MakeTask(p.task, ReadPriorTaskOptions(p.prior))->cost_is_failure();
  plan.epochs = NesConfig::FromJson(p.file.at("config")).epochs;
  const auto history = NesTrainer::History(p.file);
  const CertificateCheck check = CheckCertificate(dir);
  if (check.ok) {
    const BoundAttempt& a = check.certificate->attempts[static_cast<std::size_t>(check.certificate->stated())];
    plan.inputs.emp_failure = a.guarantees.emp_failure;
    plan.inputs.emp_cost = a.guarantees.emp_cost;
    plan.inputs.delta = a.guarantees.delta;
    plan.inputs.delta_prime = a.guarantees.delta_prime;
    if (a.estimator == "independent") plan.inputs.samples_per_env = a.samples;
    plan.rates_known = true;
    plan.sources["rates"] = "from its certificate's " + std::to_string(a.rollouts) + " rollouts (" + a.estimator + " estimator)";
  } else if (plan.inputs.costs_binary && p.epoch >= 1 && static_cast<std::size_t>(p.epoch) <= history.size()) {
    plan.inputs.emp_failure = plan.inputs.emp_cost = history[static_cast<std::size_t>(p.epoch - 1)].empirical_cost;
    plan.rates_known = true;
    plan.sources["rates"] = "from its best NES epoch's " + std::to_string(2 * p.n_envs) + " training rollouts (no certificate verifies)";
  } else {
    plan.why_not = "no certificate verifies (" + check.Summary() + ") and a " + p.task + " cost is not its failure indicator";
  }
  double seconds = 0.0;
  for (const auto& e : history) seconds += e.seconds;
  if (seconds > 0.0) {
    plan.rollouts_per_second = static_cast<double>(history.size()) * 2.0 * static_cast<double>(p.n_envs) / seconds;
    plan.sources["rate"] = "from its fine-tuning's " + std::to_string(history.size()) + " epochs";
  }
  return plan;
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
  RolloutPool pool(p.prior, spec.seed, threads, options, p.task);
  const auto traces = pool.Run(SampleQueries(p, spec.index, k), cancel);
  SampleSet set;
  if (cancel != nullptr && *cancel) return set;
  const bool one_decision = MakeTask(pool.task(), pool.task_options())->one_decision();
  set.k = k;
  for (std::size_t i = 0; i < traces.size(); ++i) {
    SampleDraw d;
    d.posterior = i >= static_cast<std::size_t>(k);
    d.success = traces[i].success;
    d.path = traces[i].path;
    if (one_decision && !traces[i].actions.empty()) d.grasp = traces[i].actions.front();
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
  RolloutPool pool(p.prior, stream, threads, options, p.task);
  const auto traces = pool.Run(q, cancel, progress);
  if (cancel != nullptr && *cancel) return {};
  std::vector<EnvComparison> out;
  for (std::int64_t e = begin; e < end; ++e) {
    EnvComparison c{e, 0, 0, {}, {}};
    const std::size_t first = static_cast<std::size_t>(e - begin) * 2 * static_cast<std::size_t>(k);
    for (int i = 0; i < 2 * k; ++i) {
      const bool won = traces[first + static_cast<std::size_t>(i)].success;
      (i < k ? c.prior_outcomes : c.posterior_outcomes).push_back(won);
      if (won) ++(i < k ? c.prior_successes : c.posterior_successes);
    }
    out.push_back(c);
  }
  std::stable_sort(out.begin(), out.end(), [](const EnvComparison& a, const EnvComparison& b) {
    return a.prior_successes != b.prior_successes ? a.prior_successes < b.prior_successes : a.posterior_successes > b.posterior_successes;
  });
  return out;
}

}  // namespace pac
