#include "core/scene/mesh_io.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <LinearMath/btConvexHullComputer.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/util/error.h"
#include "core/util/isolated.h"

namespace pac {
namespace {

// What the importer made of a file, unscaled: every triangle sub-mesh with
// node transforms applied, and the mean colour of its materials.
struct Imported {
  std::vector<float> positions, normals;  // 3 per vertex
  std::vector<std::uint32_t> indices;     // 3 per triangle, into the vertices
  bool has_color = false;
  float color[3] = {0.0f, 0.0f, 0.0f};
};

// Limits a file is checked against before its data is used.
constexpr std::size_t kMaxMeshFileBytes = std::size_t{1} << 30;  // 1 GiB
constexpr std::size_t kMaxVertices = 20'000'000, kMaxTriangles = 20'000'000;

// In the importer's process: the file's triangles, or an error message.
std::string ImportHere(const std::filesystem::path& path, Imported& out) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      path.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_GenSmoothNormals |
                         aiProcess_PreTransformVertices | aiProcess_SortByPType | aiProcess_ValidateDataStructure);
  if (scene == nullptr) return std::string("cannot be read: ") + importer.GetErrorString();
  float sum[3] = {0.0f, 0.0f, 0.0f};
  int colours = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    if (mesh->mMaterialIndex < scene->mNumMaterials) {
      aiColor4D c;
      if (aiGetMaterialColor(scene->mMaterials[mesh->mMaterialIndex], AI_MATKEY_COLOR_DIFFUSE, &c) == AI_SUCCESS) {
        sum[0] += c.r;
        sum[1] += c.g;
        sum[2] += c.b;
        ++colours;
      }
    }
    if ((mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) == 0) continue;
    const std::size_t base = out.positions.size() / 3;
    if (base + mesh->mNumVertices > kMaxVertices) return "has more than " + std::to_string(kMaxVertices) + " vertices";
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& q = mesh->mVertices[v];
      out.positions.insert(out.positions.end(), {q.x, q.y, q.z});
      const aiVector3D n = mesh->HasNormals() ? mesh->mNormals[v] : aiVector3D(0.0f, 0.0f, 0.0f);
      out.normals.insert(out.normals.end(), {n.x, n.y, n.z});
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;
      if (out.indices.size() / 3 >= kMaxTriangles) return "has more than " + std::to_string(kMaxTriangles) + " triangles";
      for (unsigned k = 0; k < 3; ++k) {
        if (face.mIndices[k] >= mesh->mNumVertices) return "has a face naming vertex " + std::to_string(face.mIndices[k]) + " of " + std::to_string(mesh->mNumVertices);
        out.indices.push_back(static_cast<std::uint32_t>(base + face.mIndices[k]));
      }
    }
  }
  if (colours > 0) {
    out.has_color = true;
    for (int k = 0; k < 3; ++k) out.color[k] = sum[k] / static_cast<float>(colours);
  }
  return {};
}

template <class T>
void AppendVector(std::string& out, const std::vector<T>& v) {
  const std::uint64_t n = v.size();
  out.append(reinterpret_cast<const char*>(&n), sizeof n);
  out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

// Reads a vector AppendVector wrote, from `bytes` at `at`; false if it is cut short.
template <class T>
bool ReadVector(const std::string& bytes, std::size_t& at, std::vector<T>& v) {
  std::uint64_t n = 0;
  if (bytes.size() - at < sizeof n) return false;
  std::memcpy(&n, bytes.data() + at, sizeof n);
  at += sizeof n;
  if (n > (bytes.size() - at) / sizeof(T)) return false;
  v.resize(static_cast<std::size_t>(n));
  if (n > 0) std::memcpy(v.data(), bytes.data() + at, v.size() * sizeof(T));  // an empty vector's data() may be null
  at += v.size() * sizeof(T);
  return true;
}

// Assimp's parsers can loop forever or crash on a malformed file (fuzz_mesh
// found an endless loop in its PLY reader), so the import runs isolated
// (core/util/isolated.h).
Imported Import(const std::filesystem::path& path) {
  const std::string file = "mesh file " + path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(file + " does not exist");
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(file + " is not a regular file");
  if (std::filesystem::file_size(path, ec) > kMaxMeshFileBytes) throw InputError(file + " is larger than " + std::to_string(kMaxMeshFileBytes >> 20) + " MiB");
  const double limit_s = ReadTimeLimitSeconds();
  const IsolatedResult r = RunIsolated(
      [&] {
        Imported m;
        const std::string error = ImportHere(path, m);
        if (!error.empty()) throw InputError(error);
        std::string out;
        AppendVector(out, m.positions);
        AppendVector(out, m.normals);
        AppendVector(out, m.indices);
        out.push_back(m.has_color ? 1 : 0);
        out.append(reinterpret_cast<const char*>(m.color), sizeof m.color);
        return out;
      },
      limit_s);
  if (r.status == IsolatedResult::Status::kError) throw InputError(file + " " + r.bytes);
  if (r.status != IsolatedResult::Status::kOk) throw InputError(file + ": the importer " + DescribeFailure(r, limit_s));
  Imported m;
  std::size_t at = 0;
  if (!ReadVector(r.bytes, at, m.positions) || !ReadVector(r.bytes, at, m.normals) || !ReadVector(r.bytes, at, m.indices) ||
      r.bytes.size() - at != 1 + sizeof m.color) {
    throw InputError(file + ": the importer's answer is cut short");
  }
  m.has_color = r.bytes[at] != 0;
  std::memcpy(m.color, r.bytes.data() + at + 1, sizeof m.color);
  if (m.normals.size() != m.positions.size() || m.positions.size() % 3 != 0 || m.indices.size() % 3 != 0) {
    throw InputError(file + ": the importer's answer is inconsistent");
  }
  return m;
}

}  // namespace

std::shared_ptr<TriangleMesh> LoadMesh(const std::filesystem::path& path, const Eigen::Vector3d& scale) {
  if (!scale.allFinite() || (scale.array() == 0.0).any()) {
    throw InputError("mesh file " + path.string() + ": the scale (" + std::to_string(scale.x()) + ", " + std::to_string(scale.y()) + ", " +
                     std::to_string(scale.z()) + ") must be finite and non-zero");
  }
  const Imported m = Import(path);
  auto out = std::make_shared<TriangleMesh>();
  const Eigen::Vector3f s = scale.cast<float>();
  // Mirroring scales flip the winding; the normals follow the scaled geometry.
  const Eigen::Vector3f normal_scale(1.0f / s.x(), 1.0f / s.y(), 1.0f / s.z());
  const std::size_t nv = m.positions.size() / 3;
  out->vertices.reserve(nv);
  out->normals.reserve(nv);
  for (std::size_t v = 0; v < nv; ++v) {
    const Eigen::Vector3f p(m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]);
    if (!p.allFinite()) throw InputError("mesh file " + path.string() + ": vertex " + std::to_string(v) + " is not finite");
    out->vertices.push_back(p.cwiseProduct(s));
    Eigen::Vector3f n = Eigen::Vector3f(m.normals[3 * v], m.normals[3 * v + 1], m.normals[3 * v + 2]).cwiseProduct(normal_scale);
    n = n.allFinite() && n.norm() > 0 ? n.normalized() : Eigen::Vector3f::UnitZ();
    out->normals.push_back(n);
  }
  for (const std::uint32_t i : m.indices) {
    if (i >= nv) throw InputError("mesh file " + path.string() + ": a face names vertex " + std::to_string(i) + " of " + std::to_string(nv));
  }
  out->indices = m.indices;
  if (out->indices.empty()) throw InputError("mesh file " + path.string() + " has no triangles");
  return out;
}

bool MeshFileColor(const std::filesystem::path& path, Eigen::Vector3f& color) {
  const Imported m = Import(path);
  if (!m.has_color) return false;
  color = Eigen::Vector3f(m.color[0], m.color[1], m.color[2]);
  return color.allFinite();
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
  // Bullet's hull computer loops forever on a NaN or infinite point.
  for (const auto& p : points) {
    if (!p.allFinite()) return out;
  }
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
