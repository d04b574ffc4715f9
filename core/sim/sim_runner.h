#pragma once
// The interactive simulation: one World stepped in real time (times a factor)
// by its own thread. Other threads never touch the World: they post intents,
// which the simulation thread drains before each step, and copy a snapshot,
// which it publishes after each batch of steps (MuJoCo simulate's pattern).
#include <Eigen/Geometry>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <stop_token>
#include <thread>
#include <vector>

#include "core/scene/scene.h"
#include "core/sim/world.h"

namespace pac {

// What the GUI may ask of the simulation.
struct SimIntent {
  enum class Type { kPlay, kPause, kStep, kReset, kSetRealTimeFactor };
  Type type = Type::kPause;
  double value = 0.0;  // kStep: number of steps; kSetRealTimeFactor: the factor
};

// A plain copy of what the GUI draws and reads out.
struct SimSnapshot {
  std::uint64_t version = 0;          // increases with every publication
  double time_s = 0.0;                // simulated time
  std::int64_t steps = 0;
  bool playing = false;
  double target_real_time_factor = 1.0;
  double real_time_factor = 0.0;      // measured: simulated seconds per wall second
  double physics_rate_hz = 0.0;       // measured: steps per wall second
  int contacts = 0;
  std::vector<Eigen::Isometry3d> poses;  // per visual body (SceneVisualBodies order)
  std::vector<Eigen::VectorXd> joint_positions;  // per robot, its coordinates
};

class SimRunner {
 public:
  // Builds the world, publishes its initial snapshot (so Sync never sees an
  // empty one), then starts the thread, paused unless `play`.
  explicit SimRunner(const SceneDesc& scene, bool play = true);
  ~SimRunner();  // Stops and joins the thread.
  SimRunner(const SimRunner&) = delete;
  SimRunner& operator=(const SimRunner&) = delete;

  void Post(const SimIntent& intent);
  // Copies the latest snapshot into `out`, reusing its storage; a short lock.
  void Sync(SimSnapshot& out) const;
  const SceneDesc& scene() const { return scene_; }

 private:
  void Run(std::stop_token stop);
  void PublishLocked(const World& world);

  const SceneDesc scene_;
  std::unique_ptr<World> world_;        // simulation thread only, once it has started
  mutable std::mutex mu_;
  std::condition_variable_any cv_;      // wakes a paused thread on new intents
  std::deque<SimIntent> intents_;       // guarded by mu_
  SimSnapshot snapshot_;                // guarded by mu_
  bool playing_;                        // simulation thread only (mirrored in snapshot_)
  double rtf_ = 1.0;                    // simulation thread only
  double measured_rate_hz_ = 0.0;       // simulation thread only
  double measured_rtf_ = 0.0;           // simulation thread only
  std::jthread thread_;                 // started last in the constructor
};

}  // namespace pac
