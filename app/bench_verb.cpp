#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>
#include <sys/resource.h>
#include <unistd.h>

#include "app/verbs.h"
#include "core/util/allocator.h"
#include "core/util/log.h"
#include "core/render/renderer.h"
#include "core/sim/world.h"
#include "core/tasks/task.h"
#include "core/util/error.h"
#include "core/learn/prior.h"
#include "core/learn/rollout_pool.h"
#include "core/pacbayes/nes.h"
#include "datasets/recording.h"

namespace pac {
namespace {

using Clock = std::chrono::steady_clock;

// Runs `body` (one unit of work) repeatedly for about `seconds`, after a short
// warm-up; returns units per second.
template <typename F>
double Rate(double seconds, F&& body) {
  for (int i = 0; i < 5; ++i) body();
  std::int64_t n = 0;
  const auto start = Clock::now();
  double elapsed = 0.0;
  while (elapsed < seconds) {
    body();
    ++n;
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  }
  return static_cast<double>(n) / elapsed;
}

std::string CpuModel() {
  std::ifstream f("/proc/cpuinfo");
  for (std::string line; std::getline(f, line);) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "unknown";
}

nlohmann::json BenchRender(double seconds) {
  EglContext context;
  SceneDesc scene = LoadScene("tabletop");
  World world(scene);
  const auto poses = world.VisualPoses();
  Renderer renderer;
  renderer.SetScene(scene);
  RenderTarget target;
  DepthImage depth;
  nlohmann::json j{{"gfx", "egl"}, {"gl", context.description()}};
  for (const auto& [w, h] : {std::pair{150, 150}, std::pair{640, 480}}) {
    Camera camera = scene.GetCamera(kTaskCamera);
    camera.width = w;
    camera.height = h;
    // One frame: draw, then read the depth back to the CPU in metres.
    const double fps = Rate(seconds, [&] {
      renderer.Render(camera, poses, RenderOptions{}, target);
      target.ReadDepth(camera.near_m, camera.far_m, depth);
    });
    j["depth_fps_" + std::to_string(w) + "x" + std::to_string(h)] = fps;
  }
  return j;
}

nlohmann::json BenchPhysics(double seconds) {
  SceneDesc scene = LoadScene("tabletop");
  World world(scene);
  const double rate = Rate(seconds, [&] { world.Step(); });
  return {{"scene", "tabletop"}, {"bodies", world.num_bodies()},
          {"solver_iterations", scene.world.solver_iterations}, {"steps_per_second", rate},
          {"real_time_factor", rate * scene.world.time_step_s}};
}

double CpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Whole expert rollouts, each from building the environment to its cost:
// the median CPU (user + system) and wall seconds.
nlohmann::json BenchRollout(const std::string& task_name, int rollouts) {
  const auto task = MakeTask(task_name);
  EglContext context;
  Renderer renderer;
  std::vector<double> cpu, wall;
  std::int64_t steps = 0;
  for (int i = 0; i < rollouts; ++i) {
    const double c0 = CpuSeconds();
    const auto w0 = Clock::now();
    auto env = task->Make(task->Sample(0, i), &renderer);
    while (!env->done()) {
      env->Observe();
      env->Act(task->ExpertAction(*env, i % task->demos_per_env()));
    }
    steps += env->steps();
    cpu.push_back(CpuSeconds() - c0);
    wall.push_back(std::chrono::duration<double>(Clock::now() - w0).count());
  }
  nlohmann::json out{{"task", task_name}, {"rollouts", rollouts}, {"median_core_seconds", Median(cpu)},
                     {"median_wall_seconds", Median(wall)}, {"physics_steps_per_rollout", static_cast<double>(steps) / rollouts}};
  // A task that can turn in place (nav; push and grasp cannot): a whole
  // 100-step episode with an observation every step (nav's expert needs
  // about 40): build, then observe and turn 100 times.
  Twist yaw;
  yaw.angular.z() = 1.0;
  const Eigen::VectorXd turn = task->Make(task->Sample(0, 0), nullptr)->TwistAction(yaw);
  if (turn.size() > 0) {
    std::vector<double> cpu100;
    for (int i = 0; i < rollouts; ++i) {
      const double c0 = CpuSeconds();
      auto env = task->Make(task->Sample(0, i), &renderer);
      for (int k = 0; k < 100 && !env->done(); ++k) {
        env->Observe();
        env->Act(turn);
      }
      cpu100.push_back(CpuSeconds() - c0);
    }
    out["median_core_seconds_100_steps"] = Median(cpu100);
  }
  return out;
}

// `demos` expert demos (the expert's modes in turn over environments of the
// demonstration stream) appended to a new dataset `file`; returns how many
// succeeded and were written.
int CollectExpertDemos(const Task& task, int demos, const std::filesystem::path& file, Renderer& renderer) {
  RecordingPlan plan;
  plan.task = task.name();
  plan.env_end = (demos + task.demos_per_env() - 1) / task.demos_per_env();
  plan.per_env = task.demos_per_env();
  plan.source = "benchmark";
  plan.file = file;
  Dataset data = OpenForRecording(plan);
  int written = 0;
  for (int i = 0; i < demos; ++i) {
    auto env = task.Make(task.Sample(kDemoStream, i / task.demos_per_env()), &renderer);
    const DemoRecord r = RecordExpertEpisode(task, *env, i % task.demos_per_env());
    if (r.success) {
      data.Append(r);
      ++written;
    }
  }
  return written;
}

std::filesystem::path ScratchPath(const std::string& what) {
  return std::filesystem::temp_directory_path() / ("pacstudio-bench-" + what + "-" + std::to_string(::getpid()));
}

// Headless expert collection as 'collect' does it: `demos` demos written to
// a scratch dataset file, timed from the first environment to the last fsync.
nlohmann::json BenchCollect(const std::string& task_name, int demos) {
  const auto task = MakeTask(task_name);
  const auto file = ScratchPath("collect").replace_extension(".hdf5");
  std::filesystem::remove(file);
  EglContext context;
  Renderer renderer;
  const double c0 = CpuSeconds();
  const auto w0 = Clock::now();
  const int written = CollectExpertDemos(*task, demos, file, renderer);
  const double wall = std::chrono::duration<double>(Clock::now() - w0).count();
  const double cpu = CpuSeconds() - c0;
  const double mb = static_cast<double>(std::filesystem::file_size(file)) / 1e6;
  std::filesystem::remove(file);
  return {{"task", task_name}, {"episodes", demos}, {"demos_written", written}, {"wall_seconds", wall},
          {"core_seconds", cpu}, {"demos_per_minute", 60.0 * written / wall}, {"file_mb", mb}};
}

// Prior training throughput: `demos` expert demos collected to a scratch
// file, then the task's cVAE trained (PriorTrainer, the default settings) for
// about `seconds` with every core and again with one (the studio's job);
// training samples per second, the median over the epochs after the first.
nlohmann::json BenchTrainPrior(const std::string& task_name, int demos, double seconds) {
  const auto task = MakeTask(task_name);
  const auto dir = ScratchPath("train-prior");
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  int written = 0;
  {
    EglContext context;
    Renderer renderer;
    written = CollectExpertDemos(*task, demos, dir / "demos.hdf5", renderer);
  }
  nlohmann::json out{{"task", task_name}, {"demos", written}};
  for (const int threads : {static_cast<int>(std::max(1u, std::thread::hardware_concurrency())), 1}) {
    PriorTrainingConfig config;
    config.threads = threads;
    config.epochs = 100000;
    const auto folder = dir / ("prior-" + std::to_string(threads));
    PriorTrainer trainer(ReadDemoSet(dir / "demos.hdf5", config.seed, config.valid_fraction), folder, config);
    const auto end = Clock::now() + std::chrono::duration<double>(seconds);
    while (Clock::now() < end || trainer.epoch() < 3) trainer.RunEpoch();
    std::vector<double> rates;
    for (std::size_t e = 1; e < trainer.history().size(); ++e) rates.push_back(trainer.history()[e].samples_per_second);
    out["samples_per_epoch"] = trainer.train_samples();
    out["samples_per_second_threads_" + std::to_string(threads)] = Median(rates);
    out["epochs_threads_" + std::to_string(threads)] = trainer.epoch();
  }
  std::filesystem::remove_all(dir);
  return out;
}

// The same training measurement with glibc's own malloc, the path
// KeepLargeBlocksForReuse replaces (core/util/allocator.h): this binary run
// again with PACSTUDIO_MALLOC=system (the choice is made once, at the
// start of a process), its JSON read back.
nlohmann::json BenchTrainPriorWithSystemMalloc(const std::string& task_name, int demos, double seconds) {
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe");
  char s[64];
  std::snprintf(s, sizeof s, "%.17g", seconds);
  const std::string command = "PACSTUDIO_MALLOC=system '" + self.string() + "' --gfx egl --log-level quiet bench train-prior --task '" + task_name +
                              "' --rollouts " + std::to_string(demos) + " --seconds " + s;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) throw std::runtime_error("bench train-prior: cannot run " + command);
  std::string text;
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) text.append(buffer, n);
  const int status = ::pclose(pipe);
  if (status != 0) throw std::runtime_error("bench train-prior: '" + command + "' failed (status " + std::to_string(status) + ")");
  return nlohmann::json::parse(text).at("train_prior");
}

// The prior's decoder: one observation, and a batch of 64, median wall
// milliseconds over repeated calls (torch uses every core).
nlohmann::json BenchPrior(const std::string& checkpoint, double seconds) {
  const PriorPolicy prior = PriorPolicy::Load(checkpoint);
  const auto task = MakeTask(prior.arch().task);
  EglContext context;
  Renderer renderer;
  auto env = task->Make(task->Sample(kTestStream, 0), &renderer);
  const Observation o = env->Observe();
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(prior.arch().latent_dim);
  const auto time_ms = [&](auto&& call) {
    std::vector<double> ms;
    const auto end = Clock::now() + std::chrono::duration<double>(seconds);
    for (int i = 0; i < 5; ++i) call();
    while (Clock::now() < end || ms.size() < 10) {
      const auto t0 = Clock::now();
      call();
      ms.push_back(1000.0 * std::chrono::duration<double>(Clock::now() - t0).count());
    }
    return Median(ms);
  };
  const std::vector<const Observation*> batch(64, &o);
  const std::vector<Eigen::VectorXd> zs(64, z);
  const double single = time_ms([&] { prior.Act(o, z); });
  const double batched = time_ms([&] { prior.ActBatch(batch, zs); });
  const auto& history = prior.metadata().value("history", nlohmann::json::array());
  return {{"task", prior.arch().task}, {"checkpoint", checkpoint}, {"decoder_parameters", prior.decoder_parameters()},
          {"decoder_ms_one_observation", single}, {"decoder_ms_batch_of_64", batched},
          {"decoder_ms_per_observation_in_batch", batched / 64.0},
          {"training_samples_per_second_last_epoch", history.empty() ? 0.0 : history.back().value("samples_per_second", 0.0)}};
}

// One NES epoch (train-posterior's work: 2N rollouts of the prior's decoder
// through a RolloutPool with a worker per core, the gradient and the
// checkpoint) from the prior, in a scratch folder.
nlohmann::json BenchNesEpoch(const std::string& checkpoint, long long n_envs) {
  std::unique_ptr<RolloutPool> pool;
  pool = std::make_unique<RolloutPool>(checkpoint, kTrainStream, 0);
  const auto dir = ScratchPath("nes");
  std::filesystem::remove_all(dir);
  NesConfig config;
  config.n_envs = n_envs;
  config.epochs = 1;
  NesTrainer trainer(pool->latent_dim(), config, dir);
  const double c0 = CpuSeconds();
  const auto w0 = Clock::now();
  trainer.RunEpoch([&](const std::vector<CostQuery>& q, const std::atomic<bool>* cancel) { return pool->Costs(q, cancel); });
  const double wall = std::chrono::duration<double>(Clock::now() - w0).count(), cpu = CpuSeconds() - c0;
  std::filesystem::remove_all(dir);
  return {{"task", pool->task()}, {"n_envs", n_envs}, {"rollouts", 2 * n_envs}, {"threads", pool->threads()},
          {"epoch_wall_seconds", wall}, {"core_seconds_per_rollout", cpu / (2.0 * static_cast<double>(n_envs))},
          {"rollouts_per_second", 2.0 * static_cast<double>(n_envs) / wall}};
}

// The learned policy's rollouts through a RolloutPool (NES's and the bound's
// work), one at a time (batch 1, the path before lockstep batches) and in
// the default lockstep batch, side by side on the same queries: core-seconds
// per rollout and per decision with 1 worker, where a decision's time goes,
// and rollouts per second with 1 worker and with one per core. The queries
// are those of NES: each environment twice (its antithetic pair), so two
// latents share the first observation, as in training.
nlohmann::json BenchPolicyRollouts(const std::filesystem::path& prior, int rollouts) {
  nlohmann::json out;
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<CostQuery> q;
  for (const int batch : {1, DefaultRolloutBatch()}) {
    nlohmann::json b;
    for (const int threads : {1, cores}) {
      RolloutPool pool(prior, kTrainStream, threads);
      pool.set_batch(batch);
      if (q.empty()) {
        for (int i = 0; i < rollouts; ++i) q.push_back({i / 2, EpisodeLatent(kTrainStream, i, pool.latent_dim())});
      }
      const double c0 = CpuSeconds();
      const auto w0 = Clock::now();
      pool.Run(q);
      const double wall = std::chrono::duration<double>(Clock::now() - w0).count(), cpu = CpuSeconds() - c0;
      out["task"] = pool.task();
      b["rollouts_per_second_threads_" + std::to_string(threads)] = rollouts / wall;
      if (threads == 1) {
        b["core_seconds_per_rollout"] = cpu / rollouts;
        b["core_seconds_per_decision"] = cpu / static_cast<double>(std::max<long long>(1, pool.times().decisions));
        b["decisions_per_rollout"] = static_cast<double>(pool.times().decisions) / rollouts;
        b["time_per_decision"] = pool.times().ToJson().at("per_decision");
      }
    }
    out[batch == 1 ? "unbatched" : "batched"] = b;
    out[batch == 1 ? "unbatched" : "batched"]["batch"] = batch;
  }
  const double before = out["unbatched"]["core_seconds_per_decision"].get<double>(), after = out["batched"]["core_seconds_per_decision"].get<double>();
  out["core_seconds_per_decision_ratio"] = after > 0 ? before / after : 0.0;
  out["rollouts"] = rollouts;
  return out;
}

// A prior to measure with: the pipeline folder's, or a small one trained here
// (2 epochs on 4 expert demos; the same networks, so the same cost per step).
std::filesystem::path SuitePrior(const std::string& task_name, const std::string& pipeline, nlohmann::json& source) {
  if (!pipeline.empty()) {
    const auto dir = std::filesystem::path(pipeline) / task_name / "prior";
    if (!std::filesystem::exists(dir / "prior.json")) throw UsageError("bench --pipeline " + pipeline + ": no " + task_name + " prior at " + dir.string());
    source[task_name] = dir.string();
    return dir;
  }
  const auto dir = ScratchPath("suite-" + task_name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto task = MakeTask(task_name);
  {
    EglContext context;
    Renderer renderer;
    CollectExpertDemos(*task, 4, dir / "demos.hdf5", renderer);
  }
  PriorTrainingConfig config;
  config.epochs = 2;
  PriorTrainer trainer(ReadDemoSet(dir / "demos.hdf5", config.seed, config.valid_fraction), dir / "prior", config);
  while (!trainer.done()) trainer.RunEpoch();
  source[task_name] = "scratch: 2 epochs on 4 expert demos";
  return dir / "prior";
}

double PeakMemoryMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

// The whole suite: what the issue lists, for the three tasks.
nlohmann::json BenchSuite(const BenchVerbOptions& o) {
  nlohmann::json j{{"machine", {{"cpu", CpuModel()}, {"hardware_threads", std::thread::hardware_concurrency()}}},
                   {"seconds_per_figure", o.seconds}};
  const auto step = [](const std::string& what) { Say("bench: %s\n", what.c_str()); };
  step("render");
  j["render"] = BenchRender(o.seconds);
  step("physics");
  j["physics"] = BenchPhysics(o.seconds);
  const std::vector<std::string> tasks = PaperTasks();
  nlohmann::json source;
  for (const auto& t : tasks) {
    step("expert rollouts, " + t);
    j["expert_rollout"][t] = BenchRollout(t, o.rollouts);
    const auto prior = SuitePrior(t, o.pipeline, source);
    step("policy rollouts, " + t);
    j["policy_rollouts"][t] = BenchPolicyRollouts(prior, o.rollouts);
    step("decoder, " + t);
    j["decoder"][t] = BenchPrior(prior.string(), o.seconds);
    if (t == o.nes_task) {
      for (const long long n : o.nes_envs) {
        step("NES epoch, " + t + ", N = " + std::to_string(n));
        j["nes_epoch"].push_back(BenchNesEpoch(prior.string(), n));
      }
    }
    if (o.pipeline.empty()) std::filesystem::remove_all(prior.parent_path());  // the scratch prior, measured
  }
  j["priors"] = source;
  j["peak_memory_mb"] = PeakMemoryMb();
  return j;
}

}  // namespace

int RunBenchVerb(const BenchVerbOptions& o) {
  if (o.which == "rollout") {
    std::printf("%s\n", nlohmann::json{{"rollout", BenchRollout(o.task, o.rollouts)}}.dump(2).c_str());
    return 0;
  }
  if (o.which == "prior") {
    if (o.checkpoint.empty()) throw UsageError("bench prior needs --checkpoint DIR");
    std::printf("%s\n", nlohmann::json{{"prior", BenchPrior(o.checkpoint, o.seconds)}}.dump(2).c_str());
    return 0;
  }
  if (o.which == "nes") {
    if (o.checkpoint.empty()) throw UsageError("bench nes needs --checkpoint PRIOR");
    std::printf("%s\n", nlohmann::json{{"nes_epoch", BenchNesEpoch(o.checkpoint, o.rollouts)}}.dump(2).c_str());
    return 0;
  }
  if (o.which == "train-prior") {
    nlohmann::json j = BenchTrainPrior(o.task, o.rollouts, o.seconds);
    j["malloc"] = KeepingLargeBlocks() ? "large blocks kept" : "glibc's defaults";
    if (KeepingLargeBlocks()) {
      // Side by side, in this run: glibc's default treatment of large blocks, in a process of its own.
      Say("bench: train-prior again with PACSTUDIO_MALLOC=system (glibc's defaults)\n");
      j["system_malloc"] = BenchTrainPriorWithSystemMalloc(o.task, o.rollouts, o.seconds);
    }
    std::printf("%s\n", nlohmann::json{{"train_prior", j}}.dump(2).c_str());
    return 0;
  }
  if (o.which == "collect") {
    std::printf("%s\n", nlohmann::json{{"collect", BenchCollect(o.task, o.rollouts)}}.dump(2).c_str());
    return 0;
  }
  if (o.which == "all") {
    std::printf("%s\n", BenchSuite(o).dump(2).c_str());
    return 0;
  }
  if (o.which != "render" && o.which != "physics") {
    throw UsageError("unknown benchmark '" + o.which + "' (render, physics, rollout, collect, prior, train-prior, nes, or none for the whole suite)");
  }
  nlohmann::json j{{"machine", {{"cpu", CpuModel()}, {"hardware_threads", std::thread::hardware_concurrency()}}},
                   {"seconds_per_figure", o.seconds}};
  if (o.which == "render") j["render"] = BenchRender(o.seconds);
  if (o.which == "physics") j["physics"] = BenchPhysics(o.seconds);
  std::printf("%s\n", j.dump(2).c_str());
  return 0;
}

}  // namespace pac
