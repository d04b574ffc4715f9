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
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <exception>
#include <fstream>
#include <functional>
#include <mutex>
#include <sstream>
#include <thread>

#include <unistd.h>

#include "app/mpi_job.h"
#include "app/verbs.h"
#include "core/tasks/operator.h"
#include "core/util/assets.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"
#include "core/util/json_read.h"
#include "core/util/log.h"
#include "core/util/allocator.h"
#include "core/util/progress_line.h"
#include "ui/report.h"

namespace pac {
namespace {

// What one task runs under a preset.
struct TaskPlan {
  std::string task;       // where the posterior runs: its training, bound and test environments
  std::string demo_task;  // where the demonstrations are recorded: task, or another (demos.task: a shifted regime)
  std::int64_t demo_envs = 0;
  int per_env = 1;
  bool operator_demos = false;  // demos.source "operator": the simulated person's (docs/OPERATOR.md), not the expert's
  PriorTrainingConfig prior;
  NesConfig posterior;
  long long bound_samples = 0;  // M, rollouts per training environment (independent estimator)
  std::int64_t test_envs = 0;
  nlohmann::json ToJson() const {
    // The camera and the expert are part of what the demos are: a task camera
    // or an expert changed since redoes them (and so all after). The expert's
    // version is named only from 2 on, so folders of the unchanged experts stay valid.
    const auto t = MakeTask(demo_task);
    nlohmann::json demos{{"envs", {0, demo_envs}}, {"per_env", per_env}, {"stream", kDemoStream}, {"observation_camera", ObservationCameraJson(*t)}};
    if (demo_task != task) demos["task"] = demo_task;  // named only where it differs: older folders' markers stay valid
    if (operator_demos) {
      // The operator's every parameter is part of what its demos are: a changed default redoes them.
      demos["source"] = kOperatorSource;
      demos["operator"] = {{"config", OperatorConfig{}.ToJson()}, {"seed", 0}};
    } else if (t->expert_version() > 1) {
      demos["expert_version"] = t->expert_version();
    }
    return {{"task", task},
            {"demos", demos},
            {"prior", prior.ToJson()},
            {"posterior", posterior.ToJson()},
            {"bound", {{"estimator", "independent"}, {"samples_per_env", bound_samples}, {"delta", 0.009}, {"delta_prime", 0.001}}},
            {"eval", {{"envs", {0, test_envs}}, {"stream", kTestStream}}}};
  }
};

// A preset: what each task runs (assets/presets/NAME.json, or a file of
// that form): the paper's sizes (docs/PACBAYES.md) and our prior settings
// per task (docs/LEARNING.md), or a few minutes' worth. The test sizes are
// fixed there, before any result is seen, and the report prints them.
class Preset {
 public:
  explicit Preset(const std::string& name_or_file) : name_(name_or_file) {
    file_ = name_or_file.find('/') != std::string::npos || name_or_file.ends_with(".json")
                ? std::filesystem::path(name_or_file)
                : AssetDir() / "presets" / (name_or_file + ".json");
    if (!std::filesystem::is_regular_file(file_)) {
      throw UsageError("--preset " + name_or_file + ": no preset file " + file_.string() + " (smoke, paper, or a preset JSON file)");
    }
    try {
      json_ = nlohmann::json::parse(ReadTextFile(file_));
      Only(json_, "", {"preset", "regime", "about", "report", "posterior", "tasks"});
      if (json_.contains("regime")) {
        // A regime is a preset of one task, named as its file is.
        if (!json_.at("regime").is_string() || json_.at("regime").get<std::string>() != file_.stem().string()) {
          throw UsageError("'regime' must be the file's name, \"" + file_.stem().string() + "\"");
        }
        if (json_.at("tasks").size() != 1) throw UsageError("a regime holds one task, not " + std::to_string(json_.at("tasks").size()));
      }
      Only(json_.at("report"), "report", {"sample_envs", "scan_envs", "samples"});
      Only(json_.at("posterior"), "posterior", {"n_envs", "epochs"});
      if (!json_.at("tasks").is_object() || json_.at("tasks").empty()) throw UsageError("'tasks' holds no task");
      for (const auto& [task, t] : json_.at("tasks").items()) {
        Only(t, "tasks." + task, {"demos", "prior", "bound_samples_per_env", "test_envs", "why"});
        Only(t.at("demos"), "tasks." + task + ".demos", {"envs", "per_env", "source", "task"});
        Only(t.at("prior"), "tasks." + task + ".prior", {"epochs", "batch_size", "kl_weight", "kl_anneal_epochs", "final_lr_fraction"});
        Plan(task);  // every number read and checked now, before any stage runs
      }
      Report();
    } catch (const UsageError& e) {
      throw UsageError("preset " + file_.string() + ": " + e.what());
    } catch (const std::exception& e) {  // JSON: a parse error, a missing key, a wrong type
      throw UsageError("preset " + file_.string() + ": " + e.what());
    }
  }

  const std::string& name() const { return name_; }
  const std::filesystem::path& file() const { return file_; }
  bool regime() const { return json_.contains("regime"); }
  // The tasks it holds, in the file's order.
  std::vector<std::string> tasks() const {
    std::vector<std::string> out;
    for (const auto& [task, t] : json_.at("tasks").items()) out.push_back(task);
    return out;
  }

  TaskPlan Plan(const std::string& task) const {
    const auto& tasks = json_.at("tasks");
    if (!tasks.contains(task)) throw UsageError("preset " + file_.string() + " has no settings for task " + task);
    const auto& t = tasks.at(task);
    TaskPlan p;
    p.task = task;
    p.demo_task = t.at("demos").value("task", task);
    try {
      RequireDeployable(PriorArchFor(p.demo_task), task);  // names an unknown task, or one whose prior cannot run on this one
    } catch (const PriorError& e) {
      throw UsageError("tasks." + task + ".demos.task: " + e.what());
    }
    p.demo_envs = Int(t.at("demos"), "envs", 1, 1000000);
    p.per_env = static_cast<int>(Int(t.at("demos"), "per_env", 1, 100));
    const std::string source = t.at("demos").value("source", std::string("expert"));
    if (source != "expert" && source != kOperatorSource) throw UsageError("tasks." + task + ".demos.source is '" + source + "', not expert or operator");
    p.operator_demos = source == kOperatorSource;
    if (p.operator_demos && !MakeTask(p.demo_task)->MakeOperatorIntent()) {
      throw UsageError("tasks." + task + ".demos.source: the " + p.demo_task + " task has no operator model");
    }
    const auto& prior = t.at("prior");
    p.prior.epochs = static_cast<int>(Int(prior, "epochs", 1, 100000));
    if (prior.contains("batch_size")) p.prior.batch_size = static_cast<int>(Int(prior, "batch_size", 1, 100000));
    if (prior.contains("kl_weight")) p.prior.kl_weight = Real(prior, "kl_weight", 0.0, 100.0);
    if (prior.contains("kl_anneal_epochs")) p.prior.kl_anneal_epochs = static_cast<int>(Int(prior, "kl_anneal_epochs", 0, 100000));
    if (prior.contains("final_lr_fraction")) p.prior.final_lr_fraction = Real(prior, "final_lr_fraction", 0.0, 1.0);
    p.bound_samples = Int(t, "bound_samples_per_env", 1, 100000);
    p.test_envs = Int(t, "test_envs", 1, 10000000);
    p.posterior.n_envs = Int(json_.at("posterior"), "n_envs", 1, 10000000);
    p.posterior.epochs = static_cast<int>(Int(json_.at("posterior"), "epochs", 1, 100000));
    return p;
  }

  // The report's samples figures: how many, among how many test environments, with K policies each.
  struct ReportSizes {
    int sample_envs = 1, scan_envs = 8, samples = 4;
  };
  ReportSizes Report() const {
    const auto& r = json_.at("report");
    ReportSizes s;
    s.sample_envs = static_cast<int>(Int(r, "sample_envs", 0, 100));
    s.scan_envs = static_cast<int>(Int(r, "scan_envs", 1, 100000));
    s.samples = static_cast<int>(Int(r, "samples", 1, 1000));
    if (s.sample_envs > s.scan_envs) throw UsageError("report.sample_envs is more than report.scan_envs");
    return s;
  }

 private:
  // A key the preset does not know is a typo that would silently keep a default: refused.
  static void Only(const nlohmann::json& j, const std::string& where, std::initializer_list<const char*> keys) {
    if (!j.is_object()) throw UsageError((where.empty() ? std::string("the file") : "'" + where + "'") + " is not a JSON object");
    for (const auto& [k, v] : j.items()) {
      if (std::none_of(keys.begin(), keys.end(), [&](const char* known) { return k == known; })) {
        throw UsageError("unknown key '" + (where.empty() ? k : where + "." + k) + "'");
      }
    }
  }
  static long long Int(const nlohmann::json& parent, const char* key, long long lo, long long hi) {
    const nlohmann::json& v = parent.at(key);
    const bool integer = v.is_number_integer();
    const long long n = integer ? AsInteger<long long>(v, key) : 0;  // no float cast to an integer, no wrap
    if (!integer || n < lo || n > hi) {
      throw UsageError(std::string(key) + " = " + v.dump() + " is not an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    return n;
  }
  static double Real(const nlohmann::json& parent, const char* key, double lo, double hi) {
    const nlohmann::json& v = parent.at(key);
    if (!v.is_number() || !(v.get<double>() >= lo && v.get<double>() <= hi)) {
      throw UsageError(std::string(key) + " = " + v.dump() + " is not a number in [" + Sprintf("%g", lo) + ", " + Sprintf("%g", hi) + "]");
    }
    return v.get<double>();
  }

  std::string name_;
  std::filesystem::path file_;
  nlohmann::json json_;
};

using Clock = std::chrono::steady_clock;

// What rank 0 tells the other ranks: join stage `stage` of task `task` (a
// code above 0), or stop with exit code -code (0 or below).
constexpr std::size_t kStagesPerCode = 8;
int JoinCode(std::size_t task, std::size_t stage) { return 1 + static_cast<int>(task * kStagesPerCode + stage); }
std::size_t CodeTask(int code) { return static_cast<std::size_t>(code - 1) / kStagesPerCode; }
std::size_t CodeStage(int code) { return static_cast<std::size_t>(code - 1) % kStagesPerCode; }

// How long a stage took over all its runs. While it is unfinished,
// OUT/TASK/STAGE.time holds its settings, the seconds its runs have taken so
// far and how many runs there were; it is rewritten as a run starts, every
// 30 s and as it ends, so a kill loses at most 30 s of the count. A stage's
// runs add up only while its settings stay the same (the stage resumes then);
// the marker takes the sum over when the stage finishes. A run of hours
// stopped and resumed over several sessions so still says what it cost.
class StageClock {
 public:
  StageClock(std::filesystem::path file, nlohmann::json key) : file_(std::move(file)), key_(std::move(key)) {
    try {
      nlohmann::json j;
      std::ifstream(file_) >> j;
      if (j.at("settings") == key_) {
        before_ = j.at("seconds").get<double>();
        runs_ = j.at("runs").get<int>();
      }
    } catch (const std::exception&) {
      // None yet, or unreadable: the count starts here.
    }
    ++runs_;
    Save();
    ticker_ = std::thread([this] {
      std::unique_lock<std::mutex> lock(mutex_);
      while (!stop_) {
        if (!woken_.wait_for(lock, std::chrono::seconds(30), [this] { return stop_; })) SaveLocked();
      }
    });
  }
  StageClock(const StageClock&) = delete;
  StageClock& operator=(const StageClock&) = delete;
  ~StageClock() {
    Stop();
    if (!finished_) Save();  // cut short (cancelled, failed): the next run adds to this
  }

  // The stage is done: its marker gets these (the file goes once the marker is written).
  nlohmann::json Finish() {
    Stop();
    finished_ = true;
    const double last = ThisRun();
    return {{"seconds", before_ + last}, {"runs", runs_}, {"seconds_last_run", last}};
  }

 private:
  double ThisRun() const { return std::chrono::duration<double>(Clock::now() - t0_).count(); }
  void Save() {
    std::lock_guard<std::mutex> lock(mutex_);
    SaveLocked();
  }
  // A clock that cannot write (a full disk) costs the count, not the stage: said once, then quiet.
  void SaveLocked() {
    try {
      WriteJsonAtomically(file_, {{"settings", key_}, {"seconds", before_ + ThisRun()}, {"runs", runs_}});
    } catch (const std::exception& e) {
      if (!warned_) LogWarning("pipeline: could not save the stage's time in " + file_.string() + " (" + e.what() + ")");
      warned_ = true;
    }
  }
  void Stop() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    woken_.notify_all();
    if (ticker_.joinable()) ticker_.join();
  }

  std::filesystem::path file_;
  nlohmann::json key_;
  Clock::time_point t0_ = Clock::now();
  double before_ = 0.0;
  int runs_ = 0;
  bool finished_ = false;
  bool warned_ = false;
  std::mutex mutex_;
  std::condition_variable woken_;
  bool stop_ = false;
  std::thread ticker_;
};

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
      const auto marker = MarkerFile(s.name);
      const nlohmann::json key = StageKey(stages, i);
      const bool done = !redo_rest && std::filesystem::exists(marker) && std::filesystem::exists(s.output) && MarkerMatches(marker, key);
      if (done) {
        std::filesystem::remove(ClockFile(s.name));  // left if a run ended between the marker and its removal
        Say("pipeline %s: stage %zu/%zu %s: done (%s)\n", plan_.task.c_str(), i + 1, stages.size(), s.name.c_str(), marker.c_str());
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
      Say("pipeline %s: stage %zu/%zu %s%s\n", plan_.task.c_str(), i + 1, stages.size(), s.name.c_str(),
                   joined ? (" on " + std::to_string(mpi_->size()) + " MPI ranks").c_str() : "");
      if (joined) mpi_->ShareFromRoot(JoinCode(task_index_, i));  // after the move aside: the ranks read what rank 0 left
      StageClock clock(ClockFile(s.name), key);
      const int rc = s.run();
      ReturnFreeMemory();  // the stage's peak (a prior's demos and batches) is not held through the next
      if (rc != 0) return rc;
      nlohmann::json finished{{"stage", s.name}, {"settings", key}};
      finished.update(clock.Finish());
      WriteJsonAtomically(marker, finished);
      std::filesystem::remove(ClockFile(s.name));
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
           c.task = plan_.demo_task;
           c.expert = !plan_.operator_demos;
           c.operator_model = plan_.operator_demos;
           c.envs = "0:" + std::to_string(plan_.demo_envs);
           c.per_env = plan_.per_env;
           c.seed = kDemoStream;
           c.out = demos.string();
           c.resume = std::filesystem::exists(demos);
           return RunCollectVerb(c);
         }},
        {"prior", prior / "prior.json", [=, this] {
           TrainPriorVerbOptions t;
           t.task = plan_.demo_task;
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

  // A finished stage's marker, and an unfinished one's clock (StageClock).
  std::filesystem::path MarkerFile(const std::string& stage) const { return dir_ / (stage + ".done"); }
  std::filesystem::path ClockFile(const std::string& stage) const { return dir_ / (stage + ".time"); }

  // The outputs of stage `first` and later ones (files, or the prior's and
  // posterior's folders), moved to NAME.old: stale, but kept rather than lost.
  void MoveAsideFrom(const std::vector<Stage>& stages, std::size_t first) const {
    for (std::size_t k = first; k < stages.size(); ++k) {
      std::filesystem::remove(MarkerFile(stages[k].name));
      std::filesystem::remove(ClockFile(stages[k].name));  // the redone stage's time starts again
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

// The regimes --regime or --regimes names, each read and checked.
std::vector<Preset> Regimes(const PipelineVerbOptions& o) {
  const std::filesystem::path dir = AssetDir() / "regimes";
  std::vector<std::string> names;
  if (!o.regime.empty()) {
    names.push_back(o.regime);
  } else if (o.regimes == "all") {
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
      if (e.path().extension() == ".json") names.push_back(e.path().stem().string());
    }
    std::sort(names.begin(), names.end());
  } else {
    std::stringstream list(o.regimes);
    for (std::string n; std::getline(list, n, ',');) {
      if (!n.empty()) names.push_back(n);
    }
  }
  if (names.empty()) throw UsageError("--regimes: name the regimes (all, or NAME,NAME; " + dir.string() + " holds them)");
  std::vector<Preset> out;
  for (const auto& n : names) {
    const bool file = n.find('/') != std::string::npos || n.ends_with(".json");
    if (!file && !std::filesystem::is_regular_file(dir / (n + ".json"))) {
      throw UsageError("--regime " + n + ": no regime file " + (dir / (n + ".json")).string() + " (the regimes: " + dir.string() + ")");
    }
    out.emplace_back(file ? n : (dir / (n + ".json")).string());
    if (!out.back().regime()) throw UsageError("--regime " + n + ": " + out.back().file().string() + " is a preset, not a regime (it has no 'regime' name)");
  }
  return out;
}

}  // namespace

namespace {
// While it lives (and `on`), what is written to stdout goes to stderr.
class StdoutToStderr {
 public:
  explicit StdoutToStderr(bool on) {
    if (!on) return;
    std::fflush(stdout);
    saved_ = ::dup(STDOUT_FILENO);
    if (saved_ >= 0) ::dup2(STDERR_FILENO, STDOUT_FILENO);
  }
  ~StdoutToStderr() { Restore(); }
  StdoutToStderr(const StdoutToStderr&) = delete;
  StdoutToStderr& operator=(const StdoutToStderr&) = delete;
  void Restore() {
    if (saved_ < 0) return;
    std::fflush(stdout);
    ::dup2(saved_, STDOUT_FILENO);
    ::close(saved_);
    saved_ = -1;
  }

 private:
  int saved_ = -1;
};
}  // namespace

nlohmann::json AllRegimeSettings() {
  PipelineVerbOptions all;
  all.regimes = "all";
  nlohmann::json out = nlohmann::json::object();
  for (const Preset& r : Regimes(all)) out[r.file().stem().string()] = r.Plan(r.tasks().front()).ToJson();
  return out;
}

int RunPipelineVerb(const PipelineVerbOptions& o) {
  if (o.list && o.regime.empty() && o.regimes.empty()) throw UsageError("--list lists regimes: pass --regime NAME or --regimes all");
  if (!o.regime.empty() || !o.regimes.empty()) {
    // Every regime is read and checked before the first one runs.
    const std::vector<Preset> regimes = Regimes(o);
    if (o.json && !o.list && regimes.size() > 1) {
      throw UsageError("pipeline --json prints one run's results: with --regimes, each regime's are in OUT/NAME/results.json (or run them one by one with --regime NAME --json)");
    }
    if (o.list) {
      nlohmann::json j = nlohmann::json::array();
      for (const Preset& r : regimes) {
        j.push_back({{"regime", r.file().stem().string()}, {"file", r.file().string()}, {"settings", r.Plan(r.tasks().front()).ToJson()}});
      }
      std::printf("%s\n", j.dump(2).c_str());
      return 0;
    }
    for (const Preset& r : regimes) {
      PipelineVerbOptions one = o;
      one.regime.clear();
      one.regimes.clear();
      one.preset = r.file().string();
      one.task = r.tasks().front();
      if (!o.regimes.empty()) one.out = (std::filesystem::path(o.out) / r.file().stem()).string();
      Say("pipeline: regime %s (%s) into %s\n", r.file().stem().c_str(), one.task.c_str(), one.out.c_str());
      const int rc = RunPipelineVerb(one);
      if (rc != 0) return rc;
    }
    return 0;
  }
  const Preset preset(o.preset);
  // --json: stdout holds the one JSON object; meanwhile the stages' own summary lines (each verb's) go to stderr.
  StdoutToStderr stages_to_stderr(o.json);
  std::vector<std::string> tasks;
  if (o.task == "all") {
    tasks = PaperTasks();
  } else {
    // One task, or several separated by commas (`nav,push-hard`): run, and reported, in the order given.
    const auto names = TaskNames();
    std::stringstream list(o.task);
    for (std::string t; std::getline(list, t, ',');) {
      if (std::find(names.begin(), names.end(), t) == names.end()) throw UsageError("--task " + o.task + ": grasp, push-easy, push-hard, nav, a list of them separated by commas, or all");
      if (std::find(tasks.begin(), tasks.end(), t) != tasks.end()) throw UsageError("--task " + o.task + ": " + t + " is named twice");
      tasks.push_back(t);
    }
    if (tasks.empty()) throw UsageError("--task " + o.task + ": no task named");
  }
  for (const std::string& task : tasks) preset.Plan(task);  // a task the preset does not hold: refused before anything is written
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
      TaskPipeline(out, preset.Plan(tasks[task]), o.threads, mpi.get(), task).Join(CodeStage(code));
    }
  }
  std::filesystem::create_directories(out);
  nlohmann::json settings = nlohmann::json::object();
  for (const std::string& task : tasks) settings[task] = preset.Plan(task).ToJson();
  const auto t0 = Clock::now();
  // The report of the first `done` tasks, the rest named as still to come.
  const auto report = [&](std::size_t done) {
    ReportOptions r;
    r.out = out;
    r.tasks.assign(tasks.begin(), tasks.begin() + static_cast<std::ptrdiff_t>(done));
    r.pending.assign(tasks.begin() + static_cast<std::ptrdiff_t>(done), tasks.end());
    r.preset = o.preset;
    if (preset.regime()) r.regime = preset.file().stem().string();
    r.settings = settings;
    r.threads = o.threads;
    const Preset::ReportSizes sizes = preset.Report();
    r.sample_envs = sizes.sample_envs;
    r.scan_envs = sizes.scan_envs;
    r.samples = sizes.samples;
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
    TaskPipeline pipeline(out, preset.Plan(task), o.threads, mpi.get(), k);
    const int rc = pipeline.Run();
    if (rc != 0) {
      if (rc == 130) std::fprintf(stderr, "pipeline: cancelled in %s; run the same command again to resume\n", task.c_str());
      if (reported > 0) Say("pipeline: %s has the report of %s\n", (out / "index.html").c_str(), joined(tasks, 0, reported).c_str());
      return finish(rc);
    }
    // A task just finished and others are to come: the report now, rather
    // than hours later (a resumed run whose task was done has it already).
    // One that fails costs the tasks still to come nothing: it is said, and
    // the final report tries again (and fails the run if it fails too).
    if (k + 1 < tasks.size() && pipeline.ran()) {
      Say("pipeline: report of %s (%s still to come)\n", joined(tasks, 0, k + 1).c_str(), joined(tasks, k + 1, tasks.size()).c_str());
      try {
        report(k + 1);
        reported = k + 1;
        Say("pipeline: report: %s\n", (out / "index.html").c_str());
      } catch (const std::exception& e) {
        std::fprintf(stderr, "pipeline: warning: the report of %s failed (%s); going on with %s\n", joined(tasks, 0, k + 1).c_str(), e.what(),
                     tasks[k + 1].c_str());
      }
    }
  }
  finish(0);  // the report is rank 0's alone
  Say("pipeline: report\n");
  report(tasks.size());
  if (o.json) {
    // results.json as the report has it, with where the report is and how long this run took.
    stages_to_stderr.Restore();
    nlohmann::json j;
    std::ifstream(out / "results.json") >> j;
    j["report"] = (out / "index.html").string();
    j["seconds"] = std::chrono::duration<double>(Clock::now() - t0).count();
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("%s", [&] {
    std::ifstream in(out / "results.md");
    return std::string(std::istreambuf_iterator<char>(in), {});
  }().c_str());
  std::printf("report: %s (%.0f s)\n", (out / "index.html").c_str(), std::chrono::duration<double>(Clock::now() - t0).count());
  return 0;
}

}  // namespace pac
