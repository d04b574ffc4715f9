#include "core/tasks/task.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <numbers>

#include "core/sim/world.h"
#include "core/tasks/operator.h"
#include "core/util/error.h"
#include "core/util/rng.h"

namespace pac {

double Environment::time_s() const { return world().time_s(); }

EpisodeStepper::EpisodeStepper(Environment& env) : env_(env) { trace_.path.push_back(env.EndEffectorPose().translation()); }

void EpisodeStepper::Apply(const Eigen::VectorXd& action) {
  trace_.actions.push_back(action);
  env_.Act(action);
  ++trace_.decisions;
  trace_.path.push_back(env_.EndEffectorPose().translation());
}

EpisodeTrace EpisodeStepper::Finish() {
  trace_.finished = true;
  trace_.success = env_.success();
  trace_.cost = env_.cost();
  trace_.physics_steps = env_.steps();
  trace_.info = env_.Info();
  return std::move(trace_);
}

EpisodeTrace RunEpisode(Environment& env, const std::function<Eigen::VectorXd(const Observation&)>& policy,
                        const std::function<bool()>& stop) {
  EpisodeStepper episode(env);
  while (!episode.done()) {
    if (stop && stop()) return episode.Abandon();
    episode.Apply(policy(env.Observe()));
  }
  return episode.Finish();
}

std::vector<std::string> ObjectFiles(const TaskOptions& options) {
  const std::filesystem::path dir(options.objects_dir);
  if (!std::filesystem::is_directory(dir)) throw UsageError("--objects " + dir.string() + " is not a folder");
  if (!(options.object_scale > 0.0)) throw UsageError("--object-scale must be positive");
  static const std::vector<std::string> kMeshTypes = {".obj", ".stl", ".dae", ".ply", ".off", ".gltf", ".glb", ".fbx", ".3ds"};
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (e.is_regular_file() && std::find(kMeshTypes.begin(), kMeshTypes.end(), ext) != kMeshTypes.end()) {
      files.push_back(e.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    throw UsageError("--objects " + dir.string() + " holds no mesh files (.obj, .stl, .dae, .ply, .off, .gltf, .glb, .fbx, .3ds)");
  }
  if (options.object_split && files.size() < 3) {
    throw UsageError("--object-split needs at least 3 mesh files in --objects " + dir.string() + " (one part each for demonstrations, "
                     "training and test), it has " + std::to_string(files.size()));
  }
  return files;
}

std::vector<std::string> ObjectFilesForStream(const std::vector<std::string>& files, std::uint64_t stream, bool split) {
  if (!split || stream > kValidStream) return files;
  const std::size_t part = stream == kValidStream ? kTrainStream : stream;
  std::vector<std::string> mine;
  for (std::size_t i = part; i < files.size(); i += 3) mine.push_back(files[i]);
  return mine;
}

nlohmann::json ObservationCameraJson(const Task& task) {
  // A constant of the task (no option changes it), so an environment is built
  // for it once per process and task: loading a prior asks for it, in every
  // rollout worker and on the studio's GUI thread after each epoch.
  static std::mutex mu;
  static std::map<std::string, nlohmann::json> known;
  std::lock_guard lock(mu);
  auto it = known.find(task.name());
  if (it == known.end()) {
    const Camera c = task.Make(task.Sample(0, 0), nullptr)->TaskCamera();
    it = known.emplace(task.name(), nlohmann::json{{"width", c.width}, {"height", c.height}, {"fov_y_deg", c.fov_y_rad * 180.0 / std::numbers::pi}}).first;
  }
  return it->second;
}

std::string ObservationCameraMismatch(const Task& task, const nlohmann::json& recorded) {
  const nlohmann::json now = ObservationCameraJson(task);
  // Files from before they named their camera saw grasp through its first
  // one (90 degrees, docs/TASKS.md); the other tasks' cameras are unchanged.
  const nlohmann::json seen = !recorded.is_null()       ? recorded
                              : task.name() == "grasp" ? nlohmann::json{{"width", 128}, {"height", 128}, {"fov_y_deg", 90.0}}
                                                        : now;
  const auto describe = [](const nlohmann::json& c) {
    char fov[32];
    std::snprintf(fov, sizeof fov, "%g", c.value("fov_y_deg", 0.0));
    return std::to_string(c.value("width", 0)) + " x " + std::to_string(c.value("height", 0)) + " px, " + fov + " degrees";
  };
  if (seen.value("width", 0) == now.at("width").get<int>() && seen.value("height", 0) == now.at("height").get<int>() &&
      std::abs(seen.value("fov_y_deg", 0.0) - now.at("fov_y_deg").get<double>()) < 1e-6) {
    return "";
  }
  return "seen through a camera of " + describe(seen) + "; the " + task.name() + " task's has " + describe(now);
}

bool NamesAnything(const TaskOptions& options) { return !options.objects_dir.empty() || !options.config_file.empty(); }

TaskOptions RolloutTaskOptions(const TaskOptions& recorded, const TaskOptions& given) { return NamesAnything(given) ? given : recorded; }

nlohmann::json TaskOptionsJson(const TaskOptions& options) {
  nlohmann::json j{{"objects", options.objects_dir}, {"object_scale", options.object_scale}, {"config_file", options.config_file}};
  if (options.object_split) j["object_split"] = true;  // named only when on: older files' options read the same
  return j;
}

std::uint64_t TaskOptionsHash(const TaskOptions& options) {
  Fnv1a h;
  h.Add(TaskOptionsJson(options).dump());
  if (!options.config_file.empty()) h.AddFile(options.config_file);
  if (!options.objects_dir.empty()) {
    std::vector<std::string> files;
    try {
      files = ObjectFiles(options);
    } catch (const UsageError&) {
      h.Add(std::string("<no mesh files>"));
    }
    for (const auto& f : files) h.Add(std::filesystem::path(f).filename().string()).AddFile(f);
  }
  return h.value();
}

std::unique_ptr<OperatorIntent> Task::MakeOperatorIntent() const { return nullptr; }

std::string StreamName(std::uint64_t stream) {
  switch (stream) {
    case kDemoStream: return "demonstrations";
    case kTrainStream: return "training";
    case kTestStream: return "test";
    case kValidStream: return "validation";
    default: return "stream " + std::to_string(stream);
  }
}

TaskOptions TaskOptionsFromJson(const nlohmann::json& j) {
  TaskOptions o;
  if (!j.is_object()) return o;
  o.objects_dir = j.value("objects", std::string());
  o.object_scale = j.value("object_scale", 1.0);
  o.config_file = j.value("config_file", std::string());
  o.object_split = j.value("object_split", false);
  return o;
}

}  // namespace pac
