#include "core/tasks/task_runner.h"

#include <chrono>

#include "core/sim/world.h"
#include "core/util/log.h"

namespace pac {
namespace {
using Clock = std::chrono::steady_clock;
}  // namespace

TaskRunner::TaskRunner(std::unique_ptr<Task> task, std::uint64_t seed, std::int64_t index) : task_(std::move(task)) {
  {
    std::lock_guard lock(mu_);
    BuildLocked(task_->Sample(seed, index));
  }
  thread_ = std::jthread([this](std::stop_token st) { Run(st); });
}

TaskRunner::~TaskRunner() {
  thread_.request_stop();
  cv_.notify_all();
}

void TaskRunner::Post(const TaskIntent& intent) {
  {
    std::lock_guard lock(mu_);
    if (intent.type == TaskIntent::Type::kTakeOver) {
      takeover_requested_ = snapshot_.policy_running;  // nothing to take over otherwise
      return;
    }
    intents_.push_back(intent);
  }
  cv_.notify_all();
}

void TaskRunner::Sync(TaskSnapshot& out) const {
  std::lock_guard lock(mu_);
  out = snapshot_;
  out.pending_intents = intents_.size();
}

void TaskRunner::BuildLocked(const EnvSpec& spec) {
  env_ = task_->Make(spec, nullptr);
  snapshot_.spec = spec;
  snapshot_.scene = std::make_shared<const SceneDesc>(env_->scene());
  snapshot_.observation_options = env_->ObservationRenderOptions();
  ++snapshot_.scene_version;
  snapshot_.busy = snapshot_.done = snapshot_.success = false;
  snapshot_.cost = 1.0;
  snapshot_.demos_per_env = task_->demos_per_env();
  snapshot_.jog = env_->JogAction().size() > 0;
  recording_ = false;
  episode_ = {};
  snapshot_.takeover_step = -1;
  PublishLocked();
  snapshot_.replay_step = -1;
  LogInfo(task_->name() + ": environment " + std::to_string(spec.index) + " of seed " + std::to_string(spec.seed));
}

void TaskRunner::PublishLocked() {
  const World& w = env_->world();
  SimSnapshot& s = snapshot_.sim;
  ++s.version;
  s.time_s = env_->time_s();
  s.steps = w.steps();
  s.playing = playing_;
  s.target_real_time_factor = rtf_;
  s.contacts = w.NumContacts();
  w.VisualPoses(s.poses);
  s.joint_positions.resize(static_cast<std::size_t>(w.num_robots()));
  for (int r = 0; r < w.num_robots(); ++r) s.joint_positions[static_cast<std::size_t>(r)] = w.JointPositions(r);
  snapshot_.task_camera = env_->TaskCamera();
  snapshot_.end_effector = env_->EndEffectorPose();
  snapshot_.jog_action = env_->JogAction();
  snapshot_.recording = recording_;
  snapshot_.recorded_actions = static_cast<int>(episode_.actions.size());
  snapshot_.has_map = env_->DrawMap(snapshot_.map);
  snapshot_.episode_steps = env_->steps();
}

void TaskRunner::FinishEpisodeLocked(const std::string& who) {
  snapshot_.busy = false;
  if (env_->done()) snapshot_.sim.physics_rate_hz = snapshot_.sim.real_time_factor = 0.0;
  snapshot_.done = env_->done();
  snapshot_.success = env_->success();
  snapshot_.cost = env_->cost();
  snapshot_.ended_by = who;
  PublishLocked();
  if (env_->done()) {
    const nlohmann::json info = env_->Info();
    LogInfo(task_->name() + " " + who + ": " + (env_->success() ? "success" : "failure") + " (cost " +
            std::to_string(env_->cost()) + ")" + (info.contains("collision_with") ? ", ran into " + info["collision_with"].get<std::string>() : ""));
  }
}

// After every physics step of an episode: publish, honour pause, keep to real time.
void TaskRunner::OnStep(std::stop_token& stop) {
  auto& anchor_wall = anchor_wall_;
  auto& anchor_sim = anchor_sim_;
  const double t = env_->time_s();
  double rtf = 1.0;
  {
    std::unique_lock lock(mu_);
    PublishLocked();
    // Pause and real-time factor take effect inside an episode.
    for (auto it = intents_.begin(); it != intents_.end();) {
      if (it->type == TaskIntent::Type::kPause || it->type == TaskIntent::Type::kPlay ||
          it->type == TaskIntent::Type::kSetRealTimeFactor) {
        if (it->type == TaskIntent::Type::kPause) playing_ = false;
        if (it->type == TaskIntent::Type::kPlay) playing_ = true;
        if (it->type == TaskIntent::Type::kSetRealTimeFactor) rtf_ = std::clamp(it->value, 0.01, 100.0);
        it = intents_.erase(it);
        anchor_wall = Clock::now();
        anchor_sim = t;
      } else {
        ++it;
      }
    }
    while (!playing_ && !stop.stop_requested()) {
      cv_.wait_for(lock, stop, std::chrono::milliseconds(50), [&] {
        for (const auto& in : intents_) {
          if (in.type == TaskIntent::Type::kPlay) return true;
        }
        return false;
      });
      for (auto it = intents_.begin(); it != intents_.end();) {
        if (it->type == TaskIntent::Type::kPlay) {
          playing_ = true;
          it = intents_.erase(it);
        } else {
          ++it;
        }
      }
      anchor_wall = Clock::now();
      anchor_sim = t;
    }
    rtf = rtf_;
  }
  if (stop.stop_requested()) throw Stopped{};
  // Measured rates over windows of a quarter second.
  ++window_steps_;
  const auto now = Clock::now();
  const double window_s = std::chrono::duration<double>(now - window_start_).count();
  if (window_s >= 1.0) {
    // After an idle spell (the hand rested): start measuring again.
    window_start_ = now;
    window_steps_ = 0;
  } else if (window_s >= 0.25) {
    std::lock_guard lock(mu_);
    snapshot_.sim.physics_rate_hz = window_steps_ / window_s;
    snapshot_.sim.real_time_factor = window_steps_ * env_->scene().world.time_step_s / window_s;
    window_start_ = now;
    window_steps_ = 0;
  }
  // Re-anchor when far behind (a slow machine) rather than racing to catch up.
  if (Clock::now() - anchor_wall > std::chrono::seconds(2)) {
    anchor_wall = Clock::now();
    anchor_sim = t;
  }
  const auto due = anchor_wall + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>((t - anchor_sim) / rtf));
  std::this_thread::sleep_until(due);
}

void TaskRunner::SetTwist(const Twist& twist) {
  {
    std::lock_guard lock(mu_);
    twist_ = twist;
    twist_time_ = Clock::now();
    if (twist.linear.squaredNorm() + twist.angular.squaredNorm() > 0.0) {
      moving_time_ = twist_time_;
      if (snapshot_.policy_running) takeover_requested_ = true;  // the device moved: the person takes over
    }
  }
  cv_.notify_all();
}

std::vector<HandEpisode> TaskRunner::TakeEpisodes(Which which) {
  std::lock_guard lock(mu_);
  std::vector<HandEpisode> out, kept;
  for (auto& e : finished_) {
    const bool take = which == Which::kAll || (which == Which::kCorrections) == (e.takeover_step >= 0);
    (take ? out : kept).push_back(std::move(e));
  }
  finished_ = std::move(kept);
  return out;
}

// Real-time pacing restarts from now (after an idle spell, nothing is owed).
void TaskRunner::Anchor() {
  anchor_wall_ = Clock::now();
  anchor_sim_ = env_->time_s();
}

void TaskRunner::ActByHand(const Eigen::VectorXd& action, std::stop_token& stop) {
  // The action as a dataset stores it (float32) is the action done: a replay is exact.
  const Eigen::VectorXf stored = action.cast<float>();
  env_->SetStepObserver([this, &stop] { OnStep(stop); });
  env_->Act(stored.cast<double>());
  env_->SetStepObserver(nullptr);
  std::lock_guard lock(mu_);
  snapshot_.demo = -1;
  if (recording_) {
    episode_.actions.push_back(stored);
    if (env_->done()) {
      episode_.success = env_->success();
      episode_.cost = env_->cost();
      finished_.push_back(std::move(episode_));
      episode_ = {};
      recording_ = false;
      snapshot_.takeover_step = -1;
      ++snapshot_.episodes_finished;
    }
  }
  FinishEpisodeLocked("by hand");
}

void TaskRunner::Run(std::stop_token stop) {
  enum class Plan { kNone, kExpert, kAct, kJog, kReplay, kPolicy };
  while (!stop.stop_requested()) {
    Plan plan = Plan::kNone;
    TaskIntent intent;
    Eigen::VectorXd action;
    Twist twist;
    double jog_dt = 0.0;
    {
      std::unique_lock lock(mu_);
      // Teleoperation keeps the thread ticking for a second after the last motion (the arm settles).
      const auto teleop_active = [&] {
        return playing_ && !env_->done() && Clock::now() - moving_time_ < std::chrono::seconds(1);
      };
      if (!teleop_active()) {
        cv_.wait(lock, stop, [&] { return !intents_.empty() || teleop_active(); });
      } else if (!snapshot_.jog && !twist_decided_) {
        // Decisions wait for a twist large enough to move (one after another
        // while it is); a jog paces itself in its steps.
        cv_.wait_for(lock, stop, std::chrono::milliseconds(16), [&] { return !intents_.empty(); });
      }
      if (stop.stop_requested()) return;
      if (!intents_.empty()) {
        intent = intents_.front();
        intents_.pop_front();
        if (intent.type != TaskIntent::Type::kPlay && intent.type != TaskIntent::Type::kPause &&
            intent.type != TaskIntent::Type::kSetRealTimeFactor) {
          snapshot_.replay_step = -1;  // anything else ends a replay's display
        }
        switch (intent.type) {
          case TaskIntent::Type::kSample:
            BuildLocked(task_->Sample(intent.seed, intent.index));
            continue;
          case TaskIntent::Type::kReplay:
            if (intent.spec.task != task_->name()) {
              LogError("cannot replay a " + intent.spec.task + " demo in the " + task_->name() + " task");
              continue;
            }
            BuildLocked(intent.spec);
            snapshot_.busy = true;
            snapshot_.replay_step = 0;
            plan = Plan::kReplay;
            break;
          case TaskIntent::Type::kRunPolicy:
            if (intent.spec.task != task_->name()) {
              LogError("cannot run a policy of a " + intent.spec.task + " environment in the " + task_->name() + " task");
              continue;
            }
            BuildLocked(intent.spec);
            snapshot_.busy = true;
            snapshot_.replay_step = 0;
            snapshot_.policy_running = true;
            snapshot_.policy_kind = intent.policy.is_object() ? intent.policy.value("kind", std::string("policy")) : std::string("policy");
            takeover_requested_ = false;
            plan = Plan::kPolicy;
            break;
          case TaskIntent::Type::kTakeOver: continue;  // taken in Post
          case TaskIntent::Type::kPlay: playing_ = true; continue;
          case TaskIntent::Type::kPause: playing_ = false; continue;
          case TaskIntent::Type::kSetRealTimeFactor: rtf_ = std::clamp(intent.value, 0.01, 100.0); continue;
          case TaskIntent::Type::kResetEpisode:
            env_->Reset();
            episode_.actions.clear();
            // A correction started over is no longer one: the policy's part is gone.
            episode_.takeover_step = -1;
            episode_.policy = nullptr;
            snapshot_.takeover_step = -1;
            snapshot_.done = snapshot_.success = false;
            PublishLocked();
            continue;
          case TaskIntent::Type::kRecord:
            // A fresh episode of this environment, every decision recorded.
            env_->Reset();
            recording_ = true;
            episode_ = {};
            episode_.spec = env_->spec();
            snapshot_.takeover_step = -1;
            snapshot_.done = snapshot_.success = false;
            PublishLocked();
            continue;
          case TaskIntent::Type::kStopRecording:
            recording_ = false;
            episode_ = {};
            snapshot_.takeover_step = -1;
            PublishLocked();
            continue;
          case TaskIntent::Type::kAct:
            // One action by hand (the keyboard's primitives), paced like every other.
            if (env_->done()) {
              LogInfo(task_->name() + ": the episode is over; reset it to drive again");
              continue;
            }
            plan = Plan::kAct;
            action = intent.action;
            snapshot_.busy = true;
            break;
          case TaskIntent::Type::kExecute:
            // The jogged decision, executed from a fresh episode of the environment,
            // so that what is recorded replays exactly from the stored environment.
            action = env_->JogAction();
            if (action.size() == 0) {
              LogInfo(task_->name() + ": nothing to execute (its decisions are the motion itself)");
              continue;
            }
            env_->Reset();
            episode_.actions.clear();
            snapshot_.busy = true;
            plan = Plan::kAct;
            break;
          case TaskIntent::Type::kRunExpert:
            // A fresh episode of the same environment, then the expert, live.
            env_->Reset();
            recording_ = false;
            snapshot_.busy = true;
            snapshot_.done = false;
            snapshot_.demo = intent.demo;
            PublishLocked();
            plan = Plan::kExpert;
            break;
        }
      } else if (teleop_active()) {
        if (Clock::now() - twist_time_ < std::chrono::milliseconds(300)) twist = twist_;
        if (snapshot_.jog) {
          // Simulated time of the jog: the wall time since the last one (at most 50 ms) times the factor.
          const double since = std::chrono::duration<double>(Clock::now() - last_jog_).count();
          jog_dt = std::min(since, 0.05) * rtf_;
          last_jog_ = Clock::now();
          plan = Plan::kJog;
        } else {
          action = env_->TwistAction(twist);
          twist_decided_ = action.size() > 0;
          if (!twist_decided_) continue;
          snapshot_.busy = true;
          plan = Plan::kAct;
        }
      }
    }
    if (plan == Plan::kNone) continue;
    if (plan == Plan::kExpert || plan == Plan::kReplay) window_start_ = Clock::now(), window_steps_ = 0;
    Anchor();
    try {
      if (plan == Plan::kAct) {
        ActByHand(action, stop);
        continue;
      }
      env_->SetStepObserver([this, &stop] { OnStep(stop); });
      if (plan == Plan::kJog) {
        env_->Jog(twist, jog_dt);
      } else if (plan == Plan::kPolicy) {
        for (std::size_t t = 0; t < intent.decisions.size() && !env_->done(); ++t) {
          {
            std::lock_guard lock(mu_);
            if (takeover_requested_ || (intent.takeover_after >= 0 && static_cast<int>(t) >= intent.takeover_after)) break;
          }
          env_->Act(intent.decisions[t]);
          std::lock_guard lock(mu_);
          snapshot_.replay_step = static_cast<int>(t + 1);
        }
      } else if (plan == Plan::kReplay) {
        for (std::size_t t = 0; t < intent.actions.size() && !env_->done(); ++t) {
          env_->Act(intent.actions[t].cast<double>());
          std::lock_guard lock(mu_);
          snapshot_.replay_step = static_cast<int>(t + 1);
        }
      } else {
        while (!env_->done()) env_->Act(task_->ExpertAction(*env_, intent.demo));
      }
      env_->SetStepObserver(nullptr);
      if (plan == Plan::kPolicy && !env_->done()) {
        // Taken over after k decisions: the person starts where the k
        // decisions, as the correction stores them (float32), lead from the
        // episode's start, so that its replay passes through the very states
        // recorded. Rounding moves the state by about 1e-7 of an action's
        // size; only an episode near a tipping point ends elsewhere for it.
        std::vector<Eigen::VectorXd> stored;
        {
          std::lock_guard lock(mu_);
          for (int t = 0; t < std::max(snapshot_.replay_step, 0); ++t) stored.push_back(intent.decisions[static_cast<std::size_t>(t)].cast<float>().cast<double>());
        }
        env_->Reset();
        for (std::size_t t = 0; t < stored.size() && !env_->done(); ++t) env_->Act(stored[t]);
      }
    } catch (const Stopped&) {
      return;
    } catch (const std::exception& e) {
      env_->SetStepObserver(nullptr);
      LogError(task_->name() + ": " + e.what());
    }
    std::lock_guard lock(mu_);
    if (plan == Plan::kPolicy) {
      snapshot_.policy_running = false;
      takeover_requested_ = false;
      const int k = std::max(snapshot_.replay_step, 0);
      snapshot_.replay_step = -1;
      if (env_->done()) {
        FinishEpisodeLocked("policy, not taken over");
      } else {
        // The person drives from here; what the policy did is the episode's start.
        recording_ = true;
        episode_ = {};
        episode_.spec = env_->spec();
        for (int t = 0; t < k; ++t) episode_.actions.push_back(intent.decisions[static_cast<std::size_t>(t)].cast<float>());
        episode_.takeover_step = k;
        episode_.policy = intent.policy;
        snapshot_.takeover_step = k;
        snapshot_.busy = false;
        moving_time_ = Clock::now();  // the robot is live for the device at once
        PublishLocked();
        LogInfo(task_->name() + ": taken over at decision " + std::to_string(k) + "; drive it to the end to record the correction");
      }
    } else if (plan == Plan::kJog || plan == Plan::kAct) {
      PublishLocked();
    } else {
      snapshot_.demo = plan == Plan::kReplay ? -1 : intent.demo;
      FinishEpisodeLocked(plan == Plan::kReplay ? "replay" : "expert, demo " + std::to_string(intent.demo));
    }
  }
}

}  // namespace pac
