#pragma once
// Triangle meshes from files (STL, OBJ, DAE, PLY, glTF and whatever else
// assimp reads) and to OBJ files, for users to look at.
#include <filesystem>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "core/scene/geometry.h"

namespace pac {

// A mesh file's triangles in metres: every sub-mesh, with node transforms
// applied, scaled per axis by `scale`, with per-vertex normals. DAE files'
// <unit> is honoured (assimp converts to metres). The importer runs in a child
// process with a time limit (PACSTUDIO_READ_TIMEOUT_S, default 300 s),
// so that a file that hangs or crashes it is refused. Throws InputError naming
// the file when it is missing, not a regular file, over 1 GiB, unreadable,
// over 20 million vertices or triangles, with a vertex that is not finite or a
// face naming a vertex it does not have, or without triangles.
std::shared_ptr<TriangleMesh> LoadMesh(const std::filesystem::path& path,
                                       const Eigen::Vector3d& scale = Eigen::Vector3d::Ones());

// The mean colour of a mesh file's materials, if it names any.
bool MeshFileColor(const std::filesystem::path& path, Eigen::Vector3f& color);

// Writes `mesh` as Wavefront OBJ (vertices, normals, faces); throws
// std::runtime_error naming the file on failure.
void WriteObj(const std::filesystem::path& path, const TriangleMesh& mesh);

// The convex hull of a point set as a closed triangle mesh (flat normals,
// counter-clockwise seen from outside); empty for degenerate sets and for
// sets with a point that is not finite.
TriangleMesh ConvexHullMesh(const std::vector<Eigen::Vector3f>& points);

// Uniform-density mass properties of a closed mesh (divergence theorem).
struct MassProperties {
  double volume_m3 = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      // in the mesh frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about the COM, for a mass of 1 kg
};
MassProperties ComputeMassProperties(const TriangleMesh& mesh);

}  // namespace pac
