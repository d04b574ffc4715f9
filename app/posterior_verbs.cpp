// train-posterior: PAC-Bayes fine-tuning of a prior by NES (core/pacbayes/nes.h)
// with its rollouts on the training stream through a RolloutPool; a line per
// epoch, Ctrl+C cancels, the same command resumes.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>

#include "app/mpi_job.h"
#include "app/verbs.h"
#include "core/learn/posterior.h"
#include "core/learn/prior.h"
#include "core/learn/rollout_pool.h"
#include "core/pacbayes/bounds.h"
#include "core/pacbayes/estimator.h"
#include "core/pacbayes/nes.h"
#include "core/pacbayes/paired.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"
#include "core/util/progress_line.h"
#include "core/util/rng.h"

namespace pac {
namespace {

std::atomic<bool> g_cancel{false};
void OnInterrupt(int) { g_cancel = true; }

TrainedPosterior LoadPosterior(const std::string& dir, const std::string& task) {
  try {
    return LoadTrainedPosterior(dir, task);
  } catch (const NesError& e) {
    throw UsageError(e.what());
  }
}

std::unique_ptr<RolloutPool> MakePool(const std::string& prior, std::uint64_t stream, int threads) {
  try {
    return std::make_unique<RolloutPool>(prior, stream, threads);
  } catch (const PriorError& e) {
    throw UsageError(e.what());
  }
}

}  // namespace

int RunTrainPosteriorVerb(const TrainPosteriorVerbOptions& o) {
  const std::unique_ptr<MpiJob> mpi = o.mpi ? std::make_unique<MpiJob>() : nullptr;
  const bool root = !mpi || mpi->root();
  std::unique_ptr<RolloutPool> pool;
  try {
    pool = std::make_unique<RolloutPool>(o.checkpoint, kTrainStream, o.threads);
  } catch (const PriorError& e) {
    throw UsageError(e.what());
  }
  if (!o.task.empty() && pool->task() != o.task) throw UsageError("checkpoint " + o.checkpoint + " is a " + pool->task() + " prior, not " + o.task);
  std::unique_ptr<NesTrainer> trainer;
  try {
    trainer = std::make_unique<NesTrainer>(pool->latent_dim(), o.config, o.out, PosteriorMetadata(*pool, o.checkpoint));
  } catch (const NesError& e) {
    throw UsageError(e.what());
  }
  trainer->set_saving(root);
  if (root) {
    std::fprintf(stderr, "train-posterior %s: N = %lld training environments (stream %llu), epochs %d to %d, %d rollout threads%s -> %s\n",
                 pool->task().c_str(), o.config.n_envs, static_cast<unsigned long long>(kTrainStream), trainer->epoch() + 1,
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
    if (root) std::fprintf(stderr, "epoch %3d/%d  1 - cost %.3f  KL %.3f  R %.5f  Maurer %.4f  bound estimate %.4f%s  %.0f s%s\n", e.epoch,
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

// bound --posterior: the posterior's empirical cost on its N training
// environments by the chosen estimator, in chunks written to
// DIR/bound-ESTIMATOR-M.json as they finish (a stopped job resumes after the
// last chunk), then the sample convergence and final bounds.
int RunPosteriorBoundVerb(const BoundVerbOptions& o) {
  const std::unique_ptr<MpiJob> mpi = o.mpi ? std::make_unique<MpiJob>() : nullptr;
  const bool root = !mpi || mpi->root();
  const TrainedPosterior p = LoadPosterior(o.posterior, "");
  Estimator estimator;
  try {
    estimator = ParseEstimator(o.estimator);
    if (o.samples <= 0) throw BoundError("--samples " + std::to_string(o.samples) + " must be at least 1");
    ComputeBounds(p.kl, 0.0, p.n_envs, 1, o.delta, o.delta_prime);  // the deltas' domain, before hours of rollouts
  } catch (const BoundError& e) {
    throw UsageError(std::string("bound: ") + e.what());
  }
  const EstimatorPlan plan{estimator, p.n_envs, o.samples, o.seed};
  const auto file = std::filesystem::path(o.posterior) / ("bound-" + std::string(EstimatorName(estimator)) + "-" + std::to_string(o.samples) + ".json");
  nlohmann::json state{{"estimator", EstimatorName(estimator)}, {"samples", o.samples}, {"n_envs", p.n_envs}, {"seed", o.seed},
                       {"rollouts", plan.rollouts()}, {"rollouts_done", 0}, {"cost_sum", 0.0}, {"train_stream", kTrainStream},
                       {"posterior_best_epoch", p.file.at("best_epoch")}};
  if (std::filesystem::exists(file)) {
    nlohmann::json saved;
    std::ifstream(file) >> saved;
    if (saved.value("posterior_best_epoch", -1) == state["posterior_best_epoch"] && saved.value("seed", ~0ull) == o.seed) {
      state = saved;
      if (root) std::fprintf(stderr, "bound: resuming %s after %lld of %lld rollouts\n", file.c_str(), state["rollouts_done"].get<long long>(),
                   plan.rollouts());
    }
  }
  auto pool = MakePool(p.prior, kTrainStream, o.threads);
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
    const auto costs = mpi ? mpi->Costs(queries, [&](const std::vector<CostQuery>& mine) { return pool->Costs(mine, &g_cancel, progress); }, g_cancel, any_cancel)
                           : pool->Costs(queries, &g_cancel, progress);
    if (mpi ? any_cancel.load() : g_cancel.load()) {
      line.Clear();
      if (root) std::fprintf(stderr, "cancelled: %lld rollouts are saved in %s; run the same command to resume\n", first, file.c_str());
      std::signal(SIGINT, previous);
      return 130;
    }
    double sum = 0.0;
    for (const double c : costs) sum += c;
    state["cost_sum"] = state["cost_sum"].get<double>() + sum;
    state["rollouts_done"] = last;
    if (root) WriteJsonAtomically(file, state);
  }
  line.Finish();
  std::signal(SIGINT, previous);
  const double c_hat = state["cost_sum"].get<double>() / static_cast<double>(plan.rollouts());
  BoundReport r;
  try {
    r = ComputeBounds(p.kl, c_hat, p.n_envs, plan.bound_samples(), o.delta, o.delta_prime);
  } catch (const BoundError& e) {
    throw UsageError(std::string("bound: ") + e.what());
  }
  state["result"] = {{"kl", p.kl},           {"emp_cost", c_hat},           {"bound_samples", plan.bound_samples()},
                     {"delta", o.delta},     {"delta_prime", o.delta_prime}, {"R", r.R},
                     {"maurer", r.maurer},   {"c_bar", r.c_bar},            {"c_bound", r.c_bound},
                     {"guaranteed_success", r.guaranteed_success()}};
  if (!root) return 0;
  WriteJsonAtomically(file, state);
  if (o.json) {
    std::printf("%s\n", state.dump(2).c_str());
  } else {
    std::printf("%s posterior, N = %lld, %s estimator (%lld rollouts, %lld samples): 1 - empirical cost %.4f, KL %.4f\n", p.task.c_str(),
                p.n_envs, EstimatorName(estimator), plan.rollouts(), plan.bound_samples(), 1.0 - c_hat, p.kl);
    std::printf("  c_bar %.4f, c_bound %.4f: guaranteed success %.4f with probability %.3f\n", r.c_bar, r.c_bound,
                r.guaranteed_success(), 1.0 - o.delta - o.delta_prime);
  }
  return 0;
}

// eval: the prior and the posterior on held-out environments of the test
// stream, paired (environment i's eps is the same for both: the prior's z is
// eps, the posterior's mu + sigma eps); writes DIR/results.json and the
// paper's table as DIR/results.md, with the bound if one was computed.
int RunEvalVerb(const EvalVerbOptions& o) {
  const TrainedPosterior p = LoadPosterior(o.posterior, o.task);
  const EnvRange range = ParseEnvRange(o.envs);
  auto pool = MakePool(p.prior, kTestStream, o.threads);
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
  nlohmann::json episodes{{"env", nlohmann::json::array()},           {"prior_success", nlohmann::json::array()},
                          {"posterior_success", nlohmann::json::array()}, {"prior_cost", nlohmann::json::array()},
                          {"posterior_cost", nlohmann::json::array()}};
  for (std::size_t k = 0; k < prior_traces.size(); ++k) {
    prior_ok.push_back(prior_traces[k].success);
    post_ok.push_back(post_traces[k].success);
    episodes["env"].push_back(prior_q[k].env);
    episodes["prior_success"].push_back(prior_traces[k].success);
    episodes["posterior_success"].push_back(post_traces[k].success);
    episodes["prior_cost"].push_back(prior_traces[k].cost);
    episodes["posterior_cost"].push_back(post_traces[k].cost);
  }
  const PairedComparison paired = ComparePaired(prior_ok, post_ok);
  const double prior_success = static_cast<double>(paired.both + paired.prior_only) / static_cast<double>(paired.n);
  const double posterior_success = static_cast<double>(paired.both + paired.posterior_only) / static_cast<double>(paired.n);
  nlohmann::json j{{"task", p.task}, {"posterior", o.posterior}, {"prior", p.prior}, {"n_envs", p.n_envs},
                   {"train_stream", kTrainStream}, {"test_stream", kTestStream}, {"test_envs", {range.begin, range.end}},
                   {"prior_success", prior_success}, {"posterior_success", posterior_success}, {"kl", p.kl},
                   {"paired", PairedToJson(paired)},
                   {"episodes", episodes}};
  // The guarantee, if 'bound --posterior' has finished (the independent estimator preferred, then the paper's).
  nlohmann::json bound;
  for (const auto& e : std::filesystem::directory_iterator(o.posterior)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("bound-", 0) != 0 || e.path().extension() != ".json") continue;
    nlohmann::json b;
    std::ifstream(e.path()) >> b;
    if (!b.contains("result") || b.value("posterior_best_epoch", -1) != p.file.at("best_epoch").get<int>()) continue;
    if (bound.is_null() || (b["estimator"] == "independent" && bound["estimator"] != "independent")) bound = b;
  }
  std::string guaranteed = "(run 'bound --posterior')";
  if (!bound.is_null()) {
    j["bound"] = bound;
    char g[64];
    std::snprintf(g, sizeof g, "%.3f", bound["result"]["guaranteed_success"].get<double>());
    guaranteed = g;
  }
  WriteJsonAtomically(std::filesystem::path(o.posterior) / "results.json", j);
  char row[256];
  std::snprintf(row, sizeof row, "| %s | %lld | %s | %.3f | %.3f |\n", p.task.c_str(), p.n_envs, guaranteed.c_str(), prior_success,
                posterior_success);
  const std::string table = std::string("| task | N | 1 - C_bound | prior success | posterior success |\n| --- | --- | --- | --- | --- |\n") + row +
                            "\nTest environments " + std::to_string(range.begin) + ".." + std::to_string(range.end - 1) + " of stream " +
                            std::to_string(kTestStream) + "; training environments 0.." + std::to_string(p.n_envs - 1) + " of stream " +
                            std::to_string(kTrainStream) + (bound.is_null() ? "" : "; bound by the " + bound["estimator"].get<std::string>() +
                            " estimator (" + std::to_string(bound["result"]["bound_samples"].get<long long>()) + " samples)") + ".\n";
  const std::string paired_line = PairedSentence(paired) + "\n";
  std::ofstream(std::filesystem::path(o.posterior) / "results.md") << table << "\n" << paired_line;
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("%s\n%s", table.c_str(), paired_line.c_str());
  }
  return 0;
}

// hard-envs: the Samples view's K prior and K posterior policies in each
// test environment, the environments hardest for the prior first, with the
// command that opens one in the studio.
int RunHardEnvsVerb(const HardEnvsVerbOptions& o) {
  const TrainedPosterior p = LoadPosterior(o.posterior, o.task);
  const EnvRange range = ParseEnvRange(o.envs);
  const std::int64_t n = range.end - range.begin;
  std::fprintf(stderr, "hard-envs: %s posterior %s, %d prior and %d posterior policies in each of test environments %lld..%lld of stream %llu\n",
               p.task.c_str(), o.posterior.c_str(), o.samples, o.samples, static_cast<long long>(range.begin),
               static_cast<long long>(range.end - 1), static_cast<unsigned long long>(kTestStream));
  g_cancel = false;
  const auto previous = std::signal(SIGINT, OnInterrupt);
  std::vector<EnvComparison> envs;
  ProgressLine line;
  try {
    envs = CompareEnvironments(p, kTestStream, range.begin, range.end, o.samples, o.threads, ReadPriorTaskOptions(p.prior), &g_cancel,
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
  for (const EnvComparison& e : envs) {
    prior_ok += e.prior_successes;
    post_ok += e.posterior_successes;
    rows.push_back({{"env", e.env}, {"prior_successes", e.prior_successes}, {"posterior_successes", e.posterior_successes}});
  }
  const double total = static_cast<double>(n) * o.samples;
  if (o.json) {
    std::printf("%s\n", nlohmann::json{{"task", p.task}, {"posterior", o.posterior}, {"test_stream", kTestStream},
                                       {"test_envs", {range.begin, range.end}}, {"samples", o.samples},
                                       {"prior_success", static_cast<double>(prior_ok) / total},
                                       {"posterior_success", static_cast<double>(post_ok) / total}, {"envs", rows}}.dump(2).c_str());
    return 0;
  }
  std::printf("| environment | prior successes | posterior successes |\n| --- | --- | --- |\n");
  for (std::size_t i = 0; i < envs.size() && i < static_cast<std::size_t>(o.top); ++i) {
    std::printf("| %lld | %d / %d | %d / %d |\n", static_cast<long long>(envs[i].env), envs[i].prior_successes, o.samples,
                envs[i].posterior_successes, o.samples);
  }
  std::printf("\nOver the %lld environments the prior's %d policies succeed in %.3f of their rollouts, the posterior's in %.3f.\n",
              static_cast<long long>(n), o.samples, static_cast<double>(prior_ok) / total, static_cast<double>(post_ok) / total);
  if (!envs.empty()) {
    std::printf("To see environment %lld: pacstudio gui --task %s --seed %llu --env %lld --posterior '%s'\n", static_cast<long long>(envs[0].env),
                p.task.c_str(), static_cast<unsigned long long>(kTestStream), static_cast<long long>(envs[0].env), o.posterior.c_str());
  }
  return 0;
}

}  // namespace pac
