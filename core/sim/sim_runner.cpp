#include "core/sim/sim_runner.h"

#include <algorithm>
#include <chrono>

#include "core/util/log.h"

namespace pac {
namespace {
using Clock = std::chrono::steady_clock;
// Never catch up more than this much simulated time in one go (a stall
// re-anchors the clock instead of fast-forwarding).
constexpr double kMaxCatchUpS = 0.1;
}  // namespace

SimRunner::SimRunner(const SceneDesc& scene, bool play)
    : scene_(scene), world_(std::make_unique<World>(scene_)), playing_(play) {
  {
    std::lock_guard lock(mu_);
    PublishLocked(*world_);
  }
  thread_ = std::jthread([this](std::stop_token st) { Run(st); });
}

SimRunner::~SimRunner() {
  thread_.request_stop();
  cv_.notify_all();
}

void SimRunner::Post(const SimIntent& intent) {
  {
    std::lock_guard lock(mu_);
    intents_.push_back(intent);
  }
  cv_.notify_all();
}

void SimRunner::Sync(SimSnapshot& out) const {
  std::lock_guard lock(mu_);
  out.version = snapshot_.version;
  out.time_s = snapshot_.time_s;
  out.steps = snapshot_.steps;
  out.playing = snapshot_.playing;
  out.target_real_time_factor = snapshot_.target_real_time_factor;
  out.real_time_factor = snapshot_.real_time_factor;
  out.physics_rate_hz = snapshot_.physics_rate_hz;
  out.contacts = snapshot_.contacts;
  out.poses.assign(snapshot_.poses.begin(), snapshot_.poses.end());
  out.joint_positions = snapshot_.joint_positions;
}

void SimRunner::PublishLocked(const World& world) {
  ++snapshot_.version;
  snapshot_.time_s = world.time_s();
  snapshot_.steps = world.steps();
  snapshot_.playing = playing_;
  snapshot_.target_real_time_factor = rtf_;
  snapshot_.real_time_factor = playing_ ? measured_rtf_ : 0.0;
  snapshot_.physics_rate_hz = playing_ ? measured_rate_hz_ : 0.0;
  snapshot_.contacts = world.NumContacts();
  world.VisualPoses(snapshot_.poses);
  snapshot_.joint_positions.resize(static_cast<std::size_t>(world.num_robots()));
  for (int r = 0; r < world.num_robots(); ++r) snapshot_.joint_positions[static_cast<std::size_t>(r)] = world.JointPositions(r);
}

void SimRunner::Run(std::stop_token stop) {
  std::unique_ptr<World>& world = world_;
  const double dt = scene_.world.time_step_s;
  // Real-time anchor: at wall time anchor_wall the world was at anchor_sim.
  auto anchor_wall = Clock::now();
  double anchor_sim = world->time_s();
  // Rate measurement window.
  auto window_start = Clock::now();
  std::int64_t window_steps = 0;
  double window_sim = 0.0;

  std::deque<SimIntent> pending;
  while (!stop.stop_requested()) {
    // Drain intents before stepping.
    {
      std::unique_lock lock(mu_);
      if (!playing_ && intents_.empty()) {
        cv_.wait_for(lock, stop, std::chrono::milliseconds(50), [&] { return !intents_.empty(); });
      }
      pending.swap(intents_);
    }
    int single_steps = 0;
    bool changed = false;
    for (const SimIntent& in : pending) {
      switch (in.type) {
        case SimIntent::Type::kPlay: playing_ = true; break;
        case SimIntent::Type::kPause: playing_ = false; break;
        case SimIntent::Type::kStep: playing_ = false; single_steps += std::max(1, static_cast<int>(in.value)); break;
        case SimIntent::Type::kReset:
          world = std::make_unique<World>(scene_);
          LogInfo("simulation reset to the scene's initial state");
          break;
        case SimIntent::Type::kSetRealTimeFactor: rtf_ = std::clamp(in.value, 0.01, 100.0); break;
      }
      changed = true;
    }
    if (changed) {
      pending.clear();
      anchor_wall = Clock::now();
      anchor_sim = world->time_s();
    }
    world->Step(single_steps);

    // Step to where real time (times the factor) says the world should be.
    int stepped = single_steps;
    if (playing_) {
      const auto now = Clock::now();
      double target = anchor_sim + rtf_ * std::chrono::duration<double>(now - anchor_wall).count();
      if (target - world->time_s() > kMaxCatchUpS * std::max(1.0, rtf_)) {
        anchor_wall = now;
        anchor_sim = world->time_s();
        target = anchor_sim + dt;
      }
      while (world->time_s() + 0.5 * dt < target && !stop.stop_requested()) {
        world->Step();
        ++stepped;
      }
      window_steps += stepped;
      window_sim += stepped * dt;
      const double window_s = std::chrono::duration<double>(now - window_start).count();
      if (window_s >= 0.25) {
        measured_rate_hz_ = static_cast<double>(window_steps) / window_s;
        measured_rtf_ = window_sim / window_s;
        window_start = now;
        window_steps = 0;
        window_sim = 0.0;
      }
    }
    if (stepped > 0 || changed) {
      std::lock_guard lock(mu_);
      PublishLocked(*world);
    }
    if (playing_) {
      // Sleep until the next step is due (or 1 ms if we are behind).
      const double ahead = world->time_s() - (anchor_sim + rtf_ * std::chrono::duration<double>(Clock::now() - anchor_wall).count());
      const double sleep_s = std::clamp(ahead / rtf_, 0.0005, 0.01);
      std::this_thread::sleep_for(std::chrono::duration<double>(sleep_s));
    }
  }
}

}  // namespace pac
