#include "core/tasks/task.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "core/sim/world.h"
#include "core/util/error.h"

namespace pac {

double Environment::time_s() const { return world().time_s(); }

EpisodeTrace RunEpisode(Environment& env, const std::function<Eigen::VectorXd(const Observation&)>& policy,
                        const std::function<bool()>& stop) {
  EpisodeTrace t;
  t.path.push_back(env.EndEffectorPose().translation());
  while (!env.done()) {
    if (stop && stop()) return t;
    t.actions.push_back(policy(env.Observe()));
    env.Act(t.actions.back());
    ++t.decisions;
    t.path.push_back(env.EndEffectorPose().translation());
  }
  t.finished = true;
  t.success = env.success();
  t.cost = env.cost();
  return t;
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
  return files;
}

}  // namespace pac
