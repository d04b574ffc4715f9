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

class RolloutPool {
 public:
  // `threads` 0: one per core. The environments are the task's with
  // `options` (imported meshes, a room file), by default the ones the prior's
  // demonstrations were recorded with. Throws PriorError naming a checkpoint that does not load.
  RolloutPool(const std::filesystem::path& prior_dir, std::uint64_t env_stream, int threads = 0,
              const std::optional<TaskOptions>& options = std::nullopt);
  ~RolloutPool();
  RolloutPool(const RolloutPool&) = delete;
  RolloutPool& operator=(const RolloutPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()); }
  const std::string& task() const { return task_; }
  std::uint64_t stream() const { return stream_; }
  int latent_dim() const { return latent_dim_; }
  const TaskOptions& task_options() const { return options_; }

  // The rollouts of `queries` (environment index in the pool's stream,
  // latent), in order; `progress(done, total)` is called on the calling
  // thread as they finish. With `cancel` set the unfinished ones are skipped
  // (their traces are not `finished`).
  std::vector<EpisodeTrace> Run(const std::vector<CostQuery>& queries, const std::atomic<bool>* cancel = nullptr,
                                const std::function<void(std::size_t, std::size_t)>& progress = {});
  // Their costs: the NES trainer's cost function.
  std::vector<double> Costs(const std::vector<CostQuery>& queries, const std::atomic<bool>* cancel = nullptr,
                            const std::function<void(std::size_t, std::size_t)>& progress = {});

 private:
  void Work();
  void Stop();

  std::filesystem::path prior_dir_;
  std::uint64_t stream_ = 0;
  std::string task_;
  TaskOptions options_;
  int latent_dim_ = 0;
  std::vector<std::thread> workers_;

  std::mutex mu_;
  std::condition_variable wake_, finished_;
  std::uint64_t job_ = 0;            // the batch generation workers are asked for
  const std::vector<CostQuery>* queries_ = nullptr;
  std::vector<EpisodeTrace>* results_ = nullptr;
  const std::atomic<bool>* cancel_ = nullptr;
  std::atomic<std::size_t> next_{0}, done_{0};
  std::size_t chunk_ = 1;
  int busy_ = 0;                     // workers still on the batch
  int ready_ = 0;                    // workers that loaded their decoder
  std::exception_ptr error_;         // a worker's failure, rethrown by Run
  bool quit_ = false;
};

// What a posterior fine-tuned with `pool` is of: its task, the prior (path
// and the hash of its weights) and the stream it trains on (NesTrainer's metadata).
nlohmann::json PosteriorMetadata(const RolloutPool& pool, const std::filesystem::path& prior_dir);

}  // namespace pac
