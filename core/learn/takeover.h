#pragma once
// The policy a person takes over from (docs/TELEOP.md, "Taking over"): a
// prior's decoder with one latent (the prior's z = eps, or a posterior's
// sample mu + sigma eps), its decisions in one environment as the task
// runner replays them live, and what a correction records of it.
#include <Eigen/Core>
#include <atomic>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/learn/prior.h"
#include "core/tasks/task.h"
#include "core/tasks/task_runner.h"

namespace pac {

struct TakeoverPolicy {
  std::shared_ptr<const PriorPolicy> prior;
  Eigen::VectorXd z;
  // What a correction's `policy` attribute records: kind ("prior" or
  // "posterior"), checkpoint (the prior's folder), prior.pt (its weights'
  // hash), latent, and for a posterior its folder, hash and the eps index.
  nlohmann::json record;
};

// The prior in `checkpoint` with latent z (the studio's latent explorer's).
TakeoverPolicy PriorTakeoverPolicy(const std::filesystem::path& checkpoint, const Eigen::VectorXd& z);
// The prior in `checkpoint` with z = EpisodeLatent(seed, index): the latent
// `rollout --policy prior` gives environment `index` of stream `seed`.
TakeoverPolicy PriorTakeoverPolicy(const std::filesystem::path& checkpoint, std::uint64_t seed, std::int64_t index);
// The posterior in `posterior_dir` with z = mu + sigma eps, eps =
// EpisodeLatent(seed, index) (eval's pairing); its prior as the posterior's
// files name it (hash-checked by LoadTrainedPosterior).
TakeoverPolicy PosteriorTakeoverPolicy(const std::filesystem::path& posterior_dir, std::uint64_t seed, std::int64_t index);

// The intent that has the task runner (core/tasks/task_runner.h) run the
// policy live in environment `spec` and hand it to a person after
// `takeover_after` decisions (negative: only when a device moves or a
// kTakeOver comes). Its decisions are computed here from the episode's start,
// exactly as `rollout` and `eval` run the policy (the decoder's actions in
// double precision, not rounded: push-hard's outcome can turn on a float32
// rounding, docs/TELEOP.md), up to the takeover or `cancel`. Renders with
// `renderer` in the calling thread's GL context. The studio's Prior and
// Posterior sections and `teleop --takeover-at` all build it here.
TaskIntent TakeoverIntent(const TakeoverPolicy& policy, const Task& task, const EnvSpec& spec, int takeover_after,
                          Renderer& renderer, const std::atomic<bool>* cancel = nullptr);

}  // namespace pac
