// pipeline: the whole method headless, per task: expert demonstrations, the
// prior, the posterior, the final bound, the evaluation; then the report.
// Each stage that finished leaves OUT/TASK/STAGE.done next to its output and
// is skipped next time; a stage cut short resumes where it stopped (the
// verbs' own resume); a stage that runs again makes the later stages'
// outputs stale, and they are moved aside to NAME.old and redone. The report
// is rewritten as each task finishes, so a run of hours shows the tasks done
// so far (and what is still to come) long before its end. With --mpi
// under mpirun, rank 0 runs all of this and has the other ranks join it for
// the stages that split rollouts (posterior, bound).
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <exception>
#include <fstream>
#include <functional>

#include "app/mpi_job.h"
#include "app/verbs.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"
#include "core/util/log.h"
#include "ui/report.h"

namespace pac {
namespace {

// What one task runs under a preset.
struct TaskPlan {
  std::string task;
  std::int64_t demo_envs = 0;
  int per_env = 1;
  PriorTrainingConfig prior;
  NesConfig posterior;
  long long bound_samples = 0;  // M, rollouts per training environment (independent estimator)
  std::int64_t test_envs = 0;
  nlohmann::json ToJson() const {
    // The camera and the expert are part of what the demos are: a task camera
    // or an expert changed since redoes them (and so all after). The expert's
    // version is named only from 2 on, so folders of the unchanged experts stay valid.
    const auto t = MakeTask(task);
    nlohmann::json demos{{"envs", {0, demo_envs}}, {"per_env", per_env}, {"stream", kDemoStream}, {"observation_camera", ObservationCameraJson(*t)}};
    if (t->expert_version() > 1) demos["expert_version"] = t->expert_version();
    return {{"task", task},
            {"demos", demos},
            {"prior", prior.ToJson()},
            {"posterior", posterior.ToJson()},
            {"bound", {{"estimator", "independent"}, {"samples_per_env", bound_samples}, {"delta", 0.009}, {"delta_prime", 0.001}}},
            {"eval", {{"envs", {0, test_envs}}, {"stream", kTestStream}}}};
  }
};

// The paper's sizes (docs/PACBAYES.md), and our prior settings per task
// (docs/LEARNING.md); or a few minutes' worth. The test sizes are fixed here,
// before any result is seen, and the report prints them.
TaskPlan Plan(const std::string& task, const std::string& preset) {
  TaskPlan p;
  p.task = task;
  const bool paper = preset == "paper";
  if (task == "grasp") {
    p.demo_envs = paper ? 60 : 6;
    p.per_env = 5;
    p.prior.epochs = paper ? 350 : 30;
    p.prior.kl_anneal_epochs = paper ? 60 : 10;
    p.bound_samples = paper ? 20 : 4;  // N m = 10000: the paper's L for grasping
    p.test_envs = paper ? 500 : 48;    // the paper's 500
  } else if (task == "nav") {
    p.demo_envs = paper ? 100 : 8;
    p.per_env = 2;
    p.prior.epochs = paper ? 14 : 6;
    p.prior.kl_weight = 0.5;
    p.prior.kl_anneal_epochs = paper ? 5 : 2;
    p.prior.final_lr_fraction = 0.1;
    p.bound_samples = paper ? 50 : 4;  // N m = 25000: the paper's L for navigation
    p.test_envs = paper ? 2000 : 48;   // fixed before any result is seen: the paper's 2000
  } else {  // push-easy, push-hard
    p.demo_envs = paper ? 150 : 8;
    p.per_env = 2;
    p.prior.epochs = paper ? 20 : 8;
    p.prior.batch_size = 16;
    p.prior.kl_anneal_epochs = paper ? 10 : 2;
    p.bound_samples = paper ? 50 : 4;  // N m = 25000: the paper's L for pushing
    p.test_envs = paper ? 2000 : 48;   // the paper's 2000
  }
  p.posterior.n_envs = paper ? 500 : 32;
  p.posterior.epochs = paper ? 50 : 5;
  return p;
}

using Clock = std::chrono::steady_clock;

// What rank 0 tells the other ranks: join stage `stage` of task `task` (a
// code above 0), or stop with exit code -code (0 or below).
constexpr std::size_t kStagesPerCode = 8;
int JoinCode(std::size_t task, std::size_t stage) { return 1 + static_cast<int>(task * kStagesPerCode + stage); }
std::size_t CodeTask(int code) { return static_cast<std::size_t>(code - 1) / kStagesPerCode; }
std::size_t CodeStage(int code) { return static_cast<std::size_t>(code - 1) % kStagesPerCode; }

class TaskPipeline {
 public:
  // `mpi`: the job whose ranks join the stages that split rollouts (null: one process).
  TaskPipeline(const std::filesystem::path& out, TaskPlan plan, int threads, const MpiJob* mpi = nullptr, std::size_t task_index = 0)
      : dir_(out / plan.task), plan_(std::move(plan)), threads_(threads), mpi_(mpi), task_index_(task_index) {
    std::filesystem::create_directories(dir_);
  }

  // On rank 0 (or alone): 0 when every stage is done, else the failing
  // stage's exit code (130: cancelled).
  int Run() {
    const std::vector<Stage> stages = Stages();
    bool redo_rest = false;
    for (std::size_t i = 0; i < stages.size(); ++i) {
      const Stage& s = stages[i];
      const auto marker = dir_ / (s.name + ".done");
      const nlohmann::json key = StageKey(stages, i);
      const bool done = !redo_rest && std::filesystem::exists(marker) && std::filesystem::exists(s.output) && MarkerMatches(marker, key);
      if (done) {
        std::fprintf(stderr, "pipeline %s: stage %zu/%zu %s: done (%s)\n", plan_.task.c_str(), i + 1, stages.size(), s.name.c_str(), marker.c_str());
        continue;
      }
      if (std::filesystem::exists(marker)) {
        // Finished once, but its output or its settings are gone: redone, and so are the stages after it.
        std::filesystem::remove(marker);
        redo_rest = true;
      }
      if (redo_rest) MoveAsideFrom(stages, i);
      ran_ = true;
      const bool joined = mpi_ != nullptr && s.every_rank;
      std::fprintf(stderr, "pipeline %s: stage %zu/%zu %s%s\n", plan_.task.c_str(), i + 1, stages.size(), s.name.c_str(),
                   joined ? (" on " + std::to_string(mpi_->size()) + " MPI ranks").c_str() : "");
      if (joined) mpi_->ShareFromRoot(JoinCode(task_index_, i));  // after the move aside: the ranks read what rank 0 left
      const auto t0 = Clock::now();
      const int rc = s.run();
      if (rc != 0) return rc;
      const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
      WriteJsonAtomically(marker, {{"stage", s.name}, {"settings", key}, {"seconds", seconds}});
      redo_rest = true;  // what follows was made from the old output, if anything
    }
    return 0;
  }

  // Whether Run() ran a stage rather than finding every one done.
  bool ran() const { return ran_; }

  // On another rank: its part of stage `i`, which rank 0 runs at the same time.
  int Join(std::size_t i) const {
    const std::vector<Stage> stages = Stages();
    if (i >= stages.size() || !stages[i].every_rank) throw std::logic_error("pipeline: rank 0 asked to join stage " + std::to_string(i));
    return stages[i].run();
  }

 private:
  struct Stage {
    std::string name;
    std::filesystem::path output;
    std::function<int()> run;
    bool every_rank = false;  // with MPI: every rank runs it (its rollouts split over them)
  };

  std::vector<Stage> Stages() const {
    const std::filesystem::path demos = dir_ / "demos.hdf5", prior = dir_ / "prior", posterior = dir_ / "posterior";
    return {
        {"demos", demos, [=, this] {
           CollectVerbOptions c;
           c.task = plan_.task;
           c.expert = true;
           c.envs = "0:" + std::to_string(plan_.demo_envs);
           c.per_env = plan_.per_env;
           c.seed = kDemoStream;
           c.out = demos.string();
           c.resume = std::filesystem::exists(demos);
           return RunCollectVerb(c);
         }},
        {"prior", prior / "prior.json", [=, this] {
           TrainPriorVerbOptions t;
           t.task = plan_.task;
           t.dataset = demos.string();
           t.out = prior.string();
           t.config = plan_.prior;
           return RunTrainPriorVerb(t);
         }},
        {"posterior", posterior / "posterior.json", [=, this] {
           TrainPosteriorVerbOptions t;
           t.task = plan_.task;
           t.checkpoint = prior.string();
           t.out = posterior.string();
           t.config = plan_.posterior;
           t.threads = threads_;
           t.mpi = mpi_ != nullptr;
           return RunTrainPosteriorVerb(t);
         }, true},
        {"bound", posterior / "certificate.json", [=, this] {
           BoundVerbOptions b;
           b.posterior = posterior.string();
           b.samples = plan_.bound_samples;
           b.threads = threads_;
           b.mpi = mpi_ != nullptr;
           return RunPosteriorBoundVerb(b);
         }, true},
        {"eval", posterior / "results.json", [=, this] {
           EvalVerbOptions e;
           e.posterior = posterior.string();
           e.task = plan_.task;
           e.envs = "0:" + std::to_string(plan_.test_envs);
           e.threads = threads_;
           return RunEvalVerb(e);
         }},
    };
  }

  // The settings stage i's output depends on: its own and the earlier stages'.
  nlohmann::json StageKey(const std::vector<Stage>& stages, std::size_t i) const {
    const nlohmann::json all = plan_.ToJson();
    nlohmann::json key{{"task", plan_.task}};
    for (std::size_t k = 0; k <= i; ++k) key[stages[k].name] = all.at(stages[k].name);
    return key;
  }

  static bool MarkerMatches(const std::filesystem::path& marker, const nlohmann::json& key) {
    try {
      nlohmann::json j;
      std::ifstream(marker) >> j;
      return j.at("settings") == key;
    } catch (const std::exception&) {
      return false;
    }
  }

  // The outputs of stage `first` and later ones (files, or the prior's and
  // posterior's folders), moved to NAME.old: stale, but kept rather than lost.
  void MoveAsideFrom(const std::vector<Stage>& stages, std::size_t first) const {
    for (std::size_t k = first; k < stages.size(); ++k) {
      std::filesystem::remove(dir_ / (stages[k].name + ".done"));
      std::filesystem::path target = stages[k].output;
      if (stages[k].name == "prior" || stages[k].name == "posterior") target = target.parent_path();
      if (!std::filesystem::exists(target)) continue;
      const auto old = std::filesystem::path(target.string() + ".old");
      std::filesystem::remove_all(old);
      std::filesystem::rename(target, old);
      LogInfo("pipeline: " + target.string() + " is stale (an earlier stage or its settings changed): moved to " + old.string());
    }
  }

  std::filesystem::path dir_;
  TaskPlan plan_;
  int threads_ = 0;
  const MpiJob* mpi_ = nullptr;
  std::size_t task_index_ = 0;
  bool ran_ = false;
};

}  // namespace

int RunPipelineVerb(const PipelineVerbOptions& o) {
  if (o.preset != "smoke" && o.preset != "paper") throw UsageError("--preset " + o.preset + ": smoke or paper");
  std::vector<std::string> tasks;
  if (o.task == "all") {
    tasks = {"grasp", "push-easy", "nav"};
  } else {
    const auto names = TaskNames();
    if (std::find(names.begin(), names.end(), o.task) == names.end()) throw UsageError("--task " + o.task + ": grasp, push-easy, push-hard, nav or all");
    tasks = {o.task};
  }
  const std::filesystem::path out(o.out);
  const std::unique_ptr<MpiJob> mpi = o.mpi ? std::make_unique<MpiJob>() : nullptr;
  if (mpi && !mpi->root()) {
    // Rank 0 decides what runs; this rank joins the stages it is asked to.
    // A SIGINT sent to every rank (pkill -INT, a scheduler) is rank 0's to
    // act on between stages; within one, the verbs stop every rank together
    // (so this rank's exit code is rank 0's, which it sends at the end).
    const auto previous = std::signal(SIGINT, SIG_IGN);
    for (;;) {
      const int code = mpi->ShareFromRoot(0);
      if (code <= 0) {
        std::signal(SIGINT, previous);
        return -code;
      }
      const std::size_t task = CodeTask(code);
      if (task >= tasks.size()) throw std::logic_error("pipeline: rank 0 named task " + std::to_string(task));
      TaskPipeline(out, Plan(tasks[task], o.preset), o.threads, mpi.get(), task).Join(CodeStage(code));
    }
  }
  std::filesystem::create_directories(out);
  nlohmann::json settings = nlohmann::json::object();
  for (const std::string& task : tasks) settings[task] = Plan(task, o.preset).ToJson();
  const auto t0 = Clock::now();
  // The report of the first `done` tasks, the rest named as still to come.
  const auto report = [&](std::size_t done) {
    ReportOptions r;
    r.out = out;
    r.tasks.assign(tasks.begin(), tasks.begin() + static_cast<std::ptrdiff_t>(done));
    r.pending.assign(tasks.begin() + static_cast<std::ptrdiff_t>(done), tasks.end());
    r.preset = o.preset;
    r.settings = settings;
    r.threads = o.threads;
    r.sample_envs = o.preset == "paper" ? 3 : 1;
    r.scan_envs = o.preset == "paper" ? 50 : 8;
    r.samples = o.preset == "paper" ? 10 : 4;
    return WriteReport(r);
  };
  const auto joined = [](const std::vector<std::string>& names, std::size_t from, std::size_t to) {
    std::string s;
    for (std::size_t k = from; k < to; ++k) s += (s.empty() ? "" : ", ") + names[k];
    return s;
  };
  // The other ranks, told to stop with this exit code (what rank 0 returns).
  const auto finish = [&](int rc) {
    if (mpi) mpi->ShareFromRoot(-rc);
    return rc;
  };
  std::size_t reported = 0;  // the tasks in the report this run wrote
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    const std::string& task = tasks[k];
    TaskPipeline pipeline(out, Plan(task, o.preset), o.threads, mpi.get(), k);
    const int rc = pipeline.Run();
    if (rc != 0) {
      if (rc == 130) std::fprintf(stderr, "pipeline: cancelled in %s; run the same command again to resume\n", task.c_str());
      if (reported > 0) std::fprintf(stderr, "pipeline: %s has the report of %s\n", (out / "index.html").c_str(), joined(tasks, 0, reported).c_str());
      return finish(rc);
    }
    // A task just finished and others are to come: the report now, rather
    // than hours later (a resumed run whose task was done has it already).
    // One that fails costs the tasks still to come nothing: it is said, and
    // the final report tries again (and fails the run if it fails too).
    if (k + 1 < tasks.size() && pipeline.ran()) {
      std::fprintf(stderr, "pipeline: report of %s (%s still to come)\n", joined(tasks, 0, k + 1).c_str(), joined(tasks, k + 1, tasks.size()).c_str());
      try {
        report(k + 1);
        reported = k + 1;
        std::fprintf(stderr, "pipeline: report: %s\n", (out / "index.html").c_str());
      } catch (const std::exception& e) {
        std::fprintf(stderr, "pipeline: warning: the report of %s failed (%s); going on with %s\n", joined(tasks, 0, k + 1).c_str(), e.what(),
                     tasks[k + 1].c_str());
      }
    }
  }
  finish(0);  // the report is rank 0's alone
  std::fprintf(stderr, "pipeline: report\n");
  report(tasks.size());
  std::printf("%s", [&] {
    std::ifstream in(out / "results.md");
    return std::string(std::istreambuf_iterator<char>(in), {});
  }().c_str());
  std::printf("report: %s (%.0f s)\n", (out / "index.html").c_str(), std::chrono::duration<double>(Clock::now() - t0).count());
  return 0;
}

}  // namespace pac
