// Recording one episode from an environment (core/tasks/episode.h).
#include "core/tasks/episode.h"

#include "core/render/renderer.h"
#include "core/sim/world.h"
#include "core/util/error.h"
#include "core/util/log.h"

namespace pac {

Eigen::VectorXf SimState(const Environment& env) {
  const World& w = env.world();
  const SceneDesc& s = env.scene();
  std::vector<float> v;
  for (int i = 0; i < w.num_bodies(); ++i) {
    const BodyDesc& b = s.bodies[static_cast<std::size_t>(i)];
    if (b.mass_kg == 0.0 && !b.kinematic) continue;
    const Eigen::Isometry3d X = w.BodyPose(i);
    const Eigen::Quaterniond q(X.linear());
    for (const double c : {X.translation().x(), X.translation().y(), X.translation().z(), q.w(), q.x(), q.y(), q.z()}) {
      v.push_back(static_cast<float>(c));
    }
  }
  for (int r = 0; r < w.num_robots(); ++r) {
    for (const double q : w.JointPositions(r)) v.push_back(static_cast<float>(q));
    for (const double q : w.JointVelocities(r)) v.push_back(static_cast<float>(q));
  }
  return Eigen::Map<Eigen::VectorXf>(v.data(), static_cast<Eigen::Index>(v.size()));
}

DemoRecord RecordEpisode(Environment& env, const std::function<Eigen::VectorXd(Environment&)>& policy, int demo) {
  DemoRecord r;
  r.env = env.spec();
  r.demo = demo;
  while (!env.done()) {
    const Observation& o = env.Observe();
    if (o.depth.width > 0) r.depth.push_back(o.depth);
    if (o.rgb.width > 0) r.rgb.push_back(o.rgb);
    if (o.state.size() > 0) r.obs_state.push_back(o.state.cast<float>());
    r.states.push_back(SimState(env));
    const Eigen::VectorXf stored = policy(env).cast<float>();
    r.actions.push_back(stored);
    env.Act(stored.cast<double>());
    r.rewards.push_back(env.done() && env.success() ? 1.0f : 0.0f);
  }
  r.success = env.success();
  r.info = env.Info();
  r.info["cost"] = env.cost();
  return r;
}

DemoRecord RecordExpertEpisode(const Task& task, Environment& env, int demo) {
  return RecordEpisode(env, [&](Environment& e) { return task.ExpertAction(e, demo); }, demo);
}

DemoRecord RecordHandEpisode(const Task& task, const HandEpisode& episode, Renderer& renderer) {
  auto env = task.Make(episode.spec, &renderer);
  std::size_t t = 0;
  DemoRecord r = RecordEpisode(*env, [&](Environment&) -> Eigen::VectorXd {
    if (t >= episode.actions.size()) {
      throw InternalError("the hand episode of environment " + std::to_string(episode.spec.index) +
                               " ended after " + std::to_string(episode.actions.size()) +
                               " actions but its re-simulation did not: the simulation is not deterministic");
    }
    return episode.actions[t++].cast<double>();
  }, episode.demo);
  if (t != episode.actions.size() || r.success != episode.success) {
    LogWarning("hand episode of environment " + std::to_string(episode.spec.index) +
               ": the re-simulation differs from the live run (" + std::to_string(t) + " of " +
               std::to_string(episode.actions.size()) + " actions, " + (r.success ? "success" : "failure") +
               "); the file keeps the re-simulation");
  }
  r.info["source"] = kTeleoperationSource;
  r.info.update(episode.info);
  r.takeover_step = episode.takeover_step;
  r.policy = episode.policy;
  return r;
}

}  // namespace pac
