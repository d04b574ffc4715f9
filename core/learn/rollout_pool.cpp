#include "core/learn/rollout_pool.h"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <limits>
#include <optional>
#include <stdexcept>

#include "core/learn/prior.h"
#include "core/render/gl_context.h"
#include "core/render/renderer.h"
#include "core/util/rng.h"

namespace pac {

RolloutPool::RolloutPool(const std::filesystem::path& prior_dir, std::uint64_t env_stream, int threads, const TaskOptions& given,
                         const std::string& task)
    : prior_dir_(prior_dir), stream_(env_stream) {
  {
    const PriorPolicy probe = PriorPolicy::Load(prior_dir);  // names a bad checkpoint here, on the caller's thread
    prior_task_ = probe.arch().task;
    task_ = task.empty() ? prior_task_ : task;
    try {
      RequireDeployable(probe.arch(), task_);
    } catch (const PriorError& e) {
      throw PriorError("checkpoint " + prior_dir.string() + ": " + e.what());
    }
    latent_dim_ = probe.arch().latent_dim;
    options_ = RolloutTaskOptions(probe.task_options(), given);
  }
  Start(threads);
}

std::unique_ptr<RolloutPool> RolloutPool::Expert(const std::string& task, const TaskOptions& options, std::uint64_t env_stream, int threads) {
  return std::unique_ptr<RolloutPool>(new RolloutPool(ExpertTag{}, task, options, env_stream, threads));
}

RolloutPool::RolloutPool(ExpertTag, const std::string& task, const TaskOptions& options, std::uint64_t env_stream, int threads)
    : stream_(env_stream), task_(MakeTask(task, options)->name()), prior_task_(task_), options_(options) {  // names an unknown task here
  Start(threads);
}

void RolloutPool::Start(int threads) {
  batch_ = DefaultRolloutBatch(*MakeTask(task_, options_));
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

namespace {
std::atomic<int> g_default_batch{0};  // 0: no --batch
void CheckBatch(int batch) {
  if (batch < 1 || batch > 256) throw UsageError("--batch " + std::to_string(batch) + ": 1 to 256 episodes per worker");
}

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

nlohmann::json RolloutTimes::ToJson() const {
  const double d = std::max<long long>(1, decisions);
  return {{"episodes", episodes},
          {"decisions", decisions},
          {"core_seconds_per_decision", (build_s + observe_s + decide_s + act_s) / d},
          {"per_decision", {{"build", build_s / d}, {"observe", observe_s / d}, {"decide", decide_s / d}, {"act", act_s / d}}}};
}

void SetDefaultRolloutBatch(int batch) {
  CheckBatch(batch);
  g_default_batch = batch;
}

int DefaultRolloutBatch() { return g_default_batch > 0 ? g_default_batch.load() : 16; }

int DefaultRolloutBatch(const Task& task) { return g_default_batch > 0 ? g_default_batch.load() : task.one_decision() ? 1 : 16; }

void RolloutPool::set_batch(int batch) {
  CheckBatch(batch);
  batch_ = batch;
}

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
    if (!prior_dir_.empty()) prior.emplace(PriorPolicy::Load(prior_dir_));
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
    const auto cancelled = [&] { return cancel_ != nullptr && cancel_->load(); };
    // Lockstep: up to `batch` episodes advance together, one decoder call
    // deciding for all of them; a finished episode leaves and the next query
    // of this worker's chunk joins. With hooks (in order) or the expert (no
    // decoder), one at a time.
    const std::size_t batch = hooks_->begin || hooks_->end || !prior ? 1 : static_cast<std::size_t>(batch_);
    struct Slot {
      std::size_t k = 0;
      int demo = 0;
      std::unique_ptr<Environment> env;
      std::unique_ptr<EpisodeStepper> episode;
    };
    std::vector<std::unique_ptr<Slot>> slots;
    RolloutTimes times;
    double clock = ThreadCpuSeconds();
    const auto lap = [&](double& into) {
      const double now = ThreadCpuSeconds();
      into += now - clock;
      clock = now;
    };
    try {
      std::size_t mine = 0, mine_end = 0;  // this worker's chunk, handed out in order (neighbours share observations)
      bool exhausted = false;
      std::vector<const Observation*> observations;
      std::vector<Eigen::VectorXd> latents, actions;
      while (true) {
        while (slots.size() < batch && !exhausted && !cancelled()) {
          if (mine == mine_end) {
            mine = next_.fetch_add(chunk_);
            if (mine >= queries.size()) {
              exhausted = true;
              break;
            }
            mine_end = std::min(queries.size(), mine + chunk_);
          }
          auto slot = std::make_unique<Slot>();
          slot->k = mine++;
          const CostQuery& q = queries[slot->k];
          slot->demo = static_cast<int>(q.env % task->demos_per_env());
          slot->env = task->Make(task->Sample(stream_, q.env), &*renderer);
          if (hooks_->begin) hooks_->begin(slot->k, *slot->env, *renderer);
          slot->episode = std::make_unique<EpisodeStepper>(*slot->env);
          slots.push_back(std::move(slot));
          ++times.episodes;
        }
        lap(times.build_s);
        for (auto it = slots.begin(); it != slots.end();) {
          Slot& s = **it;
          if (!s.episode->done()) {
            ++it;
            continue;
          }
          (*results_)[s.k] = s.episode->Finish();
          if (hooks_->end) hooks_->end(s.k, *s.env, *renderer);
          done_.fetch_add(1);
          it = slots.erase(it);
        }
        if (slots.empty() && (exhausted || cancelled())) break;
        if (cancelled()) {  // checked before each decision, as RunEpisode does: the traces so far, not finished
          for (auto& s : slots) (*results_)[s->k] = s->episode->Abandon();
          slots.clear();
          break;
        }
        if (slots.empty()) continue;
        observations.clear();
        latents.clear();
        for (auto& s : slots) {
          observations.push_back(&s->env->Observe());
          latents.push_back(queries[s->k].z);
        }
        lap(times.observe_s);
        if (prior) {
          actions = prior->ActBatch(observations, latents);
        } else {
          actions.clear();
          for (auto& s : slots) actions.push_back(task->ExpertAction(*s->env, s->demo));
        }
        lap(times.decide_s);
        for (std::size_t i = 0; i < slots.size(); ++i) slots[i]->episode->Apply(actions[i]);
        times.decisions += static_cast<long long>(slots.size());
        lap(times.act_s);
      }
    } catch (...) {
      std::lock_guard lock(mu_);
      if (error_ == nullptr) error_ = std::current_exception();
    }
    std::lock_guard lock(mu_);
    times_.build_s += times.build_s;
    times_.observe_s += times.observe_s;
    times_.decide_s += times.decide_s;
    times_.act_s += times.act_s;
    times_.decisions += times.decisions;
    times_.episodes += times.episodes;
    --busy_;
    finished_.notify_all();
  }
}

std::vector<EpisodeTrace> RolloutPool::Run(const std::vector<CostQuery>& queries, const std::atomic<bool>* cancel,
                                           const std::function<void(std::size_t, std::size_t)>& progress, const EpisodeHooks& hooks) {
  std::vector<EpisodeTrace> results(queries.size());
  if (queries.empty()) return results;
  for (const auto& q : queries) {
    if (q.z.size() != latent_dim_) {
      throw PriorError(expert() ? "a latent for the expert, which takes none"
                                : "a latent of " + std::to_string(q.z.size()) + " dimensions for a prior of " + std::to_string(latent_dim_));
    }
    if (q.env < 0) throw UsageError("environment index " + std::to_string(q.env) + " is negative");
  }
  if ((hooks.begin || hooks.end) && workers_.size() != 1) throw std::logic_error("RolloutPool::Run: episode hooks need a pool of one thread");
  std::unique_lock lock(mu_);
  queries_ = &queries;
  results_ = &results;
  cancel_ = cancel;
  hooks_ = &hooks;
  times_ = {};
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
  hooks_ = nullptr;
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
  nlohmann::json j{{"task", pool.task()},
                   {"prior", std::filesystem::absolute(prior_dir).lexically_normal().string()},
                   {"prior_hash", HashHex(HashFile(prior_dir / "prior.pt"))},
                   {"latent_dim", pool.latent_dim()},
                   {"train_stream", pool.stream()},
                   {"task_config", TaskOptionsJson(pool.task_options())}};
  // Only where it differs: a resumed posterior's metadata must equal its file's, and older files have no such key.
  if (pool.prior_task() != pool.task()) j["prior_task"] = pool.prior_task();
  return j;
}

}  // namespace pac
