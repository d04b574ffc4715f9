#pragma once
// A simulated person at the teleoperation device (docs/OPERATOR.md): the
// imperfect demonstrations a person makes with a SpaceMouse, made by a model
// of one. The person watches the scene, decides where to move the tool with
// an aim error, and moves the device with a reaction delay, a limited speed,
// a hand that overshoots, tremor and now and then a hesitation. The device's
// command stream (a twist at the device's rate) becomes decisions by the
// runner's rule (the latest twist when a decision is due,
// Environment::TwistAction), and a finished episode is a HandEpisode, which
// the recorder re-simulates into a dataset like any demo by hand. Failed
// attempts are discarded and tried again, as a person does.
//
// Everything is seeded: the same environment, configuration and seed give
// the same demo. The operator runs in simulated time, as fast as the physics
// goes; its clock says how long a person would have taken.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "core/tasks/task.h"
#include "core/tasks/task_runner.h"
#include "core/util/rng.h"

namespace pac {

// The person's imperfections, each with its unit. Defaults: docs/OPERATOR.md
// (fixed before any result on these demos was seen).
struct OperatorConfig {
  double device_rate_hz = 60.0;        // the command stream's rate (the studio's frame rate), Hz
  double reaction_delay_s = 0.25;      // the hand acts on what was seen this long ago, s
  double speed_limit_mps = 0.045;      // the fastest the person moves the tool, m/s
  double response_hz = 1.5;            // the hand's natural frequency following the intent, Hz
  double damping = 0.45;               // its damping ratio (below 1: it overshoots)
  double tremor_mps = 0.006;           // tremor's standard deviation per axis, m/s
  double tremor_correlation_s = 0.15;  // tremor's correlation time, s
  double aim_offset_m = 0.012;         // s.d. of where across the face the push is aimed, m
  double aim_direction_rad = 0.10;     // s.d. of the push direction's error, rad
  double hesitation_rate_hz = 0.25;    // pauses per second of operation, 1/s
  double hesitation_min_s = 0.3, hesitation_max_s = 1.5;  // a pause's length, uniform, s
  double attempt_pause_s = 6.0;        // between attempts (the reset, a look at the scene), s
  double attempt_limit_s = 40.0;       // an attempt that lasts longer is abandoned, s
  int max_attempts = 6;                // per demo; then the environment gets none

  // Throws InputError naming the file and the key for anything wrong,
  // unknown keys included.
  static OperatorConfig Load(const std::filesystem::path& file);
  static OperatorConfig FromJson(const nlohmann::json& j, const std::string& name);
  nlohmann::json ToJson() const;
};

// What a task gives the operator: what the person looks at, and where they
// want the tool to go from what they saw (push: behind the box, then through
// it towards the target). One per attempt.
class OperatorIntent {
 public:
  virtual ~OperatorIntent() = default;
  // The scene as the person sees it now (the task's own vector); the hand
  // acts on it reaction_delay_s later.
  virtual Eigen::VectorXd See(const Environment& env) const = 0;
  // A new attempt: draws its aim errors.
  virtual void Begin(const OperatorConfig& config, Rng& rng) = 0;
  // The tool velocity the person intends (world frame, m/s) given what they
  // saw; it may draw new aim errors when the person re-aims.
  virtual Eigen::Vector3d Want(const Eigen::VectorXd& seen, const OperatorConfig& config, Rng& rng) = 0;
};

// One demo of the operator in `spec`'s environment.
struct OperatorDemo {
  HandEpisode episode;     // the kept attempt (or the last failed one)
  bool success = false;
  int attempts = 0;
  double seconds = 0.0;    // the person's time for all attempts and the pauses between, s
  std::int64_t ticks = 0;  // device commands sent
  nlohmann::json Info() const;  // what a dataset records of it
};

// Demo `repeat` (0, 1, ...: each its own draws) of the operator seeded
// `seed` in `spec`'s environment: attempts until one succeeds or
// max_attempts. Throws UsageError when the task has no operator model
// (Task::MakeOperatorIntent).
OperatorDemo RunOperatorDemo(const Task& task, const EnvSpec& spec, const OperatorConfig& config, std::uint64_t seed,
                             int repeat = 0);

// The source a dataset of operator demos names.
inline constexpr const char* kOperatorSource = "operator";

}  // namespace pac
