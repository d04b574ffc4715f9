// train-prior: the cVAE prior on a dataset, in the foreground, with a line of
// progress per epoch; cancel with Ctrl+C and run again to resume.
#include <atomic>
#include <csignal>
#include <cstdio>

#include "app/verbs.h"
#include "core/util/log.h"
#include "core/learn/prior.h"
#include "core/render/renderer.h"
#include "core/util/error.h"
#include "core/util/progress_line.h"
#include "core/util/rng.h"
#include "datasets/hdf5_dataset.h"

#include <algorithm>
#include <cmath>

namespace pac {
namespace {

std::atomic<bool> g_cancel{false};
void OnInterrupt(int) { g_cancel = true; }

}  // namespace

int RunTrainPriorVerb(const TrainPriorVerbOptions& o) {
  const CorrectionFilter corrections = ParseCorrectionFilter(o.corrections);
  PriorTrainingConfig config = o.config;
  if (!config.init_from.empty()) {
    if (std::filesystem::weakly_canonical(config.init_from) == std::filesystem::weakly_canonical(o.out)) {
      throw UsageError("train-prior --from " + config.init_from.string() + ": fine-tuning writes a new folder; pass another --out");
    }
    if (!o.kl_anneal_given) config.kl_anneal_epochs = 0;  // the prior's lambda was ramped up already
  }
  const DemoSet demos = ReadDemoSet(o.dataset, config.seed, config.valid_fraction, corrections);
  if (demos.train.empty() && corrections == CorrectionFilter::kOnly) {
    throw UsageError("dataset " + o.dataset + " holds no corrections to train on (--corrections only)");
  }
  std::unique_ptr<PriorTrainer> trainer;
  trainer = std::make_unique<PriorTrainer>(demos, o.out, config);
  if (!o.task.empty() && trainer->arch().task != o.task) {
    throw UsageError("dataset " + o.dataset + " holds " + trainer->arch().task + " demos, not " + o.task);
  }
  Say("train-prior %s: %zu training and %zu validation samples, epochs %d to %d%s -> %s\n",
               trainer->arch().task.c_str(), trainer->train_samples(), trainer->valid_samples(), trainer->epoch() + 1,
               trainer->epochs(), config.init_from.empty() ? "" : (", fine-tuning " + config.init_from.string()).c_str(), o.out.c_str());
  g_cancel = false;
  const auto previous = std::signal(SIGINT, OnInterrupt);
  while (!trainer->done()) {
    if (!trainer->RunEpoch(&g_cancel)) {
      std::fprintf(stderr, "\ncancelled after epoch %d: run the same command again to resume\n", trainer->epoch());
      std::signal(SIGINT, previous);
      return 130;
    }
    const EpochStats& e = trainer->history().back();
    const double left = e.seconds * (trainer->epochs() - trainer->epoch());
    Say("epoch %3d/%d  reconstruction %.4f  kl %.3f  valid %.4f  %.0f samples/s  %s left\n", e.epoch,
                 trainer->epochs(), e.reconstruction, e.kl, e.valid_reconstruction, e.samples_per_second, FormatDuration(left).c_str());
  }
  std::signal(SIGINT, previous);
  const EpochStats last = trainer->history().empty() ? EpochStats{} : trainer->history().back();
  if (o.json) {
    std::printf("%s\n", nlohmann::json{{"task", trainer->arch().task}, {"out", o.out}, {"epochs", trainer->epoch()},
                                       {"reconstruction", last.reconstruction}, {"kl", last.kl},
                                       {"valid_reconstruction", last.valid_reconstruction},
                                       {"samples_per_second", last.samples_per_second},
                                       {"train_demos", demos.train.size()}, {"valid_demos", demos.valid.size()},
                                       {"corrections", CorrectionFilterName(corrections)},
                                       {"fine_tuned_from", config.init_from.empty() ? nlohmann::json() : nlohmann::json(config.init_from.string())}}.dump(2).c_str());
  } else {
    std::printf("%s: %s prior after %d epochs (validation reconstruction %.4f)\n", o.out.c_str(), trainer->arch().task.c_str(),
                trainer->epoch(), last.valid_reconstruction);
  }
  return 0;
}

}  // namespace pac

namespace pac {

int RunSamplePriorVerb(const SamplePriorVerbOptions& o) {
  const PriorPolicy prior = PriorPolicy::Load(o.checkpoint);
  const std::string task_name = prior.arch().task;
  const auto task = MakeTask(task_name, prior.task_options());  // where its demonstrations were recorded
  EglContext context;
  Renderer renderer;
  const EnvSpec spec = task->Sample(o.seed, o.env);
  auto env = task->Make(spec, &renderer);
  const Observation& ob = env->Observe();
  Rng rng(DeriveSeed(o.seed, static_cast<std::uint64_t>(o.env), HashString("sample-prior")));
  std::vector<Eigen::VectorXd> zs;
  for (int k = 0; k < o.samples; ++k) {
    Eigen::VectorXd z(prior.arch().latent_dim);
    for (Eigen::Index d = 0; d < z.size(); ++d) z[d] = rng.Normal();
    zs.push_back(z);
  }
  const std::vector<Eigen::VectorXd> actions = prior.ActBatch(std::vector<const Observation*>(zs.size(), &ob), zs);
  nlohmann::json j{{"task", task_name}, {"env", {{"seed", o.seed}, {"index", o.env}}}, {"samples", o.samples}, {"actions", nlohmann::json::array()}};
  for (const auto& a : actions) j["actions"].push_back(std::vector<double>(a.data(), a.data() + a.size()));
  j.update(task->DescribeSampledActions(spec, actions));
  std::printf("%s\n", j.dump(o.json ? 2 : -1).c_str());
  return 0;
}

}  // namespace pac
