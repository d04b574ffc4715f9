#include "core/learn/takeover.h"

#include "core/learn/posterior.h"
#include "core/util/rng.h"

namespace pac {

TakeoverPolicy PriorTakeoverPolicy(const std::filesystem::path& checkpoint, const Eigen::VectorXd& z) {
  TakeoverPolicy p;
  p.prior = std::make_shared<const PriorPolicy>(PriorPolicy::Load(checkpoint));
  if (z.size() != p.prior->arch().latent_dim) {
    throw PriorError("prior " + checkpoint.string() + " takes a latent of " + std::to_string(p.prior->arch().latent_dim) +
                     " dimensions, not " + std::to_string(z.size()));
  }
  p.z = z;
  p.record = {{"kind", "prior"},
              {"checkpoint", std::filesystem::absolute(checkpoint).string()},
              {"prior.pt", HashHex(HashFile(checkpoint / "prior.pt"))},
              {"latent", std::vector<double>(p.z.data(), p.z.data() + p.z.size())}};
  return p;
}

TakeoverPolicy PriorTakeoverPolicy(const std::filesystem::path& checkpoint, std::uint64_t seed, std::int64_t index) {
  const int dim = PriorPolicy::Load(checkpoint).arch().latent_dim;
  TakeoverPolicy p = PriorTakeoverPolicy(checkpoint, EpisodeLatent(seed, index, dim));
  p.record["eps"] = {{"seed", seed}, {"index", index}};
  return p;
}

TakeoverPolicy PosteriorTakeoverPolicy(const std::filesystem::path& posterior_dir, std::uint64_t seed, std::int64_t index) {
  const TrainedPosterior post = LoadTrainedPosterior(posterior_dir);
  TakeoverPolicy p = PriorTakeoverPolicy(post.prior, seed, index);
  p.z = post.mu + (0.5 * post.log_var.array()).exp().matrix().cwiseProduct(p.z);
  p.record["kind"] = "posterior";
  p.record["posterior"] = std::filesystem::absolute(posterior_dir).string();
  p.record["posterior_hash"] = post.hash;
  p.record["latent"] = std::vector<double>(p.z.data(), p.z.data() + p.z.size());
  return p;
}

TaskIntent TakeoverIntent(const TakeoverPolicy& policy, const Task& task, const EnvSpec& spec, int takeover_after,
                          Renderer& renderer, const std::atomic<bool>* cancel) {
  auto env = task.Make(spec, &renderer);
  int decided = 0;
  const EpisodeTrace trace = RunEpisode(
      *env,
      [&](const Observation& o) -> Eigen::VectorXd {
        ++decided;
        return policy.prior->Act(o, policy.z);
      },
      [&] { return (takeover_after >= 0 && decided >= takeover_after) || (cancel && *cancel); });
  TaskIntent in;
  in.type = TaskIntent::Type::kRunPolicy;
  in.spec = spec;
  in.decisions = trace.actions;
  in.takeover_after = takeover_after;
  in.policy = policy.record;
  return in;
}

}  // namespace pac
