#include <chrono>
#include <cstdio>
#include <ctime>
#include <nlohmann/json.hpp>

#include "app/verbs.h"
#include "core/render/renderer.h"
#include "core/tasks/task.h"
#include "core/util/error.h"

namespace pac {
namespace {

double CpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

EnvRange ParseEnvRange(const std::string& text) {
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
    throw UsageError("--envs '" + text + "' is not a range A:B of environment indices");
  }
  if (r.begin < 0 || r.end <= r.begin) {
    throw UsageError("--envs '" + text + "' must have 0 <= A < B (environments A to B-1)");
  }
  return r;
}

int RunRolloutVerb(const RolloutVerbOptions& o) {
  if (o.policy != "expert") throw UsageError("unknown policy '" + o.policy + "' (expert)");
  TaskOptions options;
  options.objects_dir = o.objects;
  options.object_scale = o.object_scale;
  const auto task = MakeTask(o.task, options);
  const EnvRange range = ParseEnvRange(o.envs);
  EglContext context;
  Renderer renderer;

  int successes = 0;
  double cost_sum = 0.0;
  std::int64_t steps = 0;
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = CpuSeconds();
  nlohmann::json episodes = nlohmann::json::array();
  for (std::int64_t i = range.begin; i < range.end; ++i) {
    const EnvSpec spec = task->Sample(o.seed, i);
    auto env = task->Make(spec, &renderer);
    const int demo = static_cast<int>(i % task->demos_per_env());
    while (!env->done()) {
      env->Observe();
      env->Act(task->ExpertAction(*env, demo));
    }
    successes += env->success() ? 1 : 0;
    cost_sum += env->cost();
    steps += env->steps();
    episodes.push_back({{"index", i}, {"demo", demo}, {"success", env->success()}, {"cost", env->cost()}});
    if (!o.json) {
      std::fprintf(stderr, "\r%s expert: %lld / %lld environments, %d successes", o.task.c_str(),
                   static_cast<long long>(i - range.begin + 1), static_cast<long long>(range.end - range.begin),
                   successes);
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double cpu = CpuSeconds() - cpu0;
  const auto n = static_cast<double>(range.end - range.begin);
  nlohmann::json j{{"task", o.task},
                   {"policy", o.policy},
                   {"seed", o.seed},
                   {"envs", {range.begin, range.end}},
                   {"episodes", range.end - range.begin},
                   {"success_rate", successes / n},
                   {"mean_cost", cost_sum / n},
                   {"core_seconds_per_rollout", cpu / n},
                   {"wall_seconds_per_rollout", wall / n},
                   {"physics_steps_per_rollout", static_cast<double>(steps) / n},
                   {"per_episode", episodes}};
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::fprintf(stderr, "\n");
    std::printf("%s, %s policy, environments %lld:%lld (seed %llu): success rate %.3f, mean cost %.3f\n",
                o.task.c_str(), o.policy.c_str(), static_cast<long long>(range.begin),
                static_cast<long long>(range.end), static_cast<unsigned long long>(o.seed), successes / n, cost_sum / n);
    std::printf("  %.3f core-seconds and %.3f wall seconds per rollout, %.0f physics steps per rollout\n", cpu / n,
                wall / n, static_cast<double>(steps) / n);
  }
  return 0;
}

}  // namespace pac
