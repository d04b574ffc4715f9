// teleop --headless: drive a task from a device (a SpaceMouse through
// spacenavd, or a scripted keyboard) through the studio's own task thread, and
// report where the end effector went; optionally record the episodes.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <thread>

#include "app/verbs.h"
#include "core/learn/takeover.h"
#include "core/render/renderer.h"
#include "core/tasks/task_runner.h"
#include "core/util/error.h"
#include "datasets/recording.h"
#include "devices/keyboard_jog.h"
#include "devices/spacemouse.h"

namespace pac {
namespace {

nlohmann::json PoseJson(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  const Eigen::Vector3d p = X.translation();
  return {{"position_m", {p.x(), p.y(), p.z()}},
          {"yaw_rad", std::atan2(X.linear()(1, 0), X.linear()(0, 0))},
          {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

}  // namespace

int RunTeleopVerb(const TeleopVerbOptions& o) {
  if (!o.headless) {
    throw UsageError("teleoperation with a window is the studio's: run 'pacstudio gui --task " + o.task +
                     "'; here pass --headless to drive from the device without one");
  }
  if (o.device != "spacemouse" && o.device != "keyboard") throw UsageError("--device must be spacemouse or keyboard");
  if (o.device == "keyboard" && o.keys.empty()) throw UsageError("--device keyboard needs --keys SCRIPT headless (there are no key presses to read)");
  if (!(o.duration_s > 0.0)) throw UsageError("--duration must be positive");
  const KeyScript script = o.keys.empty() ? KeyScript{} : KeyScript::Load(o.keys);
  // The policy taken over from, and the environments it runs in (its demonstrations', unless the options name others).
  std::optional<TakeoverPolicy> policy;
  if (o.takeover_at >= 0) {
    if (o.checkpoint.empty() == o.posterior.empty()) {
      throw UsageError("--takeover-at K needs the policy to take over from: --checkpoint PRIOR_DIR or --posterior DIR (one of them)");
    }
    policy = o.posterior.empty() ? PriorTakeoverPolicy(o.checkpoint, o.seed, o.env) : PosteriorTakeoverPolicy(o.posterior, o.seed, o.env);
    RequireDeployable(policy->prior->arch(), o.task);
  } else if (!o.checkpoint.empty() || !o.posterior.empty()) {
    throw UsageError("--checkpoint and --posterior name the policy that --takeover-at K takes over from: pass --takeover-at");
  }
  const TaskOptions options = policy ? RolloutTaskOptions(policy->prior->task_options(), o.task_options) : o.task_options;
  std::unique_ptr<DemoRecorder> recorder;
  if (!o.out.empty()) {
    RecordingPlan plan;
    plan.task = o.task;
    plan.options = options;
    plan.seed = o.seed;
    plan.env_begin = o.env;
    plan.env_end = o.env + 1;
    plan.per_env = 1000;  // one environment, every episode the script records (no quota in practice)
    plan.keep_failed = o.keep_failed;
    plan.file = o.out;
    plan.resume = true;
    recorder = std::make_unique<DemoRecorder>(plan);
  }

  TaskRunner runner(MakeTask(o.task, options), o.seed, o.env);
  TaskSnapshot snap;
  runner.Sync(snap);
  const Eigen::Isometry3d start = snap.end_effector;
  nlohmann::json takeover;
  if (policy) {
    // The policy's first K decisions, computed here with observations, then
    // done live by the runner, which hands the episode to the device after them.
    TaskIntent in;
    {
      EglContext context;
      Renderer renderer;
      in = TakeoverIntent(*policy, runner.task(), snap.spec, o.takeover_at, renderer);
    }
    runner.Post(in);
    const auto limit = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    do {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      runner.Sync(snap);
    } while ((snap.pending_intents > 0 || snap.policy_running) && std::chrono::steady_clock::now() < limit);
    takeover = {{"at", snap.takeover_step}, {"asked_at", o.takeover_at}, {"policy", policy->record}};
    if (snap.takeover_step < 0) {
      throw UsageError("--takeover-at " + std::to_string(o.takeover_at) + ": the policy's episode in environment " + std::to_string(o.env) +
                       " ended after " + std::to_string(in.decisions.size()) + " decisions (" + (snap.success ? "success" : "failure") +
                       "), before there was anything to take over; take over earlier");
    }
  }
  // The device connects now: with a takeover, it drives from the policy's last decision on.
  std::unique_ptr<SpaceMouse> mouse;
  if (o.device == "spacemouse") mouse = std::make_unique<SpaceMouse>(o.spacemouse_config.empty() ? SpaceMouseConfig{} : SpaceMouseConfig::Load(o.spacemouse_config));
  const KeyboardJogConfig keyboard;
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const auto tick = std::chrono::microseconds(16667);  // 60 Hz, the studio's frame rate
  std::int64_t ticks = 0, gripper_presses = 0, record_presses = 0;
  double prev_t = 0.0;
  for (auto next = t0; std::chrono::duration<double>(Clock::now() - t0).count() < o.duration_s; next += tick) {
    std::this_thread::sleep_until(next);
    const double t = std::chrono::duration<double>(Clock::now() - t0).count();
    TeleopCommand cmd = mouse ? mouse->Poll() : KeyboardJogCommand(script.HeldAt(t), keyboard);
    const KeyTaps taps = script.TapsIn(prev_t, t);
    prev_t = t;
    // The command's frame is the world's (forward = +x, left = +y, up = +z).
    runner.SetTwist({cmd.linear, cmd.angular});
    for (const int p : taps.primitives) {
      TaskIntent in;
      in.type = TaskIntent::Type::kAct;
      in.action = Eigen::VectorXd::Zero(4);
      in.action[p] = 1.0;
      runner.Post(in);
    }
    if (cmd.toggle_record || taps.record) {
      ++record_presses;
      // The runner knows whether an episode is being recorded (one that ended stopped by itself).
      runner.Sync(snap);
      runner.Post({snap.recording ? TaskIntent::Type::kStopRecording : TaskIntent::Type::kRecord});
    }
    if (cmd.toggle_gripper || taps.gripper) {
      ++gripper_presses;
      runner.Post({TaskIntent::Type::kExecute});
    }
    ++ticks;
  }
  runner.SetTwist({});
  // Let what was asked finish (an executing grasp runs in real time, about 2.5 s).
  const auto deadline = Clock::now() + std::chrono::seconds(20);
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    runner.Sync(snap);
  } while ((snap.busy || snap.pending_intents > 0) && Clock::now() < deadline);
  const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
  int saved = 0;
  const std::vector<HandEpisode> episodes = runner.TakeEpisodes();
  if (recorder) {
    EglContext context;
    Renderer renderer;
    for (const auto& e : episodes) saved += recorder->Save(runner.task(), e, renderer) ? 1 : 0;
  }
  const Eigen::Isometry3d end = snap.end_effector;
  nlohmann::json j{{"task", o.task},
                   {"device", o.device},
                   {"env", {{"seed", o.seed}, {"index", o.env}}},
                   {"duration_s", o.duration_s},
                   {"elapsed_s", elapsed},
                   {"ticks", ticks},
                   {"start", PoseJson(start)},
                   {"end", PoseJson(end)},
                   {"displacement_m", (end.translation() - start.translation()).norm()},
                   {"gripper_presses", gripper_presses},
                   {"record_presses", record_presses},
                   {"episode", {{"done", snap.done}, {"success", snap.success}, {"cost", snap.cost}}},
                   {"episodes_recorded", episodes.size()},
                   {"demos_saved", saved}};
  if (policy) j["takeover"] = takeover;
  if (mouse) {
    j["spacemouse"] = {{"connected", mouse->connected()}, {"status", mouse->status()}, {"events", mouse->events_total()}};
  }
  if (recorder) j["dataset"] = {{"file", o.out}, {"demos", recorder->dataset().demos().size()}};
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    const Eigen::Vector3d a = start.translation(), b = end.translation();
    std::printf("%s teleop (%s), %.1f s: end effector (%.3f, %.3f, %.3f) -> (%.3f, %.3f, %.3f) m, moved %.3f m%s\n",
                o.task.c_str(), o.device.c_str(), elapsed, a.x(), a.y(), a.z(), b.x(), b.y(), b.z(),
                (b - a).norm(), snap.done ? (snap.success ? "; episode: success" : "; episode: failure") : "");
    if (policy) std::printf("taken over from the %s at decision %d\n", policy->record.value("kind", std::string("policy")).c_str(), takeover.value("at", -1));
    if (mouse) std::printf("SpaceMouse: %s, %llu events\n", mouse->status().c_str(), static_cast<unsigned long long>(mouse->events_total()));
    if (recorder) std::printf("%s: %d demos saved, %zu in the file\n", o.out.c_str(), saved, recorder->dataset().demos().size());
  }
  return 0;
}

}  // namespace pac
