#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/verbs.h"
#include "core/robot/robot_model.h"
#include "core/sim/world.h"

namespace pac {

int RunInspectVerb(const InspectVerbOptions& o) {
  std::vector<std::filesystem::path> search(o.search_paths.begin(), o.search_paths.end());
  auto model = std::make_shared<RobotModel>(LoadUrdf(o.urdf, search));

  // Hold still for one simulated second under gravity: zero velocity targets
  // at q = 0, or the nearest point 10% inside a joint's range when 0 is not
  // well inside it (a joint held against its limit measures the limit, not the
  // motors); fixed base, nothing to touch.
  SceneDesc scene;
  scene.name = "inspect";
  RobotDesc robot;
  robot.name = model->name;
  robot.model = model;
  for (const int j : model->ActuatedJoints()) {
    const JointDesc& jd = model->joints[static_cast<std::size_t>(j)];
    const double inset = 0.1 * (jd.upper - jd.lower);
    robot.initial_q[jd.name] = jd.limited() ? std::clamp(0.0, jd.lower + inset, jd.upper - inset) : 0.0;
  }
  scene.robots.push_back(robot);
  World world(scene);
  const Eigen::VectorXd q0 = world.JointPositions(0);
  double drift = 0.0;
  for (int k = 0; k < static_cast<int>(std::lround(1.0 / scene.world.time_step_s)); ++k) {
    world.Step();
    // A robot without a moving joint (one link, fixed joints only) has nothing to drift.
    if (q0.size() > 0) drift = std::max(drift, (world.JointPositions(0) - q0).cwiseAbs().maxCoeff());
  }

  nlohmann::json j{{"robot", model->name}, {"file", o.urdf}, {"total_mass_kg", model->TotalMass()},
                   {"dof", model->ActuatedJoints().size()}, {"hold_still_1s_max_joint_drift", drift}};
  // Convex pieces per link: a concave mesh counts its decomposition's hulls.
  const auto pieces = [](const LinkDesc& l) {
    std::size_t n = 0;
    for (const auto& c : l.collisions) n += c.shape.type == ShapeType::kCompound ? c.shape.children->size() : 1;
    return n;
  };
  j["links"] = nlohmann::json::array();
  for (const auto& l : model->links) {
    j["links"].push_back({{"name", l.name}, {"mass_kg", l.mass_kg}, {"visuals", l.visuals.size()},
                          {"collisions", l.collisions.size()}, {"convex_pieces", pieces(l)}});
  }
  j["joints"] = nlohmann::json::array();
  for (const auto& jd : model->joints) {
    nlohmann::json jj{{"name", jd.name}, {"type", JointTypeName(jd.type)},
                      {"parent", model->links[static_cast<std::size_t>(jd.parent_link)].name},
                      {"child", model->links[static_cast<std::size_t>(jd.child_link)].name}};
    if (jd.limited()) jj["limits"] = {jd.lower, jd.upper};
    if (jd.movable()) {
      jj["effort"] = jd.effort_limit;
      jj["velocity"] = jd.velocity_limit;
    }
    if (jd.mimic) {
      jj["mimic"] = {{"joint", model->joints[static_cast<std::size_t>(jd.mimic->joint)].name},
                     {"multiplier", jd.mimic->multiplier}, {"offset", jd.mimic->offset}};
    }
    j["joints"].push_back(std::move(jj));
  }
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("robot '%s' (%s)\n", model->name.c_str(), o.urdf.c_str());
  std::printf("  %zu links, %zu joints, %zu degrees of freedom, total mass %.3f kg\n", model->links.size(),
              model->joints.size(), model->ActuatedJoints().size(), model->TotalMass());
  std::printf("links:\n");
  for (const auto& l : model->links) {
    std::printf("  %-24s %8.3f kg  %zu visual(s)  %zu collision shape(s), %zu convex piece(s)\n", l.name.c_str(),
                l.mass_kg, l.visuals.size(), l.collisions.size(), pieces(l));
  }
  std::printf("joints:\n");
  for (const auto& jd : model->joints) {
    std::printf("  %-24s %-10s %s -> %s", jd.name.c_str(), JointTypeName(jd.type),
                model->links[static_cast<std::size_t>(jd.parent_link)].name.c_str(),
                model->links[static_cast<std::size_t>(jd.child_link)].name.c_str());
    if (jd.limited()) std::printf("  [%.4f, %.4f]", jd.lower, jd.upper);
    if (jd.movable()) std::printf("  effort %.1f  velocity %.3f", jd.effort_limit, jd.velocity_limit);
    if (jd.mimic) {
      std::printf("  mimics %s x %.3g + %.3g", model->joints[static_cast<std::size_t>(jd.mimic->joint)].name.c_str(),
                  jd.mimic->multiplier, jd.mimic->offset);
    }
    std::printf("\n");
  }
  std::printf("held still for 1 s under gravity: max joint drift %.3g (rad or m)\n", drift);
  return 0;
}

}  // namespace pac
