#include <chrono>
#include <cstdio>
#include <ctime>
#include <nlohmann/json.hpp>

#include "app/verbs.h"
#include "core/learn/posterior.h"
#include "core/learn/prior.h"
#include "core/learn/rollout_pool.h"

#include <optional>
#include "core/render/renderer.h"
#include "core/tasks/task.h"
#include "core/sim/world.h"
#include "core/util/error.h"
#include "core/util/progress_line.h"
#include "datasets/video_io.h"

namespace pac {
namespace {

double CpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The video's view: the task's wide one (the arm's workspace from the front
// left, the nav room from high above its right wall).
Camera VideoCamera(const Task& task) {
  const Viewpoint v = task.VideoView();
  Camera c;
  c.width = 640;
  c.height = 480;
  c.fov_y_rad = v.fov_y_rad;
  c.near_m = 0.05;
  c.far_m = 20.0;
  c.X_WC = LookAt(v.eye, v.target, Eigen::Vector3d::UnitZ());
  return c;
}

// Frames of episodes at 30 fps of simulated time, captioned with the episode.
class EpisodeVideo {
 public:
  EpisodeVideo(const std::string& file, const Task& task)
      : camera_(VideoCamera(task)), writer_(file, camera_.width, camera_.height, kFps) {}

  // Frames at 30 per second of the episode's own clock (physics time, or
  // 0.25 s per nav primitive), drawn with `renderer` (the rollout worker's).
  void Attach(Environment& env, Renderer& renderer, const std::string& caption) {
    renderer_ = &renderer;
    caption_ = caption;
    next_frame_s_ = env.time_s() + 1.0 / kFps;
    env.SetStepObserver([this, &env] {
      for (; env.time_s() >= next_frame_s_ - 1e-9; next_frame_s_ += 1.0 / kFps) Frame(env, caption_);
    });
    Frame(env, caption_);
  }

  // Holds the last frame for half a second with the outcome.
  void Finish(Environment& env) {
    env.SetStepObserver({});
    const std::string outcome = caption_ + (env.success() ? "  success" : "  failure");
    for (int k = 0; k < static_cast<int>(kFps / 2); ++k) Frame(env, outcome);
  }

  int frames() const { return writer_.frames(); }
  const std::string& codec() const { return writer_.codec(); }

 private:
  void Frame(const Environment& env, const std::string& caption) {
    env.world().VisualPoses(poses_);
    renderer_->Render(camera_, poses_, RenderOptions{}, target_);
    target_.ReadRgb(frame_);
    writer_.Write(frame_, caption);
  }

  static constexpr double kFps = 30.0;
  Renderer* renderer_ = nullptr;
  Camera camera_;
  VideoWriter writer_;
  RenderTarget target_;
  RgbImage frame_;
  std::vector<Eigen::Isometry3d> poses_;
  std::string caption_;
  double next_frame_s_ = 0.0;
};

}  // namespace

EnvRange ParseEnvRange(const std::string& text, const std::string& option) {
  const auto colon = text.find(':');
  EnvRange r;
  try {
    if (colon == std::string::npos) throw std::invalid_argument("no colon");
    std::size_t used = 0;
    r.begin = std::stoll(text.substr(0, colon), &used);
    if (used != colon) throw std::invalid_argument("junk");
    const std::string rest = text.substr(colon + 1);
    r.end = std::stoll(rest, &used);
    if (used != rest.size()) throw std::invalid_argument("junk");
  } catch (const std::exception&) {
    throw UsageError(option + " '" + text + "' is not a range A:B of environment indices");
  }
  if (r.begin < 0 || r.end <= r.begin) {
    throw UsageError(option + " '" + text + "' must have 0 <= A < B (environments A to B-1)");
  }
  return r;
}

int RunRolloutVerb(const RolloutVerbOptions& o) {
  if (o.policy != "expert" && o.policy != "prior") throw UsageError("unknown policy '" + o.policy + "' (expert, prior)");
  // The prior: its decoder with one z ~ N(0, I) per episode, on environments of a stream the demonstrations did not use.
  std::optional<PriorPolicy> prior;
  if (o.policy == "prior") {
    if (o.checkpoint.empty()) throw UsageError("--policy prior needs --checkpoint DIR (from 'pacstudio train-prior')");
    prior.emplace(PriorPolicy::Load(o.checkpoint));
    try {
      RequireDeployable(prior->arch(), o.task);  // its own task, or one with its observations and actions (push-easy's prior on push-hard)
    } catch (const PriorError& e) {
      throw UsageError("checkpoint " + o.checkpoint + ": " + e.what());
    }
    for (const auto& s : prior->metadata()["dataset"].value("env_seeds", std::vector<std::uint64_t>{})) {
      if (s == o.seed) {
        throw UsageError("--seed " + std::to_string(o.seed) + " is the stream the prior's demonstrations came from; evaluate on another (" +
                         std::to_string(kValidStream) + ", the validation stream, by default)");
      }
    }
    RequireDemosOffGuaranteeStreams(o.checkpoint);
  }
  // A prior runs where its demonstrations were recorded (their imported
  // meshes or room), unless the command names other options: the pool's rule.
  const EnvRange range = ParseEnvRange(o.envs);
  std::unique_ptr<RolloutPool> pool;
  // A video is drawn episode after episode, on one worker.
  const int threads = o.video.empty() ? o.threads : 1;
  if (prior) {
    pool = std::make_unique<RolloutPool>(o.checkpoint, o.seed, threads, o.task_options, o.task);
  } else {
    pool = RolloutPool::Expert(o.task, o.task_options, o.seed, threads);
  }
  const TaskOptions options = pool->task_options();
  const auto task = MakeTask(o.task, options);
  std::vector<CostQuery> queries;
  for (std::int64_t i = range.begin; i < range.end; ++i) {
    queries.push_back({i, prior ? EpisodeLatent(o.seed, i, prior->arch().latent_dim) : Eigen::VectorXd()});
  }
  std::unique_ptr<EpisodeVideo> video;
  EpisodeHooks hooks;
  if (!o.video.empty()) {
    video = std::make_unique<EpisodeVideo>(o.video, *task);
    hooks.begin = [&](std::size_t k, Environment& env, Renderer& renderer) {
      const std::int64_t i = queries[k].env;
      video->Attach(env, renderer, o.task + "  env " + std::to_string(i) + (prior ? "  prior" : "  demo " + std::to_string(i % task->demos_per_env())));
    };
    hooks.end = [&](std::size_t, Environment& env, Renderer&) { video->Finish(env); };
  }

  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = CpuSeconds();
  ProgressLine line;
  const std::vector<EpisodeTrace> traces = pool->Run(queries, nullptr, [&](std::size_t done, std::size_t total) {
    if (!o.json) line.Update(Sprintf("%s %s: %zu / %zu environments", o.task.c_str(), o.policy.c_str(), done, total), done == total);
  }, hooks);
  int successes = 0;
  double cost_sum = 0.0;
  std::int64_t steps = 0;
  nlohmann::json episodes = nlohmann::json::array();
  for (std::size_t k = 0; k < traces.size(); ++k) {
    const EpisodeTrace& t = traces[k];
    const std::int64_t i = queries[k].env;
    successes += t.success ? 1 : 0;
    cost_sum += t.cost;
    steps += t.physics_steps;
    nlohmann::json episode{{"index", i}, {"success", t.success}, {"cost", t.cost}};
    if (prior) {
      const Eigen::VectorXd& z = queries[k].z;
      episode["z"] = std::vector<double>(z.data(), z.data() + z.size());
    } else {
      episode["demo"] = static_cast<int>(i % task->demos_per_env());
    }
    episode.update(t.info);
    episodes.push_back(std::move(episode));
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double cpu = CpuSeconds() - cpu0;
  const auto n = static_cast<double>(range.end - range.begin);
  nlohmann::json j{{"task", o.task},
                   {"policy", o.policy},
                   {"seed", o.seed},
                   {"envs", {range.begin, range.end}},
                   {"task_config", TaskOptionsJson(options)},
                   {"episodes", range.end - range.begin},
                   {"success_rate", successes / n},
                   {"mean_cost", cost_sum / n},
                   {"core_seconds_per_rollout", cpu / n},
                   {"wall_seconds_per_rollout", wall / n},
                   {"physics_steps_per_rollout", static_cast<double>(steps) / n},
                   {"threads", pool->threads()},
                   {"per_episode", episodes}};
  if (prior) j["checkpoint"] = o.checkpoint;
  if (video) j["video"] = {{"file", o.video}, {"frames", video->frames()}, {"codec", video->codec()}};
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    line.Finish();
    std::printf("%s, %s policy, environments %lld:%lld (seed %llu): success rate %.3f, mean cost %.3f\n",
                o.task.c_str(), o.policy.c_str(), static_cast<long long>(range.begin),
                static_cast<long long>(range.end), static_cast<unsigned long long>(o.seed), successes / n, cost_sum / n);
    std::printf("  %.3f core-seconds and %.3f wall seconds per rollout (%d workers), %.0f physics steps per rollout\n", cpu / n,
                wall / n, pool->threads(), static_cast<double>(steps) / n);
    if (video) std::printf("  video: %s (%d frames, %s)\n", o.video.c_str(), video->frames(), video->codec().c_str());
  }
  return 0;
}

}  // namespace pac
