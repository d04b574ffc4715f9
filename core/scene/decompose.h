#pragma once
// Collision geometry for a moving mesh: its convex hull where the hull fits
// it, else an approximate convex decomposition (HACD, Bullet's extras) into a
// compound of hulls, so that a cup, a U-bracket or a gripper finger with a
// notch keeps its concavities.
#include <memory>
#include <string>

#include "core/scene/geometry.h"

namespace pac {

struct DecompositionOptions {
  // One hull is kept when the mesh fills at least this fraction of its hull's
  // volume (meshes that are not closed always keep one hull).
  double min_fill = 0.85;
  double concavity = 0.02;       // allowed concavity, as a fraction of the mesh's size
  int max_vertices_per_hull = 64;
};

struct DecompositionResult {
  Shape shape;             // kMesh (one hull) or kCompound of kMesh hulls, in the mesh frame
  double fill = 1.0;       // mesh volume / hull volume (1 for an open mesh)
  int hulls = 1;
};

// Decomposes `mesh` (already scaled to metres). `source` names the file in
// the shapes made, for messages.
DecompositionResult CollisionForMesh(const std::shared_ptr<const TriangleMesh>& mesh, const std::string& source,
                                     const DecompositionOptions& options = {});

}  // namespace pac
