#pragma once
// Rollouts of a prior's decoder, each with its own latent, on environments of
// one stream, spread over worker threads. Every worker owns its EGL context,
// renderer, task and copy of the decoder; work is handed out in chunks. A
// rollout is a function of its environment and latent alone and torch runs
// one thread per worker, so the results do not depend on the number of
// workers (tested). Scale beyond one machine comes from MPI over these pools.
#include <atomic>
#include <exception>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "core/pacbayes/nes.h"
#include "core/tasks/task.h"

namespace pac {

// Called on the worker's thread around each episode (an episode's video, a
// live view): `begin` after the environment is built, before its first
// decision; `end` after its last. Both get the query's index in the batch
// and the worker's renderer. With hooks, a pool of one thread runs the
// episodes in order.
struct EpisodeHooks {
  std::function<void(std::size_t query, Environment& env, Renderer& renderer)> begin, end;
};

// Episodes per worker advanced in lockstep by pools made from now on: what
// a verb's --batch said, else 16 (DefaultRolloutBatch), and 1 for a task of
// one decision (grasp: nothing to share between a batch's decisions, and
// sixteen worlds alive at once cost twice the build time;
// docs/PERFORMANCE.md has the measurements). Throws UsageError outside 1..256.
void SetDefaultRolloutBatch(int batch);
int DefaultRolloutBatch();
int DefaultRolloutBatch(const Task& task);

// Where the last Run's time went, in the workers' own CPU seconds: building
// environments, observing (rendering), deciding (the decoder, or the
// expert), acting (the controller and physics, collision queries included).
struct RolloutTimes {
  double build_s = 0, observe_s = 0, decide_s = 0, act_s = 0;
  long long decisions = 0, episodes = 0;
  nlohmann::json ToJson() const;
};

class RolloutPool {
 public:
  // `threads` 0: one per core. The environments are those of `task` (empty:
  // the task of the prior's demonstrations; another: a deployment apart
  // from the demonstrations', RequireDeployable's) with the options
  // RolloutTaskOptions chooses: those the prior's demonstrations were
  // recorded with (imported meshes, a room file), unless `given` names
  // others. Throws PriorError naming a checkpoint that does not load, or a
  // task it cannot run on.
  RolloutPool(const std::filesystem::path& prior_dir, std::uint64_t env_stream, int threads = 0, const TaskOptions& given = {},
              const std::string& task = "");
  // The scripted expert of `task` with `options`: a query's latent is empty
  // and environment i runs demo i % demos_per_env (the expert's modes in turn).
  static std::unique_ptr<RolloutPool> Expert(const std::string& task, const TaskOptions& options, std::uint64_t env_stream,
                                             int threads = 0);
  ~RolloutPool();
  RolloutPool(const RolloutPool&) = delete;
  RolloutPool& operator=(const RolloutPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()); }
  // Episodes a worker advances in lockstep, deciding for all of them with
  // one decoder call (1: one at a time). The outcomes do not depend on it
  // (the decoder's answer does not depend on its batch: PriorPolicy::ActBatch).
  int batch() const { return batch_; }
  void set_batch(int batch);
  const RolloutTimes& times() const { return times_; }
  const std::string& task() const { return task_; }            // the environments' task
  const std::string& prior_task() const { return prior_task_; }  // the prior's demonstrations' (the expert's: task())
  std::uint64_t stream() const { return stream_; }
  int latent_dim() const { return latent_dim_; }  // 0 for the expert
  bool expert() const { return prior_dir_.empty(); }
  const TaskOptions& task_options() const { return options_; }

  // The rollouts of `queries` (environment index in the pool's stream,
  // latent), in order; `progress(done, total)` is called on the calling
  // thread as they finish. With `cancel` set the unfinished ones are skipped
  // (their traces are not `finished`).
  std::vector<EpisodeTrace> Run(const std::vector<CostQuery>& queries, const std::atomic<bool>* cancel = nullptr,
                                const std::function<void(std::size_t, std::size_t)>& progress = {}, const EpisodeHooks& hooks = {});
  // Their costs: the NES trainer's cost function.
  std::vector<double> Costs(const std::vector<CostQuery>& queries, const std::atomic<bool>* cancel = nullptr,
                            const std::function<void(std::size_t, std::size_t)>& progress = {});

 private:
  struct ExpertTag {};
  RolloutPool(ExpertTag, const std::string& task, const TaskOptions& options, std::uint64_t env_stream, int threads);
  void Start(int threads);
  void Work();
  void Stop();

  std::filesystem::path prior_dir_;
  std::uint64_t stream_ = 0;
  std::string task_, prior_task_;
  TaskOptions options_;
  int latent_dim_ = 0;
  std::vector<std::thread> workers_;

  std::mutex mu_;
  std::condition_variable wake_, finished_;
  std::uint64_t job_ = 0;            // the batch generation workers are asked for
  const std::vector<CostQuery>* queries_ = nullptr;
  std::vector<EpisodeTrace>* results_ = nullptr;
  const std::atomic<bool>* cancel_ = nullptr;
  const EpisodeHooks* hooks_ = nullptr;
  std::atomic<std::size_t> next_{0}, done_{0};
  std::size_t chunk_ = 1;
  int batch_ = 0;  // Start sets the task's default
  RolloutTimes times_;  // of the last Run, summed over the workers (under mu_)
  int busy_ = 0;                     // workers still on the batch
  int ready_ = 0;                    // workers that loaded their decoder
  std::exception_ptr error_;         // a worker's failure, rethrown by Run
  bool quit_ = false;
};

// What a posterior fine-tuned with `pool` is of: its task, the prior (path
// and the hash of its weights; its demonstrations' task as prior_task where
// that is another) and the stream it trains on (NesTrainer's metadata).
nlohmann::json PosteriorMetadata(const RolloutPool& pool, const std::filesystem::path& prior_dir);

}  // namespace pac
