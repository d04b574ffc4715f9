// train-posterior: PAC-Bayes fine-tuning of a prior by NES (core/pacbayes/nes.h)
// with its rollouts on the training stream through a RolloutPool; a line per
// epoch, Ctrl+C cancels, the same command resumes.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <limits>
#include <optional>

#include "app/mpi_job.h"
#include "app/verbs.h"
#include "core/util/log.h"
#include "core/learn/posterior.h"
#include "core/learn/prior.h"
#include "core/learn/rollout_pool.h"
#include "core/pacbayes/bounds.h"
#include "core/pacbayes/certificate.h"
#include "core/pacbayes/estimator.h"
#include "core/pacbayes/latent_share.h"
#include "core/pacbayes/nes.h"
#include "core/pacbayes/paired.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"
#include "core/util/progress_line.h"
#include "core/util/rng.h"
#include "core/util/version.h"

namespace pac {
namespace {

std::atomic<bool> g_cancel{false};
void OnInterrupt(int) { g_cancel = true; }

TrainedPosterior LoadPosterior(const std::string& dir, const std::string& task) {
  return LoadTrainedPosterior(dir, task);
}

// The posterior's rollouts: its prior on its task's environments of `stream`.
std::unique_ptr<RolloutPool> MakePool(const TrainedPosterior& p, std::uint64_t stream, int threads) {
  return std::make_unique<RolloutPool>(p.prior, stream, threads, TaskOptions{}, p.task);
}

}  // namespace

int RunTrainPosteriorVerb(const TrainPosteriorVerbOptions& o) {
  const std::unique_ptr<MpiJob> mpi = o.mpi ? std::make_unique<MpiJob>() : nullptr;
  const bool root = !mpi || mpi->root();
  std::unique_ptr<RolloutPool> pool;
  RequireDemosOffGuaranteeStreams(o.checkpoint);
  // --task: where the posterior is deployed, the prior's demonstrations' task unless it names another the prior can run on.
  if (!o.task.empty()) {
    const PriorArch arch = PriorPolicy::Load(o.checkpoint).arch();  // a checkpoint that does not load is an input error (1), named
    try {
      RequireDeployable(arch, o.task);
    } catch (const PriorError& e) {
      throw UsageError("--task " + o.task + ": checkpoint " + o.checkpoint + ": " + e.what());  // the command line's mistake (2)
    }
  }
  pool = std::make_unique<RolloutPool>(o.checkpoint, kTrainStream, o.threads, TaskOptions{}, o.task);
  std::unique_ptr<NesTrainer> trainer;
  trainer = std::make_unique<NesTrainer>(pool->latent_dim(), o.config, o.out, PosteriorMetadata(*pool, o.checkpoint));
  trainer->set_saving(root);
  if (root) {
    Say("train-posterior %s%s: N = %lld training environments (stream %llu), epochs %d to %d, %d rollout threads%s -> %s\n",
                 pool->task().c_str(), pool->prior_task() != pool->task() ? (" (a prior of " + pool->prior_task() + " demonstrations)").c_str() : "", o.config.n_envs, static_cast<unsigned long long>(kTrainStream), trainer->epoch() + 1,
                 trainer->epochs(), pool->threads(), mpi ? (" on each of " + std::to_string(mpi->size()) + " MPI ranks").c_str() : "",
                 o.out.c_str());
  }
  g_cancel = false;
  std::atomic<bool> any_cancel{false};  // with MPI: set on every rank once any rank was interrupted
  const auto previous = std::signal(SIGINT, OnInterrupt);
  ProgressLine line;
  const auto progress = [&](std::size_t done, std::size_t total) {
    if (root) line.Update(Sprintf("  epoch %d: %zu / %zu rollouts%s", trainer->epoch() + 1, done, total, mpi ? " (rank 0's share)" : ""));
  };
  const auto cost = [&](const std::vector<CostQuery>& q, const std::atomic<bool>* cancel) {
    if (!mpi) return pool->Costs(q, cancel, progress);
    return mpi->Costs(q, [&](const std::vector<CostQuery>& mine) { return pool->Costs(mine, &g_cancel, progress); }, g_cancel, any_cancel);
  };
  while (!trainer->done()) {
    const bool finished = trainer->RunEpoch(cost, mpi ? &any_cancel : &g_cancel);
    if (root) line.Clear();
    if (!finished) {
      if (root) std::fprintf(stderr, "cancelled in epoch %d: run the same command again to resume after epoch %d\n", trainer->epoch() + 1,
                   trainer->epoch());
      std::signal(SIGINT, previous);
      return 130;
    }
    const NesEpochStats& e = trainer->history().back();
    // Time left from the mean of the last few epochs (a resumed run's included).
    const auto& h = trainer->history();
    double recent = 0.0;
    const std::size_t k = std::min<std::size_t>(5, h.size());
    for (std::size_t i = h.size() - k; i < h.size(); ++i) recent += h[i].seconds / static_cast<double>(k);
    const std::string left = trainer->done() ? "" : ", " + FormatDuration(recent * (trainer->epochs() - trainer->epoch())) + " left";
    if (root) Say("epoch %3d/%d  1 - cost %.3f  KL %.3f  R %.5f  Maurer %.4f  bound estimate %.4f%s  %.0f s%s\n", e.epoch,
                 trainer->epochs(), 1.0 - e.empirical_cost, e.kl, e.R, e.maurer, e.bound_estimate(),
                 trainer->best_epoch() == e.epoch ? "  (best)" : "", e.seconds, left.c_str());
  }
  std::signal(SIGINT, previous);
  const NesEpochStats& best = trainer->history()[static_cast<std::size_t>(trainer->best_epoch() - 1)];
  if (!root) return 0;
  if (o.json) {
    std::printf("%s\n", nlohmann::json{{"task", pool->task()}, {"out", o.out}, {"epochs", trainer->epoch()},
                                       {"best_epoch", trainer->best_epoch()}, {"empirical_success", 1.0 - best.empirical_cost},
                                       {"kl", best.kl}, {"bound_estimate", best.bound_estimate()}}.dump(2).c_str());
  } else {
    std::printf("%s: %s posterior after %d epochs; best epoch %d: 1 - training cost %.3f, KL %.3f, bound estimate %.4f\n",
                o.out.c_str(), pool->task().c_str(), trainer->epoch(), trainer->best_epoch(), 1.0 - best.empirical_cost, best.kl,
                best.bound_estimate());
  }
  return 0;
}

// bound --posterior: the posterior's rollouts on its N training
// environments by the chosen estimator, counting for each its cost and
// whether it failed, in chunks written to DIR/bound-ESTIMATOR-M-seed-S.json
// as they finish (a stopped job resumes after the last chunk); then both
// bounds, added as an attempt to DIR/certificate.json.
int RunPosteriorBoundVerb(const BoundVerbOptions& o) {
  const std::unique_ptr<MpiJob> mpi = o.mpi ? std::make_unique<MpiJob>() : nullptr;
  const bool root = !mpi || mpi->root();
  const TrainedPosterior p = LoadPosterior(o.posterior, "");
  auto pool = MakePool(p, kTrainStream, o.threads);
  const bool binary = MakeTask(p.task, pool->task_options())->cost_is_failure();
  Estimator estimator;
  try {
    estimator = ParseEstimator(o.estimator);
    if (o.samples <= 0) throw BoundError("--samples " + std::to_string(o.samples) + " must be at least 1");
    ComputeGuarantees(p.kl, 0.0, 0.0, binary, p.n_envs, 1, o.delta, o.delta_prime);  // the deltas' domain, before hours of rollouts
    if (!(o.delta + o.delta_prime < 1.0)) throw BoundError("delta + delta' must be below 1 (the bound holds with probability 1 - delta - delta')");
  } catch (const BoundError& e) {
    throw UsageError(std::string("bound: ") + e.what());
  }
  const std::uint64_t seed = o.seed ? *o.seed : DefaultBoundSeed(p.hash);
  const EstimatorPlan plan{estimator, p.n_envs, o.samples, seed};
  const std::filesystem::path dir(o.posterior);
  const auto cert_file = dir / "certificate.json";
  // The certificate so far: its attempts on this posterior, or, if the
  // posterior changed since, a new one that keeps the old as superseded.
  Certificate cert;
  if (std::filesystem::exists(cert_file)) {
    try {
      cert = Certificate::Read(cert_file);
    } catch (const InputError& e) {
      throw InputError(std::string("bound: ") + e.what() + "; it is left as it is: move it away to start a new certificate");
    }
    if (cert.posterior_hash != p.hash) {
      nlohmann::json old = cert.ToJson();
      nlohmann::json superseded = old["superseded"];
      old.erase("superseded");
      superseded.push_back(old);
      cert = Certificate{};
      cert.superseded = superseded;
    }
  }
  if (cert.posterior_hash.empty()) {
    cert.task = p.task;
    cert.task_options = TaskOptionsJson(pool->task_options());
    cert.task_options_hash = HashHex(TaskOptionsHash(pool->task_options()));
    cert.prior_path = p.prior;
    cert.prior_hash = HashHex(HashFile(std::filesystem::path(p.prior) / "prior.pt"));
    cert.posterior_path = std::filesystem::absolute(dir).lexically_normal().string();
    cert.posterior_epoch = p.epoch;
    cert.posterior_hash = p.hash;
    cert.n_envs = p.n_envs;
    cert.train_stream = kTrainStream;
    cert.kl = p.kl;
    cert.costs_binary = binary;
    cert.software_version = SoftwareVersion();
    cert.created = UtcNow();
  }
  const auto same_attempt = [&](const BoundAttempt& a) {
    return a.estimator == EstimatorName(estimator) && a.samples == o.samples && a.seed == seed && a.guarantees.delta == o.delta &&
           a.guarantees.delta_prime == o.delta_prime;
  };
  const auto report = [&](const BoundAttempt& a, std::size_t index) {
    if (!root) return 0;
    const Guarantees& g = a.guarantees;
    if (o.json) {
      nlohmann::json j = a.ToJson();
      j["certificate"] = cert_file.string();
      j["attempt"] = index + 1;
      j["statement"] = cert.ToJson()["statement"];
      std::printf("%s\n", j.dump(2).c_str());
      return 0;
    }
    std::printf("%s posterior (epoch %d, %s), N = %lld, %s estimator (%lld rollouts, %lld samples, seed %llu): failure rate %.4f, mean cost %.4f, KL %.4f\n",
                p.task.c_str(), p.epoch, p.hash.c_str(), p.n_envs, a.estimator.c_str(), a.rollouts, g.samples,
                static_cast<unsigned long long>(a.seed), g.emp_failure, g.emp_cost, p.kl);
    if (g.costs_binary) {
      std::printf("  guaranteed success %.4f (1 - C_bound, C_bar %.4f), with probability %.4f; the cost is the failure indicator, so the cost bound is %.4f\n",
                  g.guaranteed_success(), g.failure.c_bar, g.probability_both(), g.cost_bound());
    } else {
      std::printf("  guaranteed success %.4f (1 - C_bound of the failure indicator, C_bar %.4f), with probability %.4f\n", g.guaranteed_success(),
                  g.failure.c_bar, g.probability_each());
      std::printf("  expected cost at most %.4f (C_bound of the cost, C_bar %.4f), with probability %.4f\n", g.cost_bound(), g.cost.c_bar,
                  g.probability_each());
      std::printf("  both hold with probability %.4f (each made with delta %g and delta' %g: the union bound)\n", g.probability_both(), g.delta_each,
                  g.delta_prime_each);
    }
    if (cert.attempts.size() > 1) {
      std::printf("  the certificate states the most conservative of its %zu attempts: guaranteed success %.4f, cost bound %.4f, probability %.4f\n",
                  cert.attempts.size(), cert.guaranteed_success(), cert.cost_bound(), cert.probability_both());
    }
    std::printf("  certificate: %s (attempt %zu of %zu)\n", cert_file.c_str(), index + 1, cert.attempts.size());
    return 0;
  };
  for (std::size_t i = 0; i < cert.attempts.size(); ++i) {
    if (same_attempt(cert.attempts[i])) {
      if (root) Say("bound: %s already holds this attempt (finished %s)\n", cert_file.c_str(), cert.attempts[i].finished.c_str());
      return report(cert.attempts[i], i);
    }
  }
  const auto file = dir / ("bound-" + std::string(EstimatorName(estimator)) + "-" + std::to_string(o.samples) + "-seed-" + std::to_string(seed) + ".json");
  nlohmann::json state{{"format", "pacstudio-bound-progress-1"}, {"estimator", EstimatorName(estimator)}, {"samples", o.samples},
                       {"n_envs", p.n_envs}, {"seed", seed}, {"rollouts", plan.rollouts()}, {"rollouts_done", 0}, {"cost_sum", 0.0},
                       {"failures", 0}, {"train_stream", kTrainStream}, {"posterior_hash", p.hash}, {"posterior_epoch", p.epoch}};
  if (std::filesystem::exists(file)) {
    nlohmann::json saved;
    try {
      std::ifstream(file) >> saved;
    } catch (const std::exception&) {
      saved = nlohmann::json::object();  // a progress file is only a cache of rollouts: start again
    }
    if (saved.value("posterior_hash", std::string()) == p.hash && saved.value("seed", ~0ull) == seed && saved.value("rollouts", -1LL) == plan.rollouts()) {
      state = saved;
      if (root) Say("bound: resuming %s after %lld of %lld rollouts\n", file.c_str(), state["rollouts_done"].get<long long>(),
                   plan.rollouts());
    }
  }
  // A chunk gives every worker of every rank some 16 rollouts between saves.
  const long long chunk = std::max<long long>(64, 16LL * pool->threads() * (mpi ? mpi->size() : 1));
  g_cancel = false;
  std::atomic<bool> any_cancel{false};
  const auto previous = std::signal(SIGINT, OnInterrupt);
  const auto t0 = std::chrono::steady_clock::now();
  const long long start = state["rollouts_done"].get<long long>();
  ProgressLine line;
  while (state["rollouts_done"].get<long long>() < plan.rollouts()) {
    const long long first = state["rollouts_done"].get<long long>(), last = std::min(plan.rollouts(), first + chunk);
    std::vector<CostQuery> queries;
    for (long long k = first; k < last; ++k) queries.push_back(plan.Query(k, p.mu, p.log_var));
    const auto progress = [&](std::size_t done, std::size_t) {
      if (!root) return;
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double rate = static_cast<double>(first - start + static_cast<long long>(done)) / std::max(1e-9, elapsed);
      const long long now_done = first + static_cast<long long>(done);
      line.Update(Sprintf("  %lld / %lld rollouts (%s estimator), %.1f per second, %s left", now_done, plan.rollouts(),
                          EstimatorName(estimator), rate,
                          FormatDuration(rate > 0.0 ? static_cast<double>(plan.rollouts() - now_done) / rate : -1.0).c_str()),
                  now_done == plan.rollouts());
    };
    // Each rollout's cost and failure indicator; one that did not finish is NaN, never a number.
    const auto local = [&](const std::vector<CostQuery>& mine) {
      std::vector<double> v;
      for (const EpisodeTrace& t : pool->Run(mine, &g_cancel, progress)) {
        v.push_back(t.finished ? t.cost : std::numeric_limits<double>::quiet_NaN());
        v.push_back(t.finished ? (t.success ? 0.0 : 1.0) : std::numeric_limits<double>::quiet_NaN());
      }
      return v;
    };
    const auto values = mpi ? mpi->Costs(queries, local, g_cancel, any_cancel, 2) : local(queries);
    if (mpi ? any_cancel.load() : g_cancel.load()) {
      line.Clear();
      if (root) std::fprintf(stderr, "cancelled: %lld rollouts are saved in %s; run the same command to resume\n", first, file.c_str());
      std::signal(SIGINT, previous);
      return 130;
    }
    RolloutCounts counts;
    try {
      for (std::size_t i = 0; i < queries.size(); ++i) counts.Add(first + static_cast<long long>(i), values[2 * i], values[2 * i + 1], binary);
    } catch (const BoundError& e) {
      std::signal(SIGINT, previous);
      throw InternalError(std::string("bound: ") + e.what());
    }
    state["cost_sum"] = state["cost_sum"].get<double>() + counts.cost_sum;
    state["failures"] = state["failures"].get<long long>() + counts.failures;
    state["rollouts_done"] = last;
    if (root) WriteJsonAtomically(file, state);
  }
  line.Finish();
  std::signal(SIGINT, previous);
  BoundAttempt a;
  a.estimator = EstimatorName(estimator);
  a.samples = o.samples;
  a.seed = seed;
  a.rollouts = plan.rollouts();
  a.failures = state["failures"].get<long long>();
  a.cost_sum = state["cost_sum"].get<double>();
  a.finished = UtcNow();
  try {
    const double n = static_cast<double>(a.rollouts);
    a.guarantees = ComputeGuarantees(p.kl, static_cast<double>(a.failures) / n, a.cost_sum / n, binary, p.n_envs, plan.bound_samples(), o.delta,
                                     o.delta_prime);
  } catch (const BoundError& e) {
    throw UsageError(std::string("bound: ") + e.what());
  }
  cert.attempts.push_back(a);
  if (root) {
    WriteJsonAtomically(cert_file, cert.ToJson());
    state["certificate"] = cert_file.string();
    WriteJsonAtomically(file, state);
  }
  return report(a, cert.attempts.size() - 1);
}

namespace {

// The guarantee a verb may show for the posterior in `dir`: the
// certificate's statement if it certifies the posterior on disk, else why
// not (and no number).
nlohmann::json GuaranteeJson(const std::filesystem::path& dir) {
  const CertificateCheck check = CheckCertificate(dir);
  if (!check.ok) return {{"verified", false}, {"problems", check.problems}};
  const Certificate& c = *check.certificate;
  const BoundAttempt& a = c.attempts[static_cast<std::size_t>(c.stated())];
  return {{"verified", true},
          {"certificate", (dir / "certificate.json").string()},
          {"guaranteed_success", c.guaranteed_success()},
          {"cost_bound", c.cost_bound()},
          {"probability_both", c.probability_both()},
          {"costs_binary", c.costs_binary},
          {"attempts", c.attempts.size()},
          {"estimator", a.estimator},
          {"bound_samples", a.guarantees.samples},
          {"delta", a.guarantees.delta},
          {"delta_prime", a.guarantees.delta_prime},
          {"emp_failure", a.guarantees.emp_failure},
          {"emp_cost", a.guarantees.emp_cost}};
}

}  // namespace

int RunVerifyVerb(const VerifyVerbOptions& o) {
  const CertificateCheck check = CheckCertificate(o.posterior);
  if (o.json) {
    nlohmann::json j{{"posterior", o.posterior}, {"verified", check.ok}, {"problems", check.problems}};
    if (check.certificate) j["certificate"] = check.certificate->ToJson();
    std::printf("%s\n", j.dump(2).c_str());
  } else if (check.ok) {
    const Certificate& c = *check.certificate;
    std::printf("%s/certificate.json verifies: the %s posterior of epoch %d (%s), its prior (%s) and its task options (%s) are the files on disk, and "
                "the bounds of its %zu attempt%s recompute from their counts.\n",
                o.posterior.c_str(), c.task.c_str(), c.posterior_epoch, c.posterior_hash.c_str(), c.prior_hash.c_str(), c.task_options_hash.c_str(),
                c.attempts.size(), c.attempts.size() == 1 ? "" : "s");
    std::printf("guaranteed success %.4f, expected cost at most %.4f, both with probability %.4f (N = %lld training environments of stream %llu)\n",
                c.guaranteed_success(), c.cost_bound(), c.probability_both(), c.n_envs, static_cast<unsigned long long>(c.train_stream));
  } else {
    std::fprintf(stderr, "pacstudio: verify: %s does not verify:\n", o.posterior.c_str());
    for (const auto& p : check.problems) std::fprintf(stderr, "  - %s\n", p.c_str());
  }
  return check.ok ? 0 : 1;
}

// eval: the prior and the posterior on held-out environments of the test
// stream, paired (environment i's eps is the same for both: the prior's z is
// eps, the posterior's mu + sigma eps); writes DIR/results.json and the
// paper's table as DIR/results.md, with the guarantee of a certificate that
// verifies against the files (else the reason, and no guarantee).
int RunEvalVerb(const EvalVerbOptions& o) {
  const TrainedPosterior p = LoadPosterior(o.posterior, o.task);
  const EnvRange range = ParseEnvRange(o.envs);
  auto pool = MakePool(p, kTestStream, o.threads);
  std::vector<CostQuery> prior_q, post_q;
  for (std::int64_t i = range.begin; i < range.end; ++i) {
    const Eigen::VectorXd eps = EpisodeLatent(kTestStream, i, static_cast<int>(p.mu.size()));
    prior_q.push_back({i, eps});
    post_q.push_back({i, p.mu + (0.5 * p.log_var.array()).exp().matrix().cwiseProduct(eps)});
  }
  ProgressLine line;
  const auto run = [&](const std::vector<CostQuery>& q, const char* what) {
    const auto t0 = std::chrono::steady_clock::now();
    auto traces = pool->Run(q, nullptr, [&](std::size_t done, std::size_t total) {
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const std::string left =
          done > 0 && done < total ? ", " + FormatDuration(elapsed / static_cast<double>(done) * static_cast<double>(total - done)) + " left" : "";
      line.Update(Sprintf("  %s: %zu / %zu test environments%s", what, done, total, left.c_str()), done == total);
    });
    line.Finish();
    return traces;
  };
  const auto prior_traces = run(prior_q, "prior"), post_traces = run(post_q, "posterior");
  // Every environment's outcome for both, so a user can find where they differ (and open it in the Samples view).
  std::vector<bool> prior_ok, post_ok;
  double prior_cost = 0.0, post_cost = 0.0;
  nlohmann::json episodes{{"env", nlohmann::json::array()},           {"prior_success", nlohmann::json::array()},
                          {"posterior_success", nlohmann::json::array()}, {"prior_cost", nlohmann::json::array()},
                          {"posterior_cost", nlohmann::json::array()}};
  for (std::size_t k = 0; k < prior_traces.size(); ++k) {
    prior_ok.push_back(prior_traces[k].success);
    post_ok.push_back(post_traces[k].success);
    prior_cost += prior_traces[k].cost;
    post_cost += post_traces[k].cost;
    episodes["env"].push_back(prior_q[k].env);
    episodes["prior_success"].push_back(prior_traces[k].success);
    episodes["posterior_success"].push_back(post_traces[k].success);
    episodes["prior_cost"].push_back(prior_traces[k].cost);
    episodes["posterior_cost"].push_back(post_traces[k].cost);
  }
  const PairedComparison paired = ComparePaired(prior_ok, post_ok);
  const double n = static_cast<double>(paired.n);
  const double prior_success = static_cast<double>(paired.both + paired.prior_only) / n;
  const double posterior_success = static_cast<double>(paired.both + paired.posterior_only) / n;
  prior_cost /= n;
  post_cost /= n;
  const nlohmann::json guarantee = GuaranteeJson(o.posterior);
  const bool verified = guarantee.at("verified").get<bool>();
  nlohmann::json j{{"task", p.task}, {"posterior", o.posterior}, {"prior", p.prior}, {"n_envs", p.n_envs},
                   {"posterior_epoch", p.epoch}, {"posterior_hash", p.hash},
                   {"train_stream", kTrainStream}, {"test_stream", kTestStream}, {"test_envs", {range.begin, range.end}},
                   {"test_size", range.end - range.begin},
                   {"prior_success", prior_success}, {"posterior_success", posterior_success},
                   {"prior_mean_cost", prior_cost}, {"posterior_mean_cost", post_cost}, {"kl", p.kl},
                   {"guarantee", guarantee},
                   {"paired", PairedToJson(paired)},
                   {"episodes", episodes}};
  if (verified) j["guarantee_holds_on_test"] = guarantee.at("guaranteed_success").get<double>() <= posterior_success;
  WriteJsonAtomically(std::filesystem::path(o.posterior) / "results.json", j);
  const auto fixed = [](double v) { return Sprintf("%.3f", v); };
  const std::string g = verified ? fixed(guarantee["guaranteed_success"].get<double>()) : "-";
  const std::string cb = verified ? fixed(guarantee["cost_bound"].get<double>()) : "-";
  const std::string table =
      "| task | N | guaranteed success (1 - C_bound of failures) | cost bound (C_bound of costs) | prior success | posterior success | prior mean cost | "
      "posterior mean cost | test environments |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n" +
      Sprintf("| %s | %lld | %s | %s | %.3f | %.3f | %.3f | %.3f | %lld |\n", p.task.c_str(), p.n_envs, g.c_str(), cb.c_str(), prior_success,
              posterior_success, prior_cost, post_cost, static_cast<long long>(range.end - range.begin)) +
      "\nTest environments " + std::to_string(range.begin) + ".." + std::to_string(range.end - 1) + " of stream " + std::to_string(kTestStream) +
      "; training environments 0.." + std::to_string(p.n_envs - 1) + " of stream " + std::to_string(kTrainStream) + "; the posterior of epoch " +
      std::to_string(p.epoch) + " (" + p.hash + ")" +
      (verified ? Sprintf("; the certificate's bounds (%s estimator, %lld samples) hold together with probability %.3f", guarantee["estimator"].get<std::string>().c_str(),
                          guarantee["bound_samples"].get<long long>(), guarantee["probability_both"].get<double>())
                : "") +
      ".\n";
  std::string note;
  if (!verified) {
    note = "No guarantee is shown: ";
    for (const auto& q : guarantee["problems"]) note += q.get<std::string>() + "; ";
    note.resize(note.size() - 2);
    note += ".\n";
  }
  const std::string paired_line = PairedSentence(paired) + "\n";
  WriteTextAtomically(std::filesystem::path(o.posterior) / "results.md", table + "\n" + paired_line + (note.empty() ? "" : "\n" + note));
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("%s\n%s", table.c_str(), paired_line.c_str());
    if (!note.empty()) Say("eval: %s", note.c_str());
  }
  return 0;
}

// hard-envs: the Samples view's K prior and K posterior policies in each
// environment, the environments hardest for the prior first, with the
// command that opens one in the studio; and, policy by policy, how much of
// success is the latent's (LatentShare).
int RunHardEnvsVerb(const HardEnvsVerbOptions& o) {
  const TrainedPosterior p = LoadPosterior(o.posterior, o.task);
  const EnvRange range = ParseEnvRange(o.envs);
  const std::int64_t n = range.end - range.begin;
  const std::string where = StreamName(o.stream) + " environments";
  Say("hard-envs: %s posterior %s, %d prior and %d posterior policies in each of %s %lld..%lld (stream %llu)\n", p.task.c_str(),
      o.posterior.c_str(), o.samples, o.samples, where.c_str(), static_cast<long long>(range.begin), static_cast<long long>(range.end - 1),
      static_cast<unsigned long long>(o.stream));
  g_cancel = false;
  const auto previous = std::signal(SIGINT, OnInterrupt);
  std::vector<EnvComparison> envs;
  ProgressLine line;
  try {
    envs = CompareEnvironments(p, o.stream, range.begin, range.end, o.samples, o.threads, ReadPriorTaskOptions(p.prior), &g_cancel,
                               [&](std::size_t done, std::size_t total) { line.Update(Sprintf("  %zu / %zu rollouts", done, total), done == total); });
  } catch (const PriorError& e) {
    line.Clear();
    std::signal(SIGINT, previous);
    throw UsageError(e.what());
  }
  std::signal(SIGINT, previous);
  line.Finish();
  if (g_cancel) {
    std::fprintf(stderr, "cancelled before the scan finished (a scan is not saved)\n");
    return 130;
  }
  long long prior_ok = 0, post_ok = 0;
  nlohmann::json rows = nlohmann::json::array();
  std::vector<std::vector<bool>> prior_outcomes, post_outcomes;
  for (const EnvComparison& e : envs) {
    prior_ok += e.prior_successes;
    post_ok += e.posterior_successes;
    rows.push_back({{"env", e.env}, {"prior_successes", e.prior_successes}, {"posterior_successes", e.posterior_successes},
                    {"prior_outcomes", e.prior_outcomes}, {"posterior_outcomes", e.posterior_outcomes}});
    prior_outcomes.push_back(e.prior_outcomes);
    post_outcomes.push_back(e.posterior_outcomes);
  }
  // Policy k is the same latent in every environment, so the counts by policy say whether some latents
  // succeed in more environments than others beyond chance (K >= 2 and a scan of at least one environment).
  std::optional<LatentShare> prior_share, post_share;
  if (o.samples >= 2 && !envs.empty()) {
    prior_share = MeasureLatentShare(prior_outcomes);
    post_share = MeasureLatentShare(post_outcomes);
  }
  const double total = static_cast<double>(n) * o.samples;
  if (o.json) {
    nlohmann::json j{{"task", p.task},
                     {"posterior", o.posterior},
                     {"stream", o.stream},
                     {"environments", {range.begin, range.end}},
                     {"samples", o.samples},
                     {"prior_success", static_cast<double>(prior_ok) / total},
                     {"posterior_success", static_cast<double>(post_ok) / total},
                     {"envs", rows}};
    if (prior_share) j["latent_share"] = {{"prior", prior_share->ToJson()}, {"posterior", post_share->ToJson()}};
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("| environment | prior successes | posterior successes |\n| --- | --- | --- |\n");
  for (std::size_t i = 0; i < envs.size() && i < static_cast<std::size_t>(o.top); ++i) {
    std::printf("| %lld | %d / %d | %d / %d |\n", static_cast<long long>(envs[i].env), envs[i].prior_successes, o.samples,
                envs[i].posterior_successes, o.samples);
  }
  std::printf("\nOver the %lld %s the prior's %d policies succeed in %.3f of their rollouts, the posterior's in %.3f.\n",
              static_cast<long long>(n), where.c_str(), o.samples, static_cast<double>(prior_ok) / total, static_cast<double>(post_ok) / total);
  const auto say_share = [&](const char* whose, const LatentShare& s) {
    const auto [lo, hi] = std::minmax_element(s.successes.begin(), s.successes.end());
    const std::string counts = *lo == *hi ? "all succeed in " + std::to_string(*lo) : "succeed in " + std::to_string(*lo) + " to " + std::to_string(*hi);
    std::printf("The %s's %d policies, each one latent in every environment, %s of the %lld; their spread is %.2f times "
                "what chance alone would give if the environment decided (permutation p = %.3g).\n",
                whose, s.policies, counts.c_str(), s.environments, s.ratio, s.p_value);
  };
  if (prior_share) {
    say_share("prior", *prior_share);
    say_share("posterior", *post_share);
  }
  if (!envs.empty()) {
    std::printf("To see environment %lld: pacstudio gui --task %s --seed %llu --env %lld --posterior '%s'\n", static_cast<long long>(envs[0].env),
                p.task.c_str(), static_cast<unsigned long long>(o.stream), static_cast<long long>(envs[0].env), o.posterior.c_str());
  }
  return 0;
}

}  // namespace pac
