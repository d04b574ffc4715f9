#include "core/scene/mesh_io.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <LinearMath/btConvexHullComputer.h>

#include <fstream>
#include <stdexcept>

#include "core/util/error.h"

namespace pac {
namespace {

const aiScene* Import(Assimp::Importer& importer, const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw InputError("mesh file " + path.string() + " does not exist");
  const aiScene* scene = importer.ReadFile(
      path.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_GenSmoothNormals |
                         aiProcess_PreTransformVertices | aiProcess_SortByPType);
  if (scene == nullptr) {
    throw InputError("mesh file " + path.string() + " cannot be read: " + importer.GetErrorString());
  }
  return scene;
}

}  // namespace

std::shared_ptr<TriangleMesh> LoadMesh(const std::filesystem::path& path, const Eigen::Vector3d& scale) {
  Assimp::Importer importer;
  const aiScene* scene = Import(importer, path);
  auto out = std::make_shared<TriangleMesh>();
  const Eigen::Vector3f s = scale.cast<float>();
  // Mirroring scales flip the winding; the normals follow the scaled geometry.
  const Eigen::Vector3f normal_scale(1.0f / s.x(), 1.0f / s.y(), 1.0f / s.z());
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    if ((mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) == 0) continue;
    const auto base = static_cast<std::uint32_t>(out->vertices.size());
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      out->vertices.push_back(Eigen::Vector3f(p.x, p.y, p.z).cwiseProduct(s));
      Eigen::Vector3f n = Eigen::Vector3f::UnitZ();
      if (mesh->HasNormals()) {
        const aiVector3D& an = mesh->mNormals[v];
        n = Eigen::Vector3f(an.x, an.y, an.z).cwiseProduct(normal_scale);
        n = n.norm() > 0 ? n.normalized() : Eigen::Vector3f::UnitZ();
      }
      out->normals.push_back(n);
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;
      out->indices.insert(out->indices.end(), {base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2]});
    }
  }
  if (out->indices.empty()) throw InputError("mesh file " + path.string() + " has no triangles");
  return out;
}

bool MeshFileColor(const std::filesystem::path& path, Eigen::Vector3f& color) {
  Assimp::Importer importer;
  const aiScene* scene = Import(importer, path);
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  int n = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    aiColor4D c;
    const aiMaterial* mat = scene->mMaterials[scene->mMeshes[m]->mMaterialIndex];
    if (aiGetMaterialColor(mat, AI_MATKEY_COLOR_DIFFUSE, &c) == AI_SUCCESS) {
      sum += Eigen::Vector3f(c.r, c.g, c.b);
      ++n;
    }
  }
  if (n == 0) return false;
  color = sum / static_cast<float>(n);
  return true;
}

void WriteObj(const std::filesystem::path& path, const TriangleMesh& mesh) {
  std::ofstream f(path);
  if (!f) throw ResourceError("cannot write " + path.string());
  f << "# written by pacstudio; metres\n";
  for (const auto& v : mesh.vertices) f << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  for (const auto& n : mesh.normals) f << "vn " << n.x() << ' ' << n.y() << ' ' << n.z() << '\n';
  for (std::size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
    f << 'f';
    for (int k = 0; k < 3; ++k) {
      const auto idx = mesh.indices[i + static_cast<std::size_t>(k)] + 1;
      f << ' ' << idx << "//" << idx;
    }
    f << '\n';
  }
  if (!f) throw ResourceError("cannot write " + path.string());
}

TriangleMesh ConvexHullMesh(const std::vector<Eigen::Vector3f>& points) {
  TriangleMesh out;
  if (points.size() < 4) return out;
  btConvexHullComputer hull;
  hull.compute(points.front().data(), static_cast<int>(sizeof(Eigen::Vector3f)), static_cast<int>(points.size()), 0, 0);
  auto vertex = [&](int i) {
    const btVector3& v = hull.vertices[i];
    return Eigen::Vector3f(v.x(), v.y(), v.z());
  };
  for (int f = 0; f < hull.faces.size(); ++f) {
    const btConvexHullComputer::Edge* first = &hull.edges[hull.faces[f]];
    const Eigen::Vector3f a = vertex(first->getSourceVertex());
    for (const btConvexHullComputer::Edge* e = first->getNextEdgeOfFace(); e->getTargetVertex() != first->getSourceVertex();
         e = e->getNextEdgeOfFace()) {
      const Eigen::Vector3f b = vertex(e->getSourceVertex()), c = vertex(e->getTargetVertex());
      const Eigen::Vector3f n = (b - a).cross(c - a);
      if (n.norm() < 1e-12f) continue;
      const auto base = static_cast<std::uint32_t>(out.vertices.size());
      for (const auto* p : {&a, &b, &c}) {
        out.vertices.push_back(*p);
        out.normals.push_back(n.normalized());
      }
      out.indices.insert(out.indices.end(), {base, base + 1, base + 2});
    }
  }
  // Make the winding face outwards whatever the hull's convention.
  if (ComputeMassProperties(out).volume_m3 < 0) {
    for (std::size_t i = 0; i + 2 < out.indices.size(); i += 3) std::swap(out.indices[i + 1], out.indices[i + 2]);
    for (auto& n : out.normals) n = -n;
  }
  return out;
}

MassProperties ComputeMassProperties(const TriangleMesh& mesh) {
  // Sum over signed tetrahedra (origin, a, b, c): volume, first and second moments.
  double vol = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // integral of x x^T dV
  for (std::size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
    const Eigen::Vector3d a = mesh.vertices[mesh.indices[i]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[mesh.indices[i + 1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[mesh.indices[i + 2]].cast<double>();
    const double v = a.dot(b.cross(c)) / 6.0;
    vol += v;
    first += v * (a + b + c) / 4.0;
    // For a tetrahedron with a vertex at the origin: integral of x x^T = V / 20 (sum p p^T + (sum p)(sum p)^T).
    const Eigen::Vector3d s = a + b + c;
    second += v / 20.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  MassProperties mp;
  mp.volume_m3 = vol;
  if (std::abs(vol) < 1e-15) return mp;
  mp.com = first / vol;
  const Eigen::Matrix3d cov = second / vol - mp.com * mp.com.transpose();  // per unit mass, about the COM
  mp.inertia = cov.trace() * Eigen::Matrix3d::Identity() - cov;
  return mp;
}

}  // namespace pac
