#include "core/learn/rollout_pool.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <optional>

#include "core/learn/prior.h"
#include "core/render/gl_context.h"
#include "core/render/renderer.h"
#include "core/util/rng.h"

namespace pac {

RolloutPool::RolloutPool(const std::filesystem::path& prior_dir, std::uint64_t env_stream, int threads,
                         const std::optional<TaskOptions>& options)
    : prior_dir_(prior_dir), stream_(env_stream) {
  {
    const PriorPolicy probe = PriorPolicy::Load(prior_dir);  // names a bad checkpoint here, on the caller's thread
    task_ = probe.arch().task;
    latent_dim_ = probe.arch().latent_dim;
    options_ = options.value_or(probe.task_options());
  }
  SetTorchThreads(1);  // the workers are the parallelism
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // Each worker holds a GL context, a renderer and a copy of the prior: more
  // workers than four per core only cost memory (--threads 1024 asked for 1024 contexts).
  if (threads > 4 * cores) {
    throw UsageError("--threads " + std::to_string(threads) + ": at most " + std::to_string(4 * cores) + " on this machine (" +
                     std::to_string(cores) + " hardware threads; 0 picks one per thread)");
  }
  const int n = threads > 0 ? threads : cores;
  for (int i = 0; i < n; ++i) workers_.emplace_back([this] { Work(); });
  std::unique_lock lock(mu_);
  finished_.wait(lock, [&] { return ready_ == n || error_ != nullptr; });
  if (error_ != nullptr) {
    const std::exception_ptr e = error_;
    lock.unlock();
    Stop();  // join the workers before leaving the constructor
    std::rethrow_exception(e);
  }
}

RolloutPool::~RolloutPool() { Stop(); }

void RolloutPool::Stop() {
  {
    std::lock_guard lock(mu_);
    quit_ = true;
  }
  wake_.notify_all();
  for (auto& w : workers_) {
    if (w.joinable()) w.join();
  }
  workers_.clear();
}

void RolloutPool::Work() {
  std::optional<EglContext> context;
  std::optional<Renderer> renderer;
  std::optional<PriorPolicy> prior;
  std::unique_ptr<Task> task;
  try {
    context.emplace();
    renderer.emplace();
    prior.emplace(PriorPolicy::Load(prior_dir_));
    task = MakeTask(task_, options_);
  } catch (...) {
    std::lock_guard lock(mu_);
    error_ = std::current_exception();
    finished_.notify_all();
    return;
  }
  std::uint64_t seen = 0;
  {
    std::lock_guard lock(mu_);
    ++ready_;
  }
  finished_.notify_all();
  while (true) {
    {
      std::unique_lock lock(mu_);
      wake_.wait(lock, [&] { return quit_ || job_ != seen; });
      if (quit_) return;
      seen = job_;
    }
    const auto& queries = *queries_;
    try {
      while (true) {
        const std::size_t first = next_.fetch_add(chunk_);
        if (first >= queries.size()) break;
        const std::size_t last = std::min(queries.size(), first + chunk_);
        for (std::size_t k = first; k < last; ++k) {
          if (cancel_ != nullptr && cancel_->load()) break;
          const CostQuery& q = queries[k];
          auto env = task->Make(task->Sample(stream_, q.env), &*renderer);
          (*results_)[k] = RunEpisode(*env, [&](const Observation& o) { return prior->Act(o, q.z); },
                                      [&] { return cancel_ != nullptr && cancel_->load(); });
          done_.fetch_add(1);
        }
      }
    } catch (...) {
      std::lock_guard lock(mu_);
      if (error_ == nullptr) error_ = std::current_exception();
    }
    std::lock_guard lock(mu_);
    --busy_;
    finished_.notify_all();
  }
}

std::vector<EpisodeTrace> RolloutPool::Run(const std::vector<CostQuery>& queries, const std::atomic<bool>* cancel,
                                           const std::function<void(std::size_t, std::size_t)>& progress) {
  std::vector<EpisodeTrace> results(queries.size());
  if (queries.empty()) return results;
  for (const auto& q : queries) {
    if (q.z.size() != latent_dim_) {
      throw PriorError("a latent of " + std::to_string(q.z.size()) + " dimensions for a prior of " + std::to_string(latent_dim_));
    }
  }
  std::unique_lock lock(mu_);
  queries_ = &queries;
  results_ = &results;
  cancel_ = cancel;
  next_ = 0;
  done_ = 0;
  // Chunks small enough to balance the workers, large enough to keep the counter cold.
  chunk_ = std::max<std::size_t>(1, queries.size() / (8 * workers_.size()));
  busy_ = static_cast<int>(workers_.size());
  error_ = nullptr;
  ++job_;
  wake_.notify_all();
  while (busy_ > 0) {
    finished_.wait_for(lock, std::chrono::milliseconds(200), [&] { return busy_ == 0; });
    if (progress) {
      lock.unlock();
      progress(done_.load(), queries.size());
      lock.lock();
    }
  }
  queries_ = nullptr;
  results_ = nullptr;
  if (error_ != nullptr) std::rethrow_exception(error_);  // the worker's own exception, its type kept
  return results;
}

std::vector<double> RolloutPool::Costs(const std::vector<CostQuery>& queries, const std::atomic<bool>* cancel,
                                       const std::function<void(std::size_t, std::size_t)>& progress) {
  std::vector<double> costs;
  // An episode a cancel cut short has no cost: NaN, which the trainer never counts.
  for (const auto& t : Run(queries, cancel, progress)) costs.push_back(t.finished ? t.cost : std::numeric_limits<double>::quiet_NaN());
  return costs;
}

nlohmann::json PosteriorMetadata(const RolloutPool& pool, const std::filesystem::path& prior_dir) {
  return {{"task", pool.task()},
          {"prior", std::filesystem::absolute(prior_dir).lexically_normal().string()},
          {"prior_hash", HashFile(prior_dir / "prior.pt")},
          {"latent_dim", pool.latent_dim()},
          {"train_stream", pool.stream()},
          {"task_config", TaskOptionsJson(pool.task_options())}};
}

}  // namespace pac
