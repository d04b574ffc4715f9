// pacstudio: the studio (no verb, or `gui`) and the headless verbs. Built
// with PACSTUDIO_WITH_STUDIO 0 (-DPACSTUDIO_BUILD_UI=OFF) it has no studio
// and no GLFW window: `gui` is refused, every context is EGL.
#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <new>
#include <string>

#include <unistd.h>

#include "app/mpi_job.h"
#include "app/verbs.h"
#include "core/util/version.h"
#include "core/util/allocator.h"
#include "core/learn/rollout_pool.h"
#include "core/render/gl_context.h"
#include "core/util/error.h"
#include "core/util/log.h"
#include "ui/studio.h"  // StudioOptions: the gui verb's options parse in every build

#ifndef PACSTUDIO_WITH_STUDIO
#define PACSTUDIO_WITH_STUDIO 1
#endif

namespace {

constexpr const char* kNoStudio =
    "this pacstudio was built without the studio (-DPACSTUDIO_BUILD_UI=OFF, the headless build): "
    "no gui verb and no window; every other verb runs, with --gfx egl";

constexpr const char* kUsage =
    "usage: pacstudio [--gfx window|egl] [VERB] [options]\n"
    "verbs:\n"
    "  gui                     the desktop studio (the default without a verb)\n"
    "  render --out DIR        render a scene's camera to rgb.png, depth.tiff, depth_mm.png, mask.png, camera.json\n"
    "  bench [render|physics|rollout|collect|prior|train-prior|nes]  benchmarks as JSON (none: the whole suite)\n"
    "  inspect ROBOT.urdf      a robot's links, joints, limits, mass and a hold-still check [--json]\n"
    "  rollout --task T        run the scripted expert (or --policy prior) on --envs A:B, print success rate and cost [--json] [--video F.mp4]\n"
    "  export-object --env I   write grasp environment I's mug as OBJ (drawn and collision) and JSON\n"
    "  collect --task T --expert|--operator --envs A:B --out F.hdf5   expert or simulated-operator demonstrations\n"
    "  dataset info|validate|replay|delete|split F.hdf5      what a dataset holds, whether it is sound, re-simulate, remove demos, train/valid masks\n"
    "  teleop --headless --task T   drive a task from a SpaceMouse or a key script, print the poses\n"
    "  train-prior --dataset F.hdf5 --out DIR   train the cVAE prior (resumes DIR)\n"
    "  sample-prior --checkpoint DIR  decode latents for one environment\n"
    "  train-posterior --checkpoint PRIOR --n-envs N --out DIR   PAC-Bayes fine-tuning by NES\n"
    "  bound --kl K --emp-cost C --n-envs N --samples L   the PAC-Bayes guarantee (or --posterior DIR --samples M)\n"
    "  eval --posterior DIR --envs A:B   prior and posterior success on test environments, the results table\n"
    "  verify DIR   check a posterior's certificate against the files and recompute its bounds\n"
    "  plan         the N, rollouts and time a target guarantee needs (--target-success S --posterior DIR)\n"
    "  export --posterior DIR --out OUT   the certified policy as TorchScript, for Python or C++ without pacstudio\n"
    "  hard-envs --posterior DIR --envs A:B   the test environments where the prior fails most, and the posterior there\n"
    "  pipeline --task T[,T...]|all --preset smoke|paper|FILE --out DIR   all of it headless, resumable, with a report (index.html)\n"
    "  pipeline --regime NAME | --regimes all --out DIR   the regimes of docs/RESULTS.md (few, operator, modality, N)\n"
    "  results DIR [--out OUT] [--check FILE.md]   the table of finished runs and its figures\n"
    "  compare RUN_A RUN_B --out DIR   two runs' prior and posterior policies in the same test environments, their NES curves\n"
    "run 'pacstudio VERB --help' for a verb's options";

int UsageFailure(const std::string& message) {
  std::fprintf(stderr, "pacstudio: error: %s\n%s\n", message.c_str(), kUsage);
  return 2;
}

// The one place where error types become exit codes (the table in
// docs/CLI.md): prints the message and returns the code.
int ExitCodeOf(const std::exception_ptr& error) {
  auto fail = [](int code, const char* kind, const char* what) {
    std::fprintf(stderr, "pacstudio: %s: %s\n", kind, what);
    return code;
  };
  try {
    std::rethrow_exception(error);
  } catch (const pac::UsageError& e) {
    return UsageFailure(e.what());
  } catch (const pac::InputError& e) {
    return fail(1, "error", e.what());
  } catch (const pac::ResourceError& e) {
    return fail(3, "error", e.what());
  } catch (const std::bad_alloc&) {
    return fail(3, "error", "out of memory");
  } catch (const std::filesystem::filesystem_error& e) {
    return fail(3, "error", e.what());  // a folder that cannot be made or written, a full disk
  } catch (const pac::InternalError& e) {
    return fail(4, "internal error (a bug in pacstudio; please report it)", e.what());
  } catch (const std::exception& e) {
    return fail(4, "internal error (a bug in pacstudio; please report it)", e.what());
  } catch (...) {
    return fail(4, "internal error (a bug in pacstudio; please report it)", "an exception of unknown type");
  }
}

}  // namespace

// The options every verb that builds a task takes.
void AddTaskOptions(CLI::App* cmd, pac::TaskOptions& t) {
  cmd->add_option("--objects", t.objects_dir, "grasp: mesh files to grasp instead of procedural mugs; nav: furniture meshes");
  cmd->add_option("--object-scale", t.object_scale, "scale for those meshes (0.001 for millimetres)");
  cmd->add_option("--task-config", t.config_file, "nav: a room JSON instead of assets/tasks/nav_room.json");
  cmd->add_flag("--object-split", t.object_split,
                "with --objects: deal the meshes to three disjoint parts, for the demonstrations' stream 0, training 1 (and validation 3) and test 2");
}

// --batch B on a verb that rolls out a learned policy: the lockstep batch of
// every rollout pool it makes (0, the default: RolloutPool's own, 16).
static int g_batch = 0;
static void AddBatchOption(CLI::App* cmd) {
  cmd->add_option("--batch", g_batch, "episodes each rollout worker advances together, one decoder call for all (default 16, and 1 for grasp's single decision; 1: one at a time; outcomes do not depend on it)")
      ->check(CLI::Range(1, 256));
}

// libgomp, which runs torch's and oneDNN's threads, reads its wait policy
// once, when it is loaded (before main): by default a thread waiting at a
// barrier spins for 300 000 rounds, burning the core that another job (or
// this job's other thread) needs. The verbs that train with several torch
// threads run themselves again with OMP_WAIT_POLICY=PASSIVE unless the user
// chose a policy: as fast alone (a push prior: 288 samples/s against 286),
// a quarter faster beside another job (142 to 149 against 114 to 120;
// docs/PERFORMANCE.md). The rollout workers run torch on one thread each,
// which never waits at a barrier.
static void PassiveOpenMpWaitsForTraining(int argc, char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr) return;
  bool trains = false;
  for (int i = 1; i < argc && i < 8; ++i) {  // the verb, after --gfx and --log-level and their values
    const std::string a = argv[i];
    trains = trains || a == "train-prior" || a == "pipeline" || a == "bench";
  }
  if (!trains) return;
  ::setenv("OMP_WAIT_POLICY", "PASSIVE", 1);
  ::execv("/proc/self/exe", argv);  // on failure, go on with the default policy
}

int main(int argc, char** argv) {
  pac::KeepLargeBlocksForReuse();  // before torch allocates anything (core/util/allocator.h)
  PassiveOpenMpWaitsForTraining(argc, argv);
  // A peer that closes a socket or pipe (a spacenavd that accepts and hangs
  // up, a reader of our output that quits) makes the write fail with EPIPE,
  // which the caller handles, instead of killing the process with SIGPIPE.
  std::signal(SIGPIPE, SIG_IGN);
  CLI::App app{"pacstudio: imitation learning with PAC-Bayes guarantees", "pacstudio"};
  app.set_help_all_flag("--help-all", "all verbs' options");
  app.set_version_flag("--version", std::string("pacstudio ") + pac::SoftwareVersion(), "print the version and exit");
  std::string gfx_name;
  app.add_option("--gfx", gfx_name, "graphics context: window (needs a display) or egl (headless); "
                                    "default: window when a display exists, else egl")
      ->check(CLI::IsMember({"window", "egl"}));
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "what goes to the terminal: quiet (warnings and errors; no progress), info, debug (also where the assets come from)")
      ->check(CLI::IsMember({"quiet", "info", "debug"}))
      ->capture_default_str();

  pac::StudioOptions studio;
  auto* gui = app.add_subcommand("gui", "the desktop studio");
  gui->add_option("--scene", studio.scene, "scene name or .json file")->capture_default_str();
  gui->add_option("--width", studio.width, "window width in pixels")->capture_default_str()->check(CLI::Range(320, 8192));
  gui->add_option("--height", studio.height, "window height in pixels")->capture_default_str()->check(CLI::Range(240, 8192));
  gui->add_option("--frames", studio.frames, "quit after this many frames (tests)")->check(CLI::Range(1, 100000000));
  gui->add_option("--screenshot", studio.screenshot, "save the whole window to this PNG before quitting");
  gui->add_flag("--paused", studio.start_paused, "start with the simulation paused");
  gui->add_option("--task", studio.task, "open a task (grasp, push-easy, push-hard, nav) instead of a scene");
  gui->add_option("--seed", studio.seed, "task mode: environment stream");
  gui->add_option("--env", studio.env, "task mode: environment index")->check(CLI::Range(0, 1000000000));
  gui->add_option("--run-expert", studio.run_expert_demo, "task mode: start the expert's demo K at once (tests)")
      ->check(CLI::Range(0, 100));
  AddTaskOptions(gui, studio.task_options);
  gui->add_option("--spacemouse-config", studio.spacemouse_config, "SpaceMouse settings (JSON: dead_zone, axis_map, invert, ...)");
  gui->add_option("--keys", studio.key_script, "task mode: scripted keys ('START END KEY...' lines, as teleop --keys)");
  gui->add_option("--record", studio.record.file, "task mode: the recording panel's dataset file");
  std::string record_envs;
  gui->add_option("--record-envs", record_envs, "task mode: environments A:B to record");
  gui->add_option("--per-env", studio.record.per_env, "task mode: demos per environment (default: the task's)")->check(CLI::Range(1, 100));
  gui->add_flag("--keep-failed", studio.record.keep_failed, "task mode: record failed demos too");
  gui->add_flag("--start-recording", studio.record.start, "task mode: start recording at once");
  gui->add_option("--dataset", studio.dataset_file, "task mode: the dataset panel's file (default: the recording file)");
  gui->add_option("--replay", studio.replay_demo, "task mode: replay this demo of the dataset at once")->check(CLI::Range(0, 10000000));
  gui->add_option("--prior", studio.prior_folder, "task mode: a train-prior folder for the Prior section, latent explorer on");
  gui->add_option("--posterior", studio.posterior_folder, "task mode: a train-posterior folder for the Posterior section, Samples view on");
  gui->add_option("--plan-target", studio.plan_target, "task mode: open the Guarantee planner with this guaranteed-success target (for the Posterior section's folder)")->check(CLI::Range(0.01, 0.99));
  std::string find_hard;
  gui->add_option("--find-hard", find_hard, "task mode, with --posterior: scan test environments A:B for the hardest (the Samples view's K) and open it");
  gui->add_option("--train-prior", studio.train_prior_folder, "task mode: start the Prior section's training into DIR at once, on the Dataset section's file (as its button)");
  gui->add_option("--prior-epochs", studio.prior_epochs, "task mode, with --train-prior: train to this many epochs")->check(CLI::Range(1, 100000));
  gui->add_option("--takeover-at", studio.takeover_at, "task mode, with --prior: run the latent explorer's policy in the environment at once and take over after this many decisions (a device's motion takes over earlier); with --posterior and no --prior: a posterior sample (z = mu + sigma eps, eval's pairing)")->check(CLI::Range(0, 100000));
  gui->add_option("--retrain-epochs", studio.retrain_epochs, "task mode, with --takeover-at: a saved correction retrains the prior at once (FOLDER-corrected), for this many epochs")->check(CLI::Range(1, 100000));
  gui->add_option("--evaluate-prior", studio.evaluate_prior, "task mode, with --prior: evaluate it at once on this many validation environments (as the Prior section's button)")->check(CLI::Range(1, 10000));
  gui->add_option("--fine-tune", studio.fine_tune_folder, "task mode: start the Posterior section's fine-tuning of the Prior section's checkpoint into DIR at once (as its button)");
  gui->add_option("--nes-envs", studio.nes_envs, "task mode, with --fine-tune: N, the training environments")->check(CLI::Range(1, 100000));
  gui->add_option("--nes-epochs", studio.nes_epochs, "task mode, with --fine-tune: NES epochs")->check(CLI::Range(1, 100000));
  gui->add_option("--stats-every", studio.stats_every_s, "log the frame rate and resident memory every S seconds")->check(CLI::Range(0.1, 1e6));
  gui->add_option("--quit-after", studio.quit_after_s, "quit after this many seconds (tests; with --screenshot)")->check(CLI::Range(0.1, 1e6));
  gui->add_option("--quit-when-logged", studio.quit_when_logged,
                  "quit a few frames after a log line matching the regular expression RE (repeatable: lines in this order; tests; --quit-after is then the limit, exit 1 past it)");

  pac::RenderVerbOptions render;
  auto* render_cmd = app.add_subcommand("render", "render a scene's camera headless");
  render_cmd->add_option("--scene", render.scene, "scene name or .json file")->capture_default_str();
  render_cmd->add_option("--camera", render.camera, "camera name in the scene")->capture_default_str();
  render_cmd->add_option("--out", render.out_dir, "output folder (created if missing)")->required();
  render_cmd->add_option("--steps", render.steps, "physics steps before rendering")->check(CLI::Range(0, 100000000));
  render_cmd->add_option("--width", render.width, "override the camera's width")->check(CLI::Range(1, 16384));
  render_cmd->add_option("--height", render.height, "override the camera's height")->check(CLI::Range(1, 16384));
  render_cmd->add_option("--task", render.task, "render this task's observation instead (grasp, push-easy, push-hard, nav)");
  render_cmd->add_option("--env", render.env, "the task's environment index")->check(CLI::Range(0, 1000000000));
  render_cmd->add_option("--seed", render.seed, "the task's environment stream");
  AddTaskOptions(render_cmd, render.task_options);

  pac::BenchVerbOptions bench;
  auto* bench_cmd = app.add_subcommand("bench", "benchmarks, printed as JSON");
  bench_cmd->add_option("which", bench.which, "render, physics, rollout, collect, prior, train-prior, nes (default: the whole suite)");
  bench_cmd->add_option("--task", bench.task, "rollout, collect, train-prior: the task")->capture_default_str();
  bench_cmd->add_option("--rollouts", bench.rollouts, "rollout, collect: how many episodes; train-prior: expert demos to train on; nes: N, the training environments")->check(CLI::Range(1, 100000))->capture_default_str();
  bench_cmd->add_option("--checkpoint", bench.checkpoint, "prior, nes: the train-prior folder");
  bench_cmd->add_option("--seconds", bench.seconds, "measuring time per figure")->check(CLI::Range(0.05, 600.0));
  bench_cmd->add_option("--pipeline", bench.pipeline, "the suite: measure the priors of this pipeline folder (DIR/TASK/prior) instead of small ones trained here");
  bench_cmd->add_option("--nes-envs", bench.nes_envs, "the suite: N of each timed NES epoch (of --nes-task)")->delimiter(',')->check(CLI::Range(1LL, 100000LL));
  bench_cmd->add_option("--nes-task", bench.nes_task, "the suite: the task whose NES epochs are timed")->capture_default_str();

  pac::InspectVerbOptions inspect;
  auto* inspect_cmd = app.add_subcommand("inspect", "a URDF robot's links, joints, mass and a hold-still check");
  inspect_cmd->add_option("urdf", inspect.urdf, "the URDF file")->required();
  inspect_cmd->add_option("--search-path", inspect.search_paths, "folders to find package:// and relative meshes in");
  inspect_cmd->add_flag("--json", inspect.json, "print JSON");

  pac::RolloutVerbOptions rollout;
  auto* rollout_cmd = app.add_subcommand("rollout", "run a policy on environments A..B-1 and report success and cost");
  rollout_cmd->add_option("--task", rollout.task, "grasp, push-easy, push-hard, nav (--policy prior: the prior's, or another with its observations and actions)")->capture_default_str();
  rollout_cmd->add_option("--policy", rollout.policy, "expert | prior (the cVAE decoder, one z ~ N(0, I) per episode)")->capture_default_str();
  rollout_cmd->add_option("--envs", rollout.envs, "environment indices A:B (A included, B not)")->capture_default_str();
  auto* rollout_seed = rollout_cmd->add_option("--seed", rollout.seed, "environment stream (default 0; --policy prior: 3, the validation stream, where settings are chosen)");
  rollout_cmd->add_option("--checkpoint", rollout.checkpoint, "--policy prior: the folder train-prior wrote");
  rollout_cmd->add_flag("--json", rollout.json, "print one JSON object");
  AddTaskOptions(rollout_cmd, rollout.task_options);
  rollout_cmd->add_option("--video", rollout.video, "write the episodes, one after another, to this MP4 (30 fps, 640 x 480)");
  AddBatchOption(rollout_cmd);
  rollout_cmd->add_option("--threads", rollout.threads, "rollout workers (0: one per core; with --video, one)")->check(CLI::Range(0, 1024))->capture_default_str();

  pac::ExportVerbOptions export_object;
  auto* export_cmd = app.add_subcommand("export-object", "write an environment's object as OBJ files (drawn mesh, collision pieces) and JSON");
  export_cmd->add_option("--task", export_object.task, "grasp")->capture_default_str();
  export_cmd->add_option("--env", export_object.env, "environment index")->capture_default_str();
  export_cmd->add_option("--seed", export_object.seed, "environment stream")->capture_default_str();
  export_cmd->add_option("--out", export_object.out_dir, "output folder (created if missing)")->required();
  export_cmd->add_option("--objects", export_object.task_options.objects_dir, "a folder of mesh files to use instead of procedural mugs");
  export_cmd->add_option("--object-scale", export_object.task_options.object_scale, "scale for those meshes (0.001 for mm)");

  pac::CollectVerbOptions collect;
  auto* collect_cmd = app.add_subcommand("collect", "record scripted expert demonstrations into an HDF5 dataset (robomimic layout)");
  collect_cmd->add_option("--task", collect.task, "grasp, push-easy, push-hard, nav")->capture_default_str();
  collect_cmd->add_flag("--expert", collect.expert, "the scripted expert demonstrates");
  collect_cmd->add_flag("--operator", collect.operator_model, "the simulated operator demonstrates (docs/OPERATOR.md): a person's imperfect teleoperation");
  collect_cmd->add_option("--operator-config", collect.operator_config, "the operator's imperfections (JSON; default: the documented ones)");
  collect_cmd->add_option("--operator-seed", collect.operator_seed, "the operator's draws")->capture_default_str();
  collect_cmd->add_option("--envs", collect.envs, "environment indices A:B")->capture_default_str();
  collect_cmd->add_option("--per-env", collect.per_env, "demos per environment (the expert's modes in turn)")->capture_default_str();
  collect_cmd->add_option("--seed", collect.seed, "environment stream")->capture_default_str();
  collect_cmd->add_option("--out", collect.out, "the dataset file (.hdf5)")->required();
  collect_cmd->add_flag("--resume", collect.resume, "add to an existing dataset, skipping the demos it holds");
  collect_cmd->add_flag("--keep-failed", collect.keep_failed, "keep failed episodes too (success = 0)");
  AddTaskOptions(collect_cmd, collect.task_options);
  collect_cmd->add_flag("--json", collect.json, "print the summary as one JSON object");

  pac::DatasetVerbOptions dataset;
  auto* dataset_cmd = app.add_subcommand("dataset", "a dataset: info, validate, replay (re-simulate and compare), delete demos, split into mask/train and mask/valid");
  dataset_cmd->add_option("action", dataset.action, "info | validate | replay | delete | split")->required();
  dataset_cmd->add_option("file", dataset.file, "the dataset file")->required();
  dataset_cmd->add_flag("--json", dataset.json, "info, validate, replay: JSON");
  dataset_cmd->add_option("--valid-fraction", dataset.valid_fraction, "split: the share of demos in mask/valid")->capture_default_str();
  dataset_cmd->add_option("--seed", dataset.seed, "split: which demos go to mask/valid")->capture_default_str();
  dataset_cmd->add_option("--demo", dataset.demos, "replay: only these demos; delete: the demos to remove (indices, repeatable)");

  pac::TrainPriorVerbOptions train_prior;
  auto* train_prior_cmd = app.add_subcommand("train-prior", "train the cVAE prior on a dataset (resumes a folder that has a checkpoint)");
  train_prior_cmd->add_option("--task", train_prior.task, "the dataset's task (checked)");
  train_prior_cmd->add_option("--dataset", train_prior.dataset, "the demonstrations (.hdf5)")->required();
  train_prior_cmd->add_option("--out", train_prior.out, "the checkpoint folder")->required();
  train_prior_cmd->add_option("--epochs", train_prior.config.epochs, "epochs in all")->check(CLI::Range(1, 100000))->capture_default_str();
  train_prior_cmd->add_option("--seed", train_prior.config.seed, "initialisation, order and noise")->capture_default_str();
  train_prior_cmd->add_option("--batch-size", train_prior.config.batch_size, "samples (grasp) or demos/windows per batch")->check(CLI::Range(1, 100000))->capture_default_str();
  train_prior_cmd->add_option("--kl-weight", train_prior.config.kl_weight, "lambda, the KL term's weight")->check(CLI::Range(0.0, 100.0))->capture_default_str();
  auto* kl_anneal_opt = train_prior_cmd->add_option("--kl-anneal", train_prior.config.kl_anneal_epochs, "lambda ramps up over this many epochs (default 50; with --from, 0)")->check(CLI::Range(0, 100000));
  train_prior_cmd->add_option("--learning-rate", train_prior.config.learning_rate, "AdamW's learning rate at the first epoch")->check(CLI::Range(0.0, 1.0))->capture_default_str();
  train_prior_cmd->add_option("--from", train_prior.config.init_from, "fine-tune: start from this train-prior folder's weights (a new --out folder; the epochs count from 0)");
  train_prior_cmd->add_option("--corrections", train_prior.corrections, "the dataset's corrections (takeovers, docs/TELEOP.md): include, exclude or only")->capture_default_str();
  train_prior_cmd->add_option("--final-lr", train_prior.config.final_lr_fraction, "the learning rate falls along a half cosine to this fraction of 1e-3 (1: constant)")->check(CLI::Range(0.0, 1.0))->capture_default_str();
  train_prior_cmd->add_flag_function(
      "--no-rotate-augment", [&](std::int64_t) { train_prior.config.rotate_augment = false; },
      "grasp: do not turn each sample by a random angle about the camera's axis (image and grasp together)");
  train_prior_cmd->add_flag("--json", train_prior.json, "print the final losses as JSON");

  pac::TrainPosteriorVerbOptions train_posterior;
  auto* train_posterior_cmd = app.add_subcommand("train-posterior", "PAC-Bayes fine-tuning of a prior by NES on training environments (resumes --out)");
  train_posterior_cmd->add_option("--task", train_posterior.task, "the task to fine-tune on: the prior's (default), or another with its observations and actions (push-easy's prior on push-hard)");
  train_posterior_cmd->add_option("--checkpoint", train_posterior.checkpoint, "the prior: a train-prior folder")->required();
  train_posterior_cmd->add_option("--out", train_posterior.out, "the posterior's folder")->required();
  train_posterior_cmd->add_option("--n-envs", train_posterior.config.n_envs, "N, training environments 0..N-1 of stream 1")->capture_default_str();
  train_posterior_cmd->add_option("--epochs", train_posterior.config.epochs, "epochs in all")->capture_default_str();
  train_posterior_cmd->add_option("--seed", train_posterior.config.seed, "the epochs' samples")->capture_default_str();
  train_posterior_cmd->add_option("--lr-mu", train_posterior.config.lr_mu, "Adam's learning rate for mu")->capture_default_str();
  train_posterior_cmd->add_option("--lr-logvar", train_posterior.config.lr_log_var, "Adam's learning rate for log sigma^2")->capture_default_str();
  train_posterior_cmd->add_option("--delta", train_posterior.config.delta, "R's confidence parameter")->capture_default_str();
  train_posterior_cmd->add_flag("--fitness-shaping", train_posterior.config.fitness_shaping, "rank-based utilities instead of centred costs");
  AddBatchOption(train_posterior_cmd);
  train_posterior_cmd->add_option("--threads", train_posterior.threads, "rollout workers (0: one per core)")->check(CLI::Range(0, 1024));
  train_posterior_cmd->add_flag("--json", train_posterior.json, "print the best epoch as JSON");
  train_posterior_cmd->add_flag("--mpi", train_posterior.mpi, "under mpirun: split each epoch's rollouts over the ranks (rank 0 writes --out, on a filesystem every rank sees)");

  pac::BoundVerbOptions bound;
  auto* bound_cmd = app.add_subcommand("bound", "the PAC-Bayes bounds from KL, empirical cost, N, samples and the deltas");
  auto* kl_opt = bound_cmd->add_option("--kl", bound.kl, "KL(P || P0) of the posterior to the prior");
  auto* cost_opt = bound_cmd->add_option("--emp-cost", bound.emp_cost, "the empirical cost C_hat in [0, 1]");
  auto* n_opt = bound_cmd->add_option("--n-envs", bound.n_envs, "N, the training environments");
  bound_cmd->add_option("--samples", bound.samples, "the independent samples C_hat is the mean of (the paper: L policies); with --posterior: rollouts per training environment (independent) or policies L (paper)")->required();
  auto* posterior_opt = bound_cmd->add_option("--posterior", bound.posterior, "a train-posterior folder: estimate its empirical cost by rollouts (resumable) and bound it");
  bound_cmd->add_option("--estimator", bound.estimator, "--posterior: independent (a fresh z per rollout) or paper (L policies in all N environments)")->capture_default_str();
  bound_cmd->add_option("--seed", bound.seed, "--posterior: the estimate's latents (default: derived from the posterior's hash); another seed is another attempt, kept in the certificate");
  auto* failure_opt = bound_cmd->add_option("--emp-failure", bound.emp_failure, "the calculator: the failure rate of the same samples (both bounds, delta and delta' split between them)");
  AddBatchOption(bound_cmd);
  bound_cmd->add_option("--threads", bound.threads, "--posterior: rollout workers (0: one per core)")->check(CLI::Range(0, 1024));
  bound_cmd->add_flag("--mpi", bound.mpi, "--posterior under mpirun: split the rollouts over the ranks");
  for (auto* opt : {kl_opt, cost_opt, n_opt, failure_opt}) {
    opt->excludes(posterior_opt);
  }
  bound_cmd->add_option("--delta", bound.delta, "the PAC-Bayes confidence parameter")->capture_default_str();
  bound_cmd->add_option("--delta-prime", bound.delta_prime, "the sample convergence confidence parameter")->capture_default_str();
  bound_cmd->add_flag("--json", bound.json, "JSON");

  pac::PolicyExportVerbOptions policy_export;
  auto* policy_export_cmd = app.add_subcommand("export", "a certified posterior as TorchScript (policy.pt), its posterior, certificate and an example");
  policy_export_cmd->add_option("--posterior", policy_export.posterior, "a posterior's folder with a certificate that verifies")->required();
  policy_export_cmd->add_option("--out", policy_export.out, "the folder to write (created)")->required();

  pac::VerifyVerbOptions verify;
  auto* verify_cmd = app.add_subcommand("verify", "a posterior's certificate: its hashes against the files, its bounds from its counts (exit 0 or 1)");
  verify_cmd->add_option("DIR", verify.posterior, "a posterior's folder (with certificate.json)")->required();
  verify_cmd->add_flag("--json", verify.json, "JSON");

  pac::EvalVerbOptions eval;
  auto* eval_cmd = app.add_subcommand("eval", "the prior and a posterior on held-out test environments; the results table");
  eval_cmd->add_option("--posterior", eval.posterior, "a train-posterior folder")->required();
  eval_cmd->add_option("--task", eval.task, "the posterior's task (checked)");
  eval_cmd->add_option("--envs", eval.envs, "test environments A:B of stream 2")->capture_default_str();
  AddBatchOption(eval_cmd);
  eval_cmd->add_option("--threads", eval.threads, "rollout workers (0: one per core)")->check(CLI::Range(0, 1024));
  eval_cmd->add_flag("--json", eval.json, "JSON");

  pac::ResultsVerbOptions results;
  auto* results_cmd = app.add_subcommand("results", "the table of finished runs (docs/RESULTS.md's) from their results.json files, and its figures; --check compares a Markdown file's table with it");
  results_cmd->add_option("DIR", results.dirs, "folders searched for the pipeline's results.json files (docs/results)")->required();
  results_cmd->add_option("--out", results.out, "write table.md, success_by_regime.png and guarantee_against_n.png (each with .svg and .csv) here");
  results_cmd->add_option("--check", results.check, "a Markdown file (docs/RESULTS.md) whose results table must hold exactly these rows: exit 1 naming each difference");
  pac::CompareVerbOptions compare;
  auto* compare_cmd = app.add_subcommand("compare", "two finished runs of one task side by side: each one's prior and posterior policies in the same test environments, and their NES curves");
  compare_cmd->add_option("A", compare.a, "a pipeline run's folder (with results.json); its samples figures' environments are the default")->required();
  compare_cmd->add_option("B", compare.b, "the other run's folder")->required();
  compare_cmd->add_option("--out", compare.out, "write TASK_compare_envE.png, TASK_compare_training.png (each with .svg) and comparison.json here")->required();
  compare_cmd->add_option("--task", compare.task, "the task to compare (default: the one task both ran)");
  compare_cmd->add_option("--env", compare.envs, "a test environment (stream 2) to draw; repeatable (default: A's samples figures')")->check(CLI::Range(0LL, 1000000000LL));
  compare_cmd->add_option("--samples", compare.samples, "K prior and K posterior policies of each run")->capture_default_str()->check(CLI::Range(1, 100));
  compare_cmd->add_option("--threads", compare.threads, "rollout workers (0: one per core)")->check(CLI::Range(0, 1024));
  compare_cmd->add_flag("--json", compare.json, "print comparison.json");

  pac::PlanVerbOptions plan;
  auto* plan_cmd = app.add_subcommand("plan", "the training environments N, rollouts and time that reach a target guarantee, before spending them");
  auto* target_success_opt = plan_cmd->add_option("--target-success", plan.target_success, "reach a guaranteed success (1 - C_bound) of at least S")->check(CLI::Range(0.0, 1.0));
  auto* target_cost_opt = plan_cmd->add_option("--target-cost", plan.target_cost, "reach an expected cost bound (C_bound) of at most C")->check(CLI::Range(0.0, 1.0));
  target_success_opt->excludes(target_cost_opt);
  plan_cmd->add_option("--posterior", plan.posterior, "a train-posterior folder: its KL, its certificate's rates and m, its epochs and its rollout rate");
  plan_cmd->add_option("--kl", plan.kl, "assume KL(P || P0) = K nats (overrides the posterior's)")->check(CLI::NonNegativeNumber);
  plan_cmd->add_option("--emp-cost", plan.emp_cost, "assume the empirical cost C (alone: the cost is the failure indicator)")->check(CLI::Range(0.0, 1.0));
  plan_cmd->add_option("--emp-failure", plan.emp_failure, "with --emp-cost: the failure rate, for a cost that is not the failure indicator (two statements)")->check(CLI::Range(0.0, 1.0));
  plan_cmd->add_option("--samples", plan.samples, "m rollouts per training environment for the final bound (default: the certificate's, else 50)")->check(CLI::Range(1LL, 1000000LL));
  plan_cmd->add_option("--delta", plan.delta, "the PAC-Bayes confidence parameter (default: the certificate's, else 0.009)");
  plan_cmd->add_option("--delta-prime", plan.delta_prime, "the sample convergence confidence parameter (default: the certificate's, else 0.001)");
  plan_cmd->add_option("--epochs", plan.epochs, "NES epochs, for the rollouts' count (default: the posterior's, else 50)")->check(CLI::Range(1, 100000));
  plan_cmd->add_option("--rate", plan.rate, "rollouts per second on one machine (default: the posterior's fine-tuning's)")->check(CLI::PositiveNumber);
  plan_cmd->add_option("--ranks", plan.ranks, "MPI ranks the time is divided over")->check(CLI::Range(1, 100000))->capture_default_str();
  plan_cmd->add_option("--max-n", plan.max_n, "the largest N searched")->check(CLI::Range(1LL, 1000000000000LL))->capture_default_str();
  plan_cmd->add_option("--figure", plan.figure, "also draw the bound against N into this PNG");
  plan_cmd->add_flag("--json", plan.json, "JSON");

  pac::HardEnvsVerbOptions hard_envs;
  auto* hard_envs_cmd = app.add_subcommand("hard-envs", "where the prior fails: K prior and K posterior policies in each test environment, hardest first");
  hard_envs_cmd->add_option("--posterior", hard_envs.posterior, "a train-posterior folder")->required();
  hard_envs_cmd->add_option("--task", hard_envs.task, "the posterior's task (checked)");
  hard_envs_cmd->add_option("--envs", hard_envs.envs, "environments A:B of the stream --seed names")->capture_default_str();
  hard_envs_cmd->add_option("--seed", hard_envs.stream, "environment stream: 2, the test stream (default); 3, validation")->capture_default_str();
  hard_envs_cmd->add_option("--samples", hard_envs.samples, "K: policies of each (the Samples view's K)")->check(CLI::Range(1, 1000))->capture_default_str();
  hard_envs_cmd->add_option("--top", hard_envs.top, "rows to print")->check(CLI::Range(1, 1000000))->capture_default_str();
  AddBatchOption(hard_envs_cmd);
  hard_envs_cmd->add_option("--threads", hard_envs.threads, "rollout workers (0: one per core)")->check(CLI::Range(0, 1024));
  hard_envs_cmd->add_flag("--json", hard_envs.json, "JSON: every environment's counts, hardest first");

  pac::PipelineVerbOptions pipeline;
  auto* pipeline_cmd = app.add_subcommand("pipeline", "the whole method headless: demos, prior, posterior, bound, evaluation, report (resumes --out)");
  pipeline_cmd->add_option("--task", pipeline.task, "grasp, push-easy, push-hard, nav, several of them separated by commas (nav,push-hard), or all (grasp, push-easy, nav)")->capture_default_str();
  pipeline_cmd->add_option("--preset", pipeline.preset, "smoke (a few minutes), paper (the paper's sizes: hours), or a preset JSON file (docs/PIPELINE.md)")->capture_default_str();
  pipeline_cmd->add_option("--out", pipeline.out, "the run's folder (created; an existing one is resumed)")->required();
  auto* regime_opt = pipeline_cmd->add_option("--regime", pipeline.regime, "a regime (assets/regimes/NAME.json or a file): its task and sizes, fixed before it runs (docs/RESULTS.md)");
  auto* regimes_opt = pipeline_cmd->add_option("--regimes", pipeline.regimes, "all, or NAME,NAME...: each regime in turn into OUT/NAME");
  pipeline_cmd->add_flag("--json", pipeline.json, "print the results (results.json, the report's path, the seconds) as one JSON object instead of the table");
  pipeline_cmd->add_flag("--list", pipeline.list, "with --regime or --regimes: print each regime's settings (JSON) and run nothing");
  regime_opt->excludes(regimes_opt);
  regime_opt->excludes("--task")->excludes("--preset");
  regimes_opt->excludes("--task")->excludes("--preset");
  AddBatchOption(pipeline_cmd);
  pipeline_cmd->add_option("--threads", pipeline.threads, "rollout workers (0: one per core)")->check(CLI::Range(0, 1024));
  pipeline_cmd->add_flag("--mpi", pipeline.mpi, "under mpirun: the posterior and bound stages split their rollouts over the ranks; the other stages and the report run on rank 0 (--out on a filesystem every rank sees)");

  pac::SamplePriorVerbOptions sample_prior;
  auto* sample_prior_cmd = app.add_subcommand("sample-prior", "decode K latents from N(0, I) for one environment (grasp: the rim angles and their spread)");
  sample_prior_cmd->add_option("--checkpoint", sample_prior.checkpoint, "the folder train-prior wrote")->required();
  sample_prior_cmd->add_option("--env", sample_prior.env, "environment index")->capture_default_str();
  sample_prior_cmd->add_option("--seed", sample_prior.seed, "environment stream (2: the test stream)")->capture_default_str();
  sample_prior_cmd->add_option("--samples", sample_prior.samples, "how many latents")->check(CLI::Range(1, 100000))->capture_default_str();
  sample_prior_cmd->add_flag("--json", sample_prior.json, "indented JSON");

  pac::TeleopVerbOptions teleop;
  auto* teleop_cmd = app.add_subcommand("teleop", "drive a task from a SpaceMouse or a scripted keyboard, headless, and print the end effector's poses");
  teleop_cmd->add_flag("--headless", teleop.headless, "without a window (the studio teleoperates with one)");
  teleop_cmd->add_option("--task", teleop.task, "grasp, push-easy, push-hard, nav")->capture_default_str();
  teleop_cmd->add_option("--device", teleop.device, "spacemouse | keyboard")->capture_default_str();
  teleop_cmd->add_option("--duration", teleop.duration_s, "seconds of teleoperation")->capture_default_str();
  teleop_cmd->add_option("--keys", teleop.keys, "keyboard: a script of 'START END KEY...' lines");
  teleop_cmd->add_option("--spacemouse-config", teleop.spacemouse_config, "SpaceMouse settings (JSON: dead_zone, axis_map, invert, ...)");
  teleop_cmd->add_flag("--json", teleop.json, "print one JSON object");
  teleop_cmd->add_option("--env", teleop.env, "environment index")->check(CLI::Range(0, 1000000000))->capture_default_str();
  teleop_cmd->add_option("--seed", teleop.seed, "environment stream")->capture_default_str();
  teleop_cmd->add_option("--out", teleop.out, "record the episodes into this dataset (added to if it exists)");
  teleop_cmd->add_flag("--keep-failed", teleop.keep_failed, "record failed episodes too");
  teleop_cmd->add_option("--takeover-at", teleop.takeover_at, "the policy (--checkpoint or --posterior) drives this many decisions, then the device; recorded as a correction")->check(CLI::Range(0, 100000));
  teleop_cmd->add_option("--checkpoint", teleop.checkpoint, "--takeover-at: the prior taken over from (a train-prior folder; z as rollout --policy prior draws it)");
  teleop_cmd->add_option("--posterior", teleop.posterior, "--takeover-at: the posterior taken over from (a train-posterior folder; z = mu + sigma eps)");
  AddTaskOptions(teleop_cmd, teleop.task_options);

  app.require_subcommand(0, 1);

  // An unknown verb gets its own message rather than CLI11's "not expected".
  if (argc > 1 && argv[1][0] != '-') {
    const std::string verb = argv[1];
    bool known = false;
    for (const auto* sub : app.get_subcommands({})) known = known || sub->get_name() == verb;
    if (!known) return UsageFailure("unknown verb '" + verb + "'");
  }
  try {
    app.parse(argc, argv);
    pac::SetTerminalLevel(log_level);
    if (g_batch > 0) pac::SetDefaultRolloutBatch(g_batch);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return UsageFailure(e.what());
  }

  try {
#if PACSTUDIO_WITH_STUDIO
    const pac::GraphicsMode gfx = gfx_name.empty() ? pac::DefaultGraphicsMode() : pac::ParseGraphicsMode(gfx_name);
#else
    if (gfx_name == "window") return UsageFailure(std::string("--gfx window: ") + kNoStudio);
    const pac::GraphicsMode gfx = pac::GraphicsMode::kEgl;
#endif
    if (gfx == pac::GraphicsMode::kWindow && !pac::DisplayAvailable()) {
      return UsageFailure("--gfx window needs a display, but neither DISPLAY nor WAYLAND_DISPLAY is set; "
                          "use --gfx egl to render without one");
    }
    if (*render_cmd) {
      render.gfx = gfx;
      return pac::RunRenderVerb(render);
    }
    if (*bench_cmd) return pac::RunBenchVerb(bench);
    if (*inspect_cmd) return pac::RunInspectVerb(inspect);
    if (*rollout_cmd) {
      if (rollout.policy == "prior" && rollout_seed->count() == 0) rollout.seed = pac::kValidStream;
      return pac::RunRolloutVerb(rollout);
    }
    if (*train_prior_cmd) {
      train_prior.kl_anneal_given = kl_anneal_opt->count() > 0;
      return pac::RunTrainPriorVerb(train_prior);
    }
    if (*sample_prior_cmd) return pac::RunSamplePriorVerb(sample_prior);
    if (*bound_cmd) {
      if (!bound.posterior.empty()) return pac::RunPosteriorBoundVerb(bound);
      if (*kl_opt && *cost_opt && *n_opt) return pac::RunBoundVerb(bound);
      throw pac::UsageError("bound needs --kl, --emp-cost and --n-envs, or --posterior DIR");
    }
    if (*eval_cmd) return pac::RunEvalVerb(eval);
    if (*verify_cmd) return pac::RunVerifyVerb(verify);
    if (*results_cmd) return pac::RunResultsVerb(results);
    if (*compare_cmd) return pac::RunCompareVerb(compare);
    if (*policy_export_cmd) return pac::RunPolicyExportVerb(policy_export);
    if (*hard_envs_cmd) return pac::RunHardEnvsVerb(hard_envs);
    if (*plan_cmd) return pac::RunPlanVerb(plan);
    if (*pipeline_cmd) return pac::RunPipelineVerb(pipeline);
    if (*train_posterior_cmd) return pac::RunTrainPosteriorVerb(train_posterior);
    if (*export_cmd) return pac::RunExportVerb(export_object);
    if (*collect_cmd) return pac::RunCollectVerb(collect);
    if (*dataset_cmd) return pac::RunDatasetVerb(dataset);
    if (*teleop_cmd) return pac::RunTeleopVerb(teleop);
#if !PACSTUDIO_WITH_STUDIO
    return UsageFailure(std::string(*gui ? "gui: " : "no verb given, and ") + kNoStudio);
#else
    studio.gfx = gfx;
    if (!record_envs.empty()) {
      const pac::EnvRange r = pac::ParseEnvRange(record_envs, "--record-envs");
      studio.record.env_begin = r.begin;
      studio.record.env_end = r.end;
    }
    if (!find_hard.empty()) {
      if (studio.posterior_folder.empty()) throw pac::UsageError("--find-hard needs --posterior DIR");
      const pac::EnvRange r = pac::ParseEnvRange(find_hard, "--find-hard");
      studio.find_hard_begin = r.begin;
      studio.find_hard_end = r.end;
    }
    return pac::RunStudio(studio);
#endif
  } catch (...) {
    const int code = ExitCodeOf(std::current_exception());
    pac::AbortMpiJob(code);  // under mpirun the other ranks may be waiting for this one
    return code;
  }
}
