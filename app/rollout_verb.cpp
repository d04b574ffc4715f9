#include <chrono>
#include <cstdio>
#include <ctime>
#include <nlohmann/json.hpp>

#include "app/verbs.h"
#include "core/learn/posterior.h"
#include "core/learn/prior.h"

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

// The video's view: the arm's workspace from the front left, or the nav room
// from high above its right wall.
Camera VideoCamera(const std::string& task) {
  Camera c;
  c.width = 640;
  c.height = 480;
  c.fov_y_rad = 50.0 * 3.14159265358979 / 180.0;
  c.near_m = 0.05;
  c.far_m = 20.0;
  if (task == "nav") {
    c.X_WC = LookAt(Eigen::Vector3d(-2.15, -4.2, 6.8), Eigen::Vector3d(-2.15, 0.25, 0.0), Eigen::Vector3d::UnitZ());
  } else {
    c.X_WC = LookAt(Eigen::Vector3d(1.55, -1.25, 1.05), Eigen::Vector3d(0.35, 0.0, 0.25), Eigen::Vector3d::UnitZ());
  }
  return c;
}

// Frames of episodes at 30 fps of simulated time, captioned with the episode.
class EpisodeVideo {
 public:
  EpisodeVideo(const std::string& file, const std::string& task, Renderer& renderer)
      : renderer_(renderer), camera_(VideoCamera(task)), writer_(file, camera_.width, camera_.height, kFps) {}

  // Frames at 30 per second of the episode's own clock (physics time, or 0.25 s per nav primitive).
  void Attach(Environment& env, const std::string& caption) {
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
    renderer_.Render(camera_, poses_, RenderOptions{}, target_);
    target_.ReadRgb(frame_);
    writer_.Write(frame_, caption);
  }

  static constexpr double kFps = 30.0;
  Renderer& renderer_;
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
    if (prior->arch().task != o.task) {
      throw UsageError("checkpoint " + o.checkpoint + " is a " + prior->arch().task + " prior, not " + o.task);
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
  // meshes or room), unless the command names other options.
  const bool options_given = !o.task_options.objects_dir.empty() || !o.task_options.config_file.empty();
  const TaskOptions options = prior && !options_given ? prior->task_options() : o.task_options;
  const auto task = MakeTask(o.task, options);
  const EnvRange range = ParseEnvRange(o.envs);
  EglContext context;
  Renderer renderer;
  std::unique_ptr<EpisodeVideo> video;
  if (!o.video.empty()) video = std::make_unique<EpisodeVideo>(o.video, o.task, renderer);

  int successes = 0;
  double cost_sum = 0.0;
  std::int64_t steps = 0;
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = CpuSeconds();
  nlohmann::json episodes = nlohmann::json::array();
  ProgressLine line;
  for (std::int64_t i = range.begin; i < range.end; ++i) {
    const EnvSpec spec = task->Sample(o.seed, i);
    auto env = task->Make(spec, &renderer);
    const int demo = static_cast<int>(i % task->demos_per_env());
    const Eigen::VectorXd z = prior ? EpisodeLatent(o.seed, i, prior->arch().latent_dim) : Eigen::VectorXd();
    if (video) video->Attach(*env, o.task + "  env " + std::to_string(i) + (prior ? "  prior" : "  demo " + std::to_string(demo)));
    RunEpisode(*env, [&](const Observation& ob) { return prior ? prior->Act(ob, z) : task->ExpertAction(*env, demo); });
    if (video) video->Finish(*env);
    successes += env->success() ? 1 : 0;
    cost_sum += env->cost();
    steps += env->steps();
    nlohmann::json episode{{"index", i}, {"success", env->success()}, {"cost", env->cost()}};
    if (prior) {
      episode["z"] = std::vector<double>(z.data(), z.data() + z.size());
    } else {
      episode["demo"] = demo;
    }
    episode.update(env->Info());
    episodes.push_back(std::move(episode));
    if (!o.json) {
      line.Update(Sprintf("%s %s: %lld / %lld environments, %d successes", o.task.c_str(), o.policy.c_str(),
                          static_cast<long long>(i - range.begin + 1), static_cast<long long>(range.end - range.begin), successes),
                  i + 1 == range.end);
    }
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
    std::printf("  %.3f core-seconds and %.3f wall seconds per rollout, %.0f physics steps per rollout\n", cpu / n,
                wall / n, static_cast<double>(steps) / n);
    if (video) std::printf("  video: %s (%d frames, %s)\n", o.video.c_str(), video->frames(), video->codec().c_str());
  }
  return 0;
}

}  // namespace pac
