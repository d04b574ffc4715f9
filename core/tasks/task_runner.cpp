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
    BuildLocked(seed, index);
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
    intents_.push_back(intent);
  }
  cv_.notify_all();
}

void TaskRunner::Sync(TaskSnapshot& out) const {
  std::lock_guard lock(mu_);
  out = snapshot_;
}

void TaskRunner::BuildLocked(std::uint64_t seed, std::int64_t index) {
  const EnvSpec spec = task_->Sample(seed, index);
  env_ = task_->Make(spec, nullptr);
  snapshot_.spec = spec;
  snapshot_.scene = std::make_shared<const SceneDesc>(env_->scene());
  snapshot_.observation_options = env_->ObservationRenderOptions();
  ++snapshot_.scene_version;
  snapshot_.busy = snapshot_.done = snapshot_.success = false;
  snapshot_.cost = 1.0;
  snapshot_.demos_per_env = task_->demos_per_env();
  PublishLocked();
  LogInfo(task_->name() + ": environment " + std::to_string(index) + " of seed " + std::to_string(seed));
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
  snapshot_.has_map = env_->DrawMap(snapshot_.map);
  snapshot_.episode_steps = env_->steps();
}

void TaskRunner::FinishEpisodeLocked(const std::string& who) {
  snapshot_.busy = false;
  snapshot_.sim.physics_rate_hz = snapshot_.sim.real_time_factor = 0.0;
  snapshot_.done = env_->done();
  snapshot_.success = env_->success();
  snapshot_.cost = env_->cost();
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
  if (window_s >= 0.25) {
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

void TaskRunner::Run(std::stop_token stop) {
  while (!stop.stop_requested()) {
    TaskIntent intent;
    {
      std::unique_lock lock(mu_);
      cv_.wait(lock, stop, [&] { return !intents_.empty(); });
      if (stop.stop_requested()) return;
      intent = intents_.front();
      intents_.pop_front();
      switch (intent.type) {
        case TaskIntent::Type::kSample:
          BuildLocked(intent.seed, intent.index);
          continue;
        case TaskIntent::Type::kPlay: playing_ = true; continue;
        case TaskIntent::Type::kPause: playing_ = false; continue;
        case TaskIntent::Type::kSetRealTimeFactor: rtf_ = std::clamp(intent.value, 0.01, 100.0); continue;
        case TaskIntent::Type::kResetEpisode:
          env_->Reset();
          snapshot_.done = snapshot_.success = false;
          PublishLocked();
          continue;
        case TaskIntent::Type::kAct:
          // One action by hand, at once (no pacing): the user is the clock.
          if (env_->done()) {
            LogInfo(task_->name() + ": the episode is over; reset it to drive again");
            continue;
          }
          snapshot_.demo = -1;  // by hand
          try {
            env_->Act(intent.action);
          } catch (const std::exception& e) {
            LogError(task_->name() + ": " + e.what());
          }
          FinishEpisodeLocked("by hand");
          continue;
        case TaskIntent::Type::kRunExpert:
          // A fresh episode of the same environment, then the expert, live.
          env_->Reset();
          snapshot_.busy = true;
          snapshot_.done = false;
          snapshot_.demo = intent.demo;
          PublishLocked();
          break;
      }
    }
    anchor_wall_ = window_start_ = Clock::now();
    anchor_sim_ = env_->time_s();
    window_steps_ = 0;
    env_->SetStepObserver([this, &stop] { OnStep(stop); });
    try {
      while (!env_->done()) env_->Act(task_->ExpertAction(*env_, intent.demo));
    } catch (const Stopped&) {
      return;
    }
    env_->SetStepObserver(nullptr);
    std::lock_guard lock(mu_);
    FinishEpisodeLocked("expert, demo " + std::to_string(intent.demo));
  }
}

}  // namespace pac
