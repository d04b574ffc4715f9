#pragma once
// The command-line verbs. Each returns the process exit code; bad input is
// thrown as UsageError (exit 2), other failures as std::exception (exit 1).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/render/gl_context.h"
#include "core/learn/prior.h"
#include "core/pacbayes/nes.h"
#include "core/tasks/task.h"

namespace pac {

struct RenderVerbOptions {
  std::string scene = "tabletop";
  std::string camera = "task";
  std::string out_dir;
  int steps = 0;                     // physics steps before rendering
  std::optional<int> width, height;  // override the camera's size
  GraphicsMode gfx = GraphicsMode::kEgl;
  std::string task;                  // non-empty: render this task's observation instead of a scene
  std::int64_t env = 0;
  std::uint64_t seed = 0;
  TaskOptions task_options;          // --objects, --object-scale, --task-config
};
int RunRenderVerb(const RenderVerbOptions& options);

struct BenchVerbOptions {
  std::string which = "all";  // all (the suite) | render | physics | rollout | collect | prior | train-prior | nes
  double seconds = 2.0;       // measuring time per figure
  std::string task = "grasp"; // rollout: the task
  int rollouts = 30;          // rollout: how many
  std::string checkpoint;     // prior: a train-prior folder
  std::string pipeline;       // the suite: take the priors from this pipeline folder (DIR/TASK/prior)
  std::vector<long long> nes_envs{100, 500, 1000};  // the suite: N of the NES epochs timed
  std::string nes_task = "push-easy";               // the suite: the task of those epochs
};
int RunBenchVerb(const BenchVerbOptions& options);

struct InspectVerbOptions {
  std::string urdf;
  std::vector<std::string> search_paths;  // folders for package:// and relative meshes
  bool json = false;
};
int RunInspectVerb(const InspectVerbOptions& options);

// Environments A to B-1, from "A:B".
struct EnvRange {
  std::int64_t begin = 0, end = 0;
};
EnvRange ParseEnvRange(const std::string& text, const std::string& option = "--envs");  // Throws UsageError naming the option and the text.

struct RolloutVerbOptions {
  std::string task = "grasp";
  std::string policy = "expert";
  std::string envs = "0:10";
  std::uint64_t seed = 0;
  bool json = false;
  TaskOptions task_options;   // --objects, --object-scale, --task-config
  std::string video;          // an MP4 of every episode, from the studio's default view
  std::string checkpoint;     // --policy prior: the train-prior folder
  int threads = 0;            // rollout workers (0: one per core; with --video, one)
};
int RunRolloutVerb(const RolloutVerbOptions& options);

struct CollectVerbOptions {
  std::string task = "push-easy";
  bool expert = false;
  bool operator_model = false;       // the simulated operator (docs/OPERATOR.md) instead of the expert
  std::string operator_config;       // its JSON configuration (default: the documented one)
  std::uint64_t operator_seed = 0;   // its draws (delays, tremor, aim errors), per demo
  std::string envs = "0:10";
  int per_env = 1;
  std::uint64_t seed = 0;
  std::string out;
  bool resume = false;       // add to an existing file, skipping what it holds
  bool keep_failed = false;  // failed episodes too (marked success = 0)
  TaskOptions task_options;
  bool json = false;         // the summary as one JSON object on stdout
};
int RunCollectVerb(const CollectVerbOptions& options);

struct DatasetVerbOptions {
  std::string action;  // info | validate | replay | delete
  std::string file;
  bool json = false;
  std::vector<int> demos;  // replay: only these (default all); delete: these
  double valid_fraction = 0.1;  // split: the share of demos in mask/valid
  std::uint64_t seed = 0;       // split: which demos
};
// validate: exit 0 if valid, 1 with every problem named.
int RunDatasetVerb(const DatasetVerbOptions& options);

struct ExportVerbOptions {
  std::string task = "grasp";
  std::int64_t env = 0;
  std::uint64_t seed = 0;
  std::string out_dir;
  TaskOptions task_options;  // --objects, --object-scale
};
// Writes an environment's object as OBJ (drawn mesh and collision pieces) with its properties as JSON.
int RunExportVerb(const ExportVerbOptions& options);

}  // namespace pac

namespace pac {

struct TeleopVerbOptions {
  bool headless = false;
  std::string task = "grasp";
  std::string device = "keyboard";   // spacemouse | keyboard
  double duration_s = 5.0;
  std::string keys;                  // keyboard: the key script (devices/keyboard_jog.h's KeyScript)
  std::string spacemouse_config;     // a SpaceMouse config JSON (dead zone, axes, ...)
  bool json = false;
  std::int64_t env = 0;
  std::uint64_t seed = 0;
  std::string out;                   // record the episodes into this dataset (added to if it exists)
  bool keep_failed = false;
  TaskOptions task_options;
  // Taking over (docs/TELEOP.md): the policy drives the first takeover_at
  // decisions of environment `env`, then the device; the episode is recorded
  // as a correction. The policy: a prior (checkpoint) or a posterior sample.
  int takeover_at = -1;
  std::string checkpoint, posterior;
};
int RunTeleopVerb(const TeleopVerbOptions& options);

}  // namespace pac

namespace pac {

struct TrainPriorVerbOptions {
  std::string task;       // must be the dataset's
  std::string dataset;
  std::string out;
  PriorTrainingConfig config;  // --epochs, --seed, --batch-size, --kl-weight, --kl-anneal, --final-lr, --learning-rate, --from
  bool kl_anneal_given = false;  // --from without --kl-anneal: none (the prior was annealed already)
  std::string corrections = "include";  // include | exclude | only (datasets' CorrectionFilter)
  bool json = false;
};
int RunTrainPriorVerb(const TrainPriorVerbOptions& options);

struct SamplePriorVerbOptions {
  std::string checkpoint;
  std::int64_t env = 0;
  std::uint64_t seed = kTestStream;
  int samples = 50;
  bool json = false;
};
// K latents from N(0, I) decoded for one environment's first observation (grasp: where on the rim, how spread).
int RunSamplePriorVerb(const SamplePriorVerbOptions& options);

struct TrainPosteriorVerbOptions {
  std::string task;        // checked against the prior's
  std::string checkpoint;  // the prior (train-prior's folder)
  std::string out;
  NesConfig config;        // --n-envs, --epochs, --seed, --lr-mu, --lr-logvar, --delta, --fitness-shaping
  int threads = 0;         // rollout workers (0: one per core), per MPI rank
  bool json = false;
  bool mpi = false;        // split each epoch's rollouts over the ranks of an mpirun job
};
int RunTrainPosteriorVerb(const TrainPosteriorVerbOptions& options);

// The PAC-Bayes calculator (docs/PACBAYES.md); defaults are the paper's deltas.
struct BoundVerbOptions {
  double kl = 0.0;            // KL(P || P0)
  double emp_cost = 0.0;      // C_hat, the mean of `samples` independent costs
  // The calculator with --emp-failure: the failure rate of the same samples;
  // then both bounds with delta and delta' split between them (Guarantees).
  std::optional<double> emp_failure;
  long long n_envs = 0;       // N
  long long samples = 0;      // L
  double delta = 0.009, delta_prime = 0.001;
  bool json = false;
  // --posterior DIR: the final bound of a trained posterior, its empirical
  // cost estimated by rollouts (samples: m per environment, or L policies).
  std::string posterior;
  std::string estimator = "independent";
  std::optional<std::uint64_t> seed;  // default: DefaultBoundSeed of the posterior's hash
  int threads = 0;
  bool mpi = false;  // --posterior: split each chunk's rollouts over the ranks of an mpirun job
};
int RunBoundVerb(const BoundVerbOptions& options);
// Rolls the posterior out on its training environments (resumable) and adds
// the attempt to DIR/certificate.json.
int RunPosteriorBoundVerb(const BoundVerbOptions& options);

// verify DIR: the certificate's hashes against the files, its bounds from
// its counts; exit 0 if it certifies the posterior on disk, else 1 with the reason.
// export --posterior DIR --out OUT: the certified posterior as TorchScript and JSON (app/export_policy_verb.cpp).
struct PolicyExportVerbOptions {
  std::string posterior, out;
};
int RunPolicyExportVerb(const PolicyExportVerbOptions& options);

struct VerifyVerbOptions {
  std::string posterior;
  bool json = false;
};
int RunVerifyVerb(const VerifyVerbOptions& options);

// plan: the training environments N (and the rollouts and time) that reach
// a target guarantee, for a posterior or assumed values (app/plan_verb.cpp).
// Exit 0 when some N reaches it, 1 when none does (it says the best).
struct PlanVerbOptions {
  std::optional<double> target_success, target_cost;
  std::string posterior;
  std::optional<double> kl, emp_cost, emp_failure;  // assumed values (override the posterior's)
  std::optional<long long> samples;                 // m per environment for the final bound
  std::optional<double> delta, delta_prime;
  std::optional<int> epochs;                        // NES epochs, for the rollouts' count
  std::optional<double> rate;                       // rollouts per second, for the time
  int ranks = 1;                                    // MPI ranks the time is divided over
  long long max_n = 1000000000LL;
  std::string figure;                               // a PNG of the bound against N
  bool json = false;
};
int RunPlanVerb(const PlanVerbOptions& options);

struct EvalVerbOptions {
  std::string posterior, task;
  std::string envs = "0:200";  // test environments of stream 2
  int threads = 0;
  bool json = false;
};
int RunEvalVerb(const EvalVerbOptions& options);

struct HardEnvsVerbOptions {
  std::string posterior, task;
  std::string envs = "0:50";  // environments of `stream`
  std::uint64_t stream = 2;   // the test stream (3: validation)
  int samples = 10;           // K prior and K posterior policies per environment (the Samples view's)
  int top = 10;               // rows printed (--json: every environment)
  int threads = 0;
  bool json = false;
};
int RunHardEnvsVerb(const HardEnvsVerbOptions& options);

struct PipelineVerbOptions {
  std::string task = "grasp";     // a task, or all (grasp, push-easy, nav)
  std::string preset = "smoke";   // smoke (minutes) | paper (the paper's sizes; hours)
  std::string out;
  int threads = 0;                // rollout workers (0: one per core)
  bool mpi = false;               // under mpirun: the posterior and bound stages on every rank, the rest on rank 0
  // A regime (docs/RESULTS.md): a named preset of one task, assets/regimes/NAME.json
  // or a file; it sets the task and the preset. `regimes`: "all", or names
  // separated by commas, each run into OUT/NAME.
  std::string regime;
  std::string regimes;
  bool list = false;  // with --regime(s): print what each would run, as JSON, and run nothing
  bool json = false;  // the results (results.json, the report's path, the seconds) as one JSON object on stdout
};
// Demos, prior, posterior, bound, evaluation per task, each stage resumed or
// skipped when done; then OUT/results.json, results.md, figures/, index.html.
int RunPipelineVerb(const PipelineVerbOptions& options);
// Every regime of assets/regimes, by name: the settings its one task runs
// (what `pipeline --regime NAME --list` prints as "settings").
nlohmann::json AllRegimeSettings();

struct ResultsVerbOptions {
  std::vector<std::string> dirs;  // searched for the pipeline's results.json files
  std::string out;                // table.md and the figures, when given
  std::string check;              // a Markdown file whose results table must hold exactly the rows made
};
// The results table (docs/RESULTS.md's) from the kept runs' files; exit 1
// where a guarantee does not hold or --check finds a difference.
int RunResultsVerb(const ResultsVerbOptions& options);

struct CompareVerbOptions {
  std::string a, b;                // two pipeline runs' folders
  std::string out;                 // the figures and comparison.json
  std::string task;                // empty: the one task they share
  std::vector<long long> envs;     // test environments; empty: the first run's samples figures'
  int samples = 10;
  int threads = 0;
  bool json = false;
};
// Two finished runs' prior and posterior policies in the same test
// environments, and their NES curves (WriteComparison, ui/report.h).
int RunCompareVerb(const CompareVerbOptions& options);

}  // namespace pac
