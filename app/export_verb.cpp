#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "app/verbs.h"
#include "core/scene/mesh_io.h"
#include "core/tasks/grasp_task.h"
#include "core/util/error.h"
#include "datasets/image_io.h"

namespace pac {

int RunExportVerb(const ExportVerbOptions& o) {
  if (o.env < 0) throw UsageError("--env must be a non-negative environment index");
  const auto task = MakeTask(o.task, o.task_options);
  // The objects are the grasp task's mugs (or its imported meshes).
  if (dynamic_cast<const GraspTask*>(task.get()) == nullptr) {
    throw UsageError("export-object: task '" + o.task + "' has no objects to export (grasp)");
  }
  EnsureWritableDir(o.out_dir);
  const EnvSpec spec = task->Sample(o.seed, o.env);
  double mass = 0.0;
  const MugModel mug = GraspObjectModel(spec, &mass);

  // What is drawn, and what collides: every convex piece, in the same mug frame.
  const std::filesystem::path dir = std::filesystem::absolute(o.out_dir);
  WriteObj(dir / "object.obj", mug.mesh);
  WriteObj(dir / "collision.obj", Tessellate(Shape::Compound(mug.pieces)));
  const auto vec = [](const Eigen::Vector3d& v) { return nlohmann::json{v.x(), v.y(), v.z()}; };
  nlohmann::json j{{"task", spec.task},
                   {"seed", spec.seed},
                   {"index", spec.index},
                   {"params", spec.params},
                   {"frame", "mug frame: origin at the bottom centre, z up"},
                   {"mass_kg", mass},
                   {"com_m", vec(mug.com_M)},
                   {"inertia_diagonal_kg_m2", vec(mug.inertia_diagonal)},
                   {"collision_pieces", mug.pieces.size()},
                   {"rim",
                    {{"centre_m", {mug.rim.centre_M.x(), mug.rim.centre_M.y()}},
                     {"radius_m", mug.rim.radius_m},
                     {"wall_m", mug.rim.wall_m},
                     {"height_m", mug.rim.height_m},
                     {"handle_angle_rad", mug.rim.handle_angle}}}};
  std::ofstream(dir / "object.json") << j.dump(2) << "\n";
  std::printf("exported the object of task '%s' environment %lld (seed %llu): %zu triangles, %zu collision pieces\n",
              o.task.c_str(), static_cast<long long>(o.env), static_cast<unsigned long long>(o.seed),
              mug.mesh.num_triangles(), mug.pieces.size());
  for (const char* f : {"object.obj", "collision.obj", "object.json"}) std::printf("  %s\n", (dir / f).c_str());
  return 0;
}

}  // namespace pac
