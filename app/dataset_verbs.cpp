// collect (expert demonstrations into a dataset) and dataset info|validate.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <set>

#include "app/verbs.h"
#include "core/render/renderer.h"
#include "core/sim/world.h"
#include "core/util/error.h"
#include "core/util/progress_line.h"
#include "core/util/rng.h"
#include "core/tasks/operator.h"
#include "datasets/hdf5_dataset.h"
#include "datasets/recording.h"

namespace pac {

namespace {

// A collect run's recording plan, its demos from `source`.
RecordingPlan CollectPlan(const CollectVerbOptions& o, const EnvRange& range, const std::string& source) {
  RecordingPlan plan;
  plan.task = o.task;
  plan.options = o.task_options;
  plan.seed = o.seed;
  plan.env_begin = range.begin;
  plan.env_end = range.end;
  plan.per_env = o.per_env;
  plan.source = source;
  plan.file = o.out;
  plan.resume = o.resume;
  return plan;
}

// What a file holds of stream `seed`, as (environment, demo) pairs: what resuming skips.
std::set<std::pair<std::int64_t, int>> HeldDemos(const Dataset& data, std::uint64_t seed) {
  std::set<std::pair<std::int64_t, int>> have;
  for (const auto& d : data.demos()) {
    if (d.env.seed == seed) have.insert({d.env.index, d.demo});
  }
  return have;
}

// collect --operator: the simulated person's demos, each re-simulated with
// observations by the recorder as a demo by hand is.
int CollectOperatorDemos(const CollectVerbOptions& o, const Task& task, const EnvRange& range) {
  const OperatorConfig config = o.operator_config.empty() ? OperatorConfig{} : OperatorConfig::Load(o.operator_config);
  if (!task.MakeOperatorIntent()) {
    throw UsageError("collect --operator: the " + o.task + " task has no operator model yet (docs/OPERATOR.md says which tasks have one)");
  }
  RecordingPlan plan = CollectPlan(o, range, kOperatorSource);
  plan.operator_args = {{"config", config.ToJson()}, {"seed", o.operator_seed}};
  DemoRecorder recorder(plan);
  const auto have = HeldDemos(recorder.dataset(), o.seed);  // the operator's demo numbers
  EglContext context;
  Renderer renderer;
  const long long todo = (range.end - range.begin) * o.per_env;
  long long done = 0, attempts = 0, given_up = 0;
  double person_s = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  ProgressLine line;
  for (std::int64_t i = range.begin; i < range.end; ++i) {
    for (int k = 0; k < o.per_env; ++k) {
      ++done;
      // Resuming: demo k of this environment is in the file already (the draws of demo k are its own).
      if (have.count({i, k}) != 0) continue;
      const OperatorDemo d = RunOperatorDemo(task, task.Sample(o.seed, i), config, o.operator_seed, k);
      attempts += d.attempts;
      person_s += d.seconds;
      if (d.success) {
        HandEpisode e = d.episode;
        e.demo = k;
        e.info = {{"source", kOperatorSource}, {"operator", d.Info()}};
        recorder.Save(task, e, renderer);
      } else {
        ++given_up;
      }
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const int bar = static_cast<int>(30 * done / todo);
      line.Update(Sprintf("collect %s (operator) [%.*s%.*s] %lld/%lld demos, %zu in the file, %lld attempts, %lld given up, "
                          "%.0f s of the person's time, %.1f s", o.task.c_str(), bar, "##############################", 30 - bar,
                          "..............................", done, todo, recorder.dataset().demos().size(), attempts, given_up, person_s, s),
                  done == todo);
    }
  }
  line.Finish();
  const int saved = recorder.saved_this_session();
  if (o.json) {
    std::printf("%s\n", nlohmann::json{{"file", o.out}, {"task", o.task}, {"source", kOperatorSource}, {"envs", o.envs}, {"seed", o.seed},
                                       {"demos", recorder.dataset().demos().size()}, {"samples", recorder.dataset().total_samples()},
                                       {"saved", saved}, {"attempts", attempts}, {"given_up", given_up},
                                       {"person_seconds", person_s}}.dump(2).c_str());
    return 0;
  }
  std::printf("%s: %zu demos, %d samples (operator: %d saved now, %lld attempts, %lld environments given up after %d attempts; "
              "%.1f minutes of the person's time, %.1f s a saved demo)\n",
              o.out.c_str(), recorder.dataset().demos().size(), recorder.dataset().total_samples(), saved, attempts, given_up,
              config.max_attempts, person_s / 60.0, saved > 0 ? person_s / saved : 0.0);
  return 0;
}

}  // namespace

int RunCollectVerb(const CollectVerbOptions& o) {
  if (o.expert == o.operator_model) {
    throw UsageError("collect records the scripted expert (--expert) or the simulated operator (--operator): pass one "
                     "(a person's teleoperation records in the studio or with teleop --headless)");
  }
  if (!o.operator_model && (!o.operator_config.empty() || o.operator_seed != 0)) {
    throw UsageError("--operator-config and --operator-seed set the simulated operator: pass --operator");
  }
  if (o.per_env < 1) throw UsageError("--per-env must be at least 1");
  const auto task = MakeTask(o.task, o.task_options);
  const EnvRange range = ParseEnvRange(o.envs);
  if (o.operator_model) return CollectOperatorDemos(o, *task, range);
  // The scripted expert is deterministic: a mode repeated in one environment would record the same demo twice.
  if (o.per_env > task->demos_per_env()) {
    throw UsageError("--per-env " + std::to_string(o.per_env) + ": the " + o.task + " expert has " +
                     std::to_string(task->demos_per_env()) + " distinct demos per environment");
  }
  Dataset data = OpenForRecording(CollectPlan(o, range, "scripted expert"));
  const auto have = HeldDemos(data, o.seed);  // resuming skips them (by environment and the expert's mode)
  EglContext context;
  Renderer renderer;
  const long long todo = (range.end - range.begin) * o.per_env;
  long long done = 0, kept = static_cast<long long>(data.demos().size()), failed = 0;
  const auto t0 = std::chrono::steady_clock::now();
  ProgressLine line;
  for (std::int64_t i = range.begin; i < range.end; ++i) {
    for (int k = 0; k < o.per_env; ++k) {
      const int demo = k % task->demos_per_env();
      ++done;
      if (have.count({i, demo}) != 0) continue;
      auto env = task->Make(task->Sample(o.seed, i), &renderer);
      const DemoRecord r = RecordExpertEpisode(*task, *env, demo);
      if (r.success || o.keep_failed) {
        data.Append(r);
        ++kept;
      }
      failed += r.success ? 0 : 1;
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const int bar = static_cast<int>(30 * done / todo);
      line.Update(Sprintf("collect %s [%.*s%.*s] %lld/%lld episodes, %lld demos in the file, %lld failed, %.1f s", o.task.c_str(),
                          bar, "##############################", 30 - bar, "..............................", done, todo, kept, failed, s),
                  done == todo);
    }
  }
  line.Finish();
  if (o.json) {
    std::printf("%s\n", nlohmann::json{{"file", o.out}, {"task", o.task}, {"source", "scripted expert"}, {"envs", o.envs}, {"seed", o.seed},
                                       {"demos", data.demos().size()}, {"samples", data.total_samples()}, {"episodes", todo},
                                       {"failed", failed}, {"failed_kept", o.keep_failed}}.dump(2).c_str());
    return 0;
  }
  std::printf("%s: %zu demos, %d samples (%lld episodes failed%s)\n", o.out.c_str(), data.demos().size(),
              data.total_samples(), failed, o.keep_failed ? ", kept" : ", not kept");
  return 0;
}

int RunDatasetVerb(const DatasetVerbOptions& o) {
  if (o.action == "validate") {
    const auto problems = ValidateDataset(o.file, /*contents=*/true);
    if (o.json) {
      // Every problem in the JSON (and on stderr), so that a script reads them without parsing messages.
      nlohmann::json j{{"file", o.file}, {"valid", problems.empty()}, {"problems", problems}};
      if (problems.empty()) {
        const Dataset d = Dataset::Open(o.file);
        j["demos"] = d.demos().size();
        j["samples"] = d.total_samples();
      }
      std::printf("%s\n", j.dump(2).c_str());
    }
    for (const auto& p : problems) std::fprintf(stderr, "pacstudio: error: %s\n", p.c_str());
    if (!problems.empty()) return 1;
    if (o.json) return 0;
    const Dataset d = Dataset::Open(o.file);
    std::printf("%s: valid, %zu demos, %d samples\n", o.file.c_str(), d.demos().size(), d.total_samples());
    return 0;
  }
  if (o.action == "info") {
    Dataset d = Dataset::Open(o.file);
    const auto corrections = std::count_if(d.demos().begin(), d.demos().end(), [](const DemoSummary& s) { return s.correction(); });
    if (o.json) {
      nlohmann::json j{{"file", o.file}, {"env_args", d.env_args()}, {"demos", nlohmann::json::array()}, {"total", d.total_samples()},
                       {"corrections", corrections}};
      for (const auto& s : d.demos()) {
        j["demos"].push_back({{"name", s.name}, {"task", s.env.task}, {"seed", s.env.seed}, {"index", s.env.index},
                              {"demo", s.demo}, {"num_samples", s.num_samples}, {"success", s.success}});
        if (s.correction()) j["demos"].back()["takeover_step"] = s.takeover_step;
      }
      std::printf("%s\n", j.dump(2).c_str());
      return 0;
    }
    std::printf("%s: %zu demos (%lld corrections), %d samples, task %s\n", o.file.c_str(), d.demos().size(),
                static_cast<long long>(corrections), d.total_samples(), d.env_args().value("task", std::string("?")).c_str());
    for (const auto& s : d.demos()) {
      std::printf("  %-10s env %lld (seed %llu), demo %d, %d samples, %s%s\n", s.name.c_str(),
                  static_cast<long long>(s.env.index), static_cast<unsigned long long>(s.env.seed), s.demo,
                  s.num_samples, s.success ? "success" : "failure",
                  s.correction() ? (", correction taken over at decision " + std::to_string(s.takeover_step)).c_str() : "");
    }
    return 0;
  }
  if (o.action == "delete") {
    if (o.demos.empty()) throw UsageError("dataset delete: name the demos (--demo 3 --demo 7, by index)");
    Dataset d = Dataset::Open(o.file);
    std::vector<std::string> names;
    for (const int k : o.demos) {
      names.push_back("demo_" + std::to_string(k));
      const bool held = std::any_of(d.demos().begin(), d.demos().end(), [&](const DemoSummary& s) { return s.name == names.back(); });
      if (!held) throw UsageError("dataset delete: " + o.file + " has no demo '" + names.back() + "' (" + std::to_string(d.demos().size()) + " demos)");
    }
    const int removed = d.Delete(names);
    std::printf("%s: removed %d demos, %zu left (renumbered demo_0..)\n", o.file.c_str(), removed, d.demos().size());
    return 0;
  }
  if (o.action == "replay") {
    // Rebuild each demo's environment from the file, re-simulate its actions
    // and compare the re-rendered observations with the stored ones.
    const Dataset d = Dataset::Open(o.file);
    const TaskOptions options = TaskOptionsFromJson(d.env_args().value("task_config", nlohmann::json::object()));
    const auto task = MakeTask(d.env_args().at("task").get<std::string>(), options);
    EglContext context;
    Renderer renderer;
    nlohmann::json out = nlohmann::json::array();
    for (const auto& s : d.demos()) {
      if (!o.demos.empty() && std::find(o.demos.begin(), o.demos.end(), std::stoi(s.name.substr(5))) == o.demos.end()) continue;
      const DemoRecord r = d.Read(s.name);
      auto env = task->Make(r.env, &renderer);
      double depth_err = 0.0, rgb_err = 0.0;
      for (int t = 0; t < r.num_samples() && !env->done(); ++t) {
        const Observation& ob = env->Observe();
        const auto st = static_cast<std::size_t>(t);
        if (st < r.depth.size()) {
          for (std::size_t p = 0; p < ob.depth.data.size(); ++p) depth_err = std::max(depth_err, static_cast<double>(std::abs(ob.depth.data[p] - r.depth[st].data[p])));
        }
        if (st < r.rgb.size()) {
          for (std::size_t p = 0; p < ob.rgb.data.size(); ++p) rgb_err = std::max(rgb_err, std::abs(static_cast<double>(ob.rgb.data[p]) - r.rgb[st].data[p]));
        }
        env->Act(r.actions[st].cast<double>());
      }
      out.push_back({{"demo", s.name}, {"num_samples", r.num_samples()}, {"stored_success", r.success},
                     {"replayed_success", env->success()}, {"max_depth_difference_m", depth_err}, {"max_rgb_difference", rgb_err}});
      if (!o.json) {
        std::printf("%-10s %4d samples: stored %s, replayed %s; observations differ by at most %.2g m depth, %.0f RGB levels\n",
                    s.name.c_str(), r.num_samples(), r.success ? "success" : "failure", env->success() ? "success" : "failure",
                    depth_err, rgb_err);
      }
    }
    if (o.json) std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  if (o.action == "split") {
    // robomimic's filter keys: mask/train and mask/valid, a seeded shuffle of the demos.
    if (!(o.valid_fraction >= 0.0 && o.valid_fraction < 1.0)) throw UsageError("--valid-fraction must be in [0, 1)");
    Dataset d = Dataset::Open(o.file);
    std::vector<std::string> names;
    for (const auto& s : d.demos()) names.push_back(s.name);
    Rng rng(DeriveSeed(o.seed, 0, HashString("split")));
    for (std::size_t i = names.size(); i > 1; --i) std::swap(names[i - 1], names[static_cast<std::size_t>(rng.UniformInt(0, static_cast<int>(i) - 1))]);
    const auto n_valid = static_cast<std::size_t>(std::ceil(o.valid_fraction * static_cast<double>(names.size())));
    std::vector<std::string> valid(names.begin(), names.begin() + static_cast<std::ptrdiff_t>(n_valid)), train(names.begin() + static_cast<std::ptrdiff_t>(n_valid), names.end());
    const auto by_number = [](const std::string& a, const std::string& b) { return std::stoi(a.substr(5)) < std::stoi(b.substr(5)); };
    std::sort(valid.begin(), valid.end(), by_number);
    std::sort(train.begin(), train.end(), by_number);
    d.SetMask("train", train);
    d.SetMask("valid", valid);
    std::printf("%s: mask/train %zu demos, mask/valid %zu demos\n", o.file.c_str(), train.size(), valid.size());
    return 0;
  }
  throw UsageError("dataset: unknown action '" + o.action + "' (info, validate, replay, delete, split)");
}

}  // namespace pac
