#include "core/scene/decompose.h"

#include <hacdHACD.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <vector>

#include "core/scene/mesh_io.h"

namespace pac {
namespace {

// HACD walks the triangles' adjacency, so vertices that files split per face
// (for flat normals) are joined by position first (to 1 micrometre).
void Weld(const TriangleMesh& mesh, std::vector<HACD::Vec3<HACD::Real>>& points, std::vector<HACD::Vec3<long>>& triangles) {
  std::map<std::tuple<long long, long long, long long>, long> index;
  std::vector<long> remap(mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const auto& v = mesh.vertices[i];
    const auto key = std::make_tuple(std::llround(v.x() * 1e6), std::llround(v.y() * 1e6), std::llround(v.z() * 1e6));
    auto [it, added] = index.emplace(key, static_cast<long>(points.size()));
    if (added) points.emplace_back(v.x(), v.y(), v.z());
    remap[i] = it->second;
  }
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const long a = remap[mesh.indices[t]], b = remap[mesh.indices[t + 1]], c = remap[mesh.indices[t + 2]];
    if (a != b && b != c && a != c) triangles.emplace_back(a, b, c);
  }
}

}  // namespace

DecompositionResult CollisionForMesh(const std::shared_ptr<const TriangleMesh>& mesh, const std::string& source,
                                     const DecompositionOptions& options) {
  DecompositionResult out;
  out.shape = Shape::Mesh(mesh, source);
  const TriangleMesh hull = ConvexHullMesh(mesh->vertices);
  if (hull.indices.empty()) return out;
  const double hull_volume = ComputeMassProperties(hull).volume_m3;
  const double volume = std::abs(ComputeMassProperties(*mesh).volume_m3);
  if (!(hull_volume > 0.0) || volume > 1.02 * hull_volume) return out;  // open or inconsistent: one hull
  out.fill = volume / hull_volume;
  if (out.fill >= options.min_fill) return out;

  std::vector<HACD::Vec3<HACD::Real>> points;
  std::vector<HACD::Vec3<long>> triangles;
  Weld(*mesh, points, triangles);
  HACD::HACD hacd;
  hacd.SetPoints(points.data());
  hacd.SetNPoints(points.size());
  hacd.SetTriangles(triangles.data());
  hacd.SetNTriangles(triangles.size());
  hacd.SetCompacityWeight(0.1);
  hacd.SetVolumeWeight(0.0);
  hacd.SetNClusters(1);
  hacd.SetNVerticesPerCH(static_cast<std::size_t>(options.max_vertices_per_hull));
  // HACD normalises the mesh to a size of its scale factor (1000): the
  // concavity is in those units, and parts closer than ConnectDist are joined.
  hacd.SetConcavity(options.concavity * hacd.GetScaleFactor());
  hacd.SetConnectDist(0.01 * hacd.GetScaleFactor());
  hacd.SetAddExtraDistPoints(true);
  hacd.SetAddFacesPoints(true);
  if (!hacd.Compute()) return out;

  std::vector<CompoundChild> pieces;
  for (std::size_t c = 0; c < hacd.GetNClusters(); ++c) {
    std::vector<HACD::Vec3<HACD::Real>> ch_points(hacd.GetNPointsCH(c));
    std::vector<HACD::Vec3<long>> ch_triangles(hacd.GetNTrianglesCH(c));
    if (ch_points.size() < 4 || !hacd.GetCH(c, ch_points.data(), ch_triangles.data())) continue;
    std::vector<Eigen::Vector3f> set;
    for (const auto& p : ch_points) set.emplace_back(static_cast<float>(p.X()), static_cast<float>(p.Y()), static_cast<float>(p.Z()));
    auto piece = std::make_shared<TriangleMesh>(ConvexHullMesh(set));
    if (piece->indices.empty() || ComputeMassProperties(*piece).volume_m3 <= 0.0) continue;
    pieces.push_back({Shape::Mesh(piece, source), Eigen::Isometry3d::Identity()});
  }
  if (pieces.size() < 2) return out;
  out.hulls = static_cast<int>(pieces.size());
  out.shape = Shape::Compound(std::move(pieces));
  return out;
}

}  // namespace pac
