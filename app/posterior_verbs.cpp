// train-posterior: PAC-Bayes fine-tuning of a prior by NES (core/pacbayes/nes.h)
// with its rollouts on the training stream through a RolloutPool; a line per
// epoch, Ctrl+C cancels, the same command resumes.
#include <atomic>
#include <csignal>
#include <cstdio>

#include "app/verbs.h"
#include "core/learn/prior.h"
#include "core/learn/rollout_pool.h"
#include "core/pacbayes/nes.h"
#include "core/util/error.h"
#include "core/util/rng.h"

namespace pac {
namespace {

std::atomic<bool> g_cancel{false};
void OnInterrupt(int) { g_cancel = true; }

}  // namespace

// What a posterior is of: its task, the prior (path and content hash) and the stream it trained on.
nlohmann::json PosteriorMetadata(const RolloutPool& pool, const std::filesystem::path& prior_dir) {
  return {{"task", pool.task()},
          {"prior", std::filesystem::absolute(prior_dir).lexically_normal().string()},
          {"prior_hash", HashFile(prior_dir / "prior.pt")},
          {"latent_dim", pool.latent_dim()},
          {"train_stream", pool.stream()}};
}

int RunTrainPosteriorVerb(const TrainPosteriorVerbOptions& o) {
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
  std::fprintf(stderr, "train-posterior %s: N = %lld training environments (stream %llu), epochs %d to %d, %d rollout threads -> %s\n",
               pool->task().c_str(), o.config.n_envs, static_cast<unsigned long long>(kTrainStream), trainer->epoch() + 1,
               trainer->epochs(), pool->threads(), o.out.c_str());
  g_cancel = false;
  const auto previous = std::signal(SIGINT, OnInterrupt);
  const auto cost = [&](const std::vector<CostQuery>& q, const std::atomic<bool>* cancel) {
    return pool->Costs(q, cancel, [&](std::size_t done, std::size_t total) {
      std::fprintf(stderr, "\r  epoch %d: %zu / %zu rollouts", trainer->epoch() + 1, done, total);
    });
  };
  while (!trainer->done()) {
    if (!trainer->RunEpoch(cost, &g_cancel)) {
      std::fprintf(stderr, "\ncancelled in epoch %d: run the same command again to resume after epoch %d\n", trainer->epoch() + 1,
                   trainer->epoch());
      std::signal(SIGINT, previous);
      return 130;
    }
    const NesEpochStats& e = trainer->history().back();
    std::fprintf(stderr, "\repoch %3d/%d  success %.3f  KL %.3f  R %.5f  Maurer %.4f  bound estimate %.4f%s  %.0f s\n", e.epoch,
                 trainer->epochs(), 1.0 - e.empirical_cost, e.kl, e.R, e.maurer, e.bound_estimate(),
                 trainer->best_epoch() == e.epoch ? "  (best)" : "", e.seconds);
  }
  std::signal(SIGINT, previous);
  const NesEpochStats& best = trainer->history()[static_cast<std::size_t>(trainer->best_epoch() - 1)];
  if (o.json) {
    std::printf("%s\n", nlohmann::json{{"task", pool->task()}, {"out", o.out}, {"epochs", trainer->epoch()},
                                       {"best_epoch", trainer->best_epoch()}, {"empirical_success", 1.0 - best.empirical_cost},
                                       {"kl", best.kl}, {"bound_estimate", best.bound_estimate()}}.dump(2).c_str());
  } else {
    std::printf("%s: %s posterior after %d epochs; best epoch %d: training success %.3f, KL %.3f, bound estimate %.4f\n",
                o.out.c_str(), pool->task().c_str(), trainer->epoch(), trainer->best_epoch(), 1.0 - best.empirical_cost, best.kl,
                best.bound_estimate());
  }
  return 0;
}

}  // namespace pac
