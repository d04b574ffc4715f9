#include "core/scene/geometry.h"

#include <cmath>
#include <numbers>

#include "core/util/error.h"

namespace pac {
namespace {

using Eigen::Vector3f;

// One flat quad (two triangles) with corners a, b, c, d counter-clockwise.
void AddQuad(TriangleMesh& m, const Vector3f& a, const Vector3f& b, const Vector3f& c, const Vector3f& d) {
  const Vector3f n = (b - a).cross(c - a).normalized();
  const auto base = static_cast<std::uint32_t>(m.vertices.size());
  for (const auto* p : {&a, &b, &c, &d}) {
    m.vertices.push_back(*p);
    m.normals.push_back(n);
  }
  m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
}

TriangleMesh BoxMesh(const Eigen::Vector3d& size) {
  const Vector3f h = (0.5 * size).cast<float>();
  TriangleMesh m;
  const float x = h.x(), y = h.y(), z = h.z();
  AddQuad(m, {x, -y, -z}, {x, y, -z}, {x, y, z}, {x, -y, z});      // +x
  AddQuad(m, {-x, y, -z}, {-x, -y, -z}, {-x, -y, z}, {-x, y, z});  // -x
  AddQuad(m, {x, y, -z}, {-x, y, -z}, {-x, y, z}, {x, y, z});      // +y
  AddQuad(m, {-x, -y, -z}, {x, -y, -z}, {x, -y, z}, {-x, -y, z});  // -y
  AddQuad(m, {-x, -y, z}, {x, -y, z}, {x, y, z}, {-x, y, z});      // +z
  AddQuad(m, {-x, y, -z}, {x, y, -z}, {x, -y, -z}, {-x, -y, -z});  // -z
  return m;
}

// A sphere patch between polar angles [theta0, theta1], centred at `centre`.
void AddSphereBand(TriangleMesh& m, float r, const Vector3f& centre, double theta0, double theta1,
                   int slices, int stacks) {
  const auto base = static_cast<std::uint32_t>(m.vertices.size());
  for (int i = 0; i <= stacks; ++i) {
    const double th = theta0 + (theta1 - theta0) * i / stacks;
    for (int j = 0; j <= slices; ++j) {
      const double ph = 2.0 * std::numbers::pi * j / slices;
      const Vector3f n(static_cast<float>(std::sin(th) * std::cos(ph)),
                       static_cast<float>(std::sin(th) * std::sin(ph)), static_cast<float>(std::cos(th)));
      m.vertices.push_back(centre + r * n);
      m.normals.push_back(n);
    }
  }
  const auto row = static_cast<std::uint32_t>(slices + 1);
  for (int i = 0; i < stacks; ++i) {
    for (int j = 0; j < slices; ++j) {
      const std::uint32_t a = base + static_cast<std::uint32_t>(i) * row + static_cast<std::uint32_t>(j);
      const std::uint32_t b = a + row;
      m.indices.insert(m.indices.end(), {a, b, a + 1, a + 1, b, b + 1});
    }
  }
}

// The side of a cylinder of radius r from z0 to z1, plus caps if asked.
void AddCylinder(TriangleMesh& m, float r, float z0, float z1, int slices, bool caps) {
  const auto base = static_cast<std::uint32_t>(m.vertices.size());
  for (int j = 0; j <= slices; ++j) {
    const double ph = 2.0 * std::numbers::pi * j / slices;
    const Vector3f n(static_cast<float>(std::cos(ph)), static_cast<float>(std::sin(ph)), 0.0f);
    m.vertices.push_back(Vector3f(r * n.x(), r * n.y(), z0));
    m.normals.push_back(n);
    m.vertices.push_back(Vector3f(r * n.x(), r * n.y(), z1));
    m.normals.push_back(n);
  }
  for (int j = 0; j < slices; ++j) {
    const std::uint32_t a = base + 2 * static_cast<std::uint32_t>(j);
    m.indices.insert(m.indices.end(), {a, a + 2, a + 1, a + 1, a + 2, a + 3});
  }
  if (!caps) return;
  for (const float z : {z0, z1}) {
    const Vector3f n(0, 0, z == z1 ? 1.0f : -1.0f);
    const auto c = static_cast<std::uint32_t>(m.vertices.size());
    m.vertices.push_back(Vector3f(0, 0, z));
    m.normals.push_back(n);
    for (int j = 0; j <= slices; ++j) {
      const double ph = 2.0 * std::numbers::pi * j / slices;
      m.vertices.push_back(Vector3f(r * static_cast<float>(std::cos(ph)), r * static_cast<float>(std::sin(ph)), z));
      m.normals.push_back(n);
    }
    for (int j = 0; j < slices; ++j) {
      const std::uint32_t a = c + 1 + static_cast<std::uint32_t>(j);
      if (z == z1) {
        m.indices.insert(m.indices.end(), {c, a, a + 1});
      } else {
        m.indices.insert(m.indices.end(), {c, a + 1, a});
      }
    }
  }
}

}  // namespace

void TriangleMesh::Append(const TriangleMesh& other) {
  const auto base = static_cast<std::uint32_t>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  normals.insert(normals.end(), other.normals.begin(), other.normals.end());
  for (const auto i : other.indices) indices.push_back(base + i);
}

Shape Shape::Box(double sx, double sy, double sz) { return {ShapeType::kBox, {sx, sy, sz}, nullptr, {}, nullptr}; }
Shape Shape::Sphere(double r) { return {ShapeType::kSphere, {r, 0, 0}, nullptr, {}, nullptr}; }
Shape Shape::Cylinder(double r, double len) { return {ShapeType::kCylinder, {r, 0, len}, nullptr, {}, nullptr}; }
Shape Shape::Capsule(double r, double len) { return {ShapeType::kCapsule, {r, 0, len}, nullptr, {}, nullptr}; }
Shape Shape::Plane() { return {ShapeType::kPlane, Eigen::Vector3d::Zero(), nullptr, {}, nullptr}; }
Shape Shape::Mesh(std::shared_ptr<const TriangleMesh> mesh, std::string source) {
  return {ShapeType::kMesh, Eigen::Vector3d::Ones(), std::move(mesh), std::move(source), nullptr};
}
Shape Shape::Compound(std::vector<CompoundChild> children) {
  for (const auto& c : children) {
    if (c.shape.type == ShapeType::kCompound || c.shape.type == ShapeType::kPlane) {
      throw UsageError("a compound shape's pieces must be primitives or meshes");
    }
  }
  return {ShapeType::kCompound, Eigen::Vector3d::Zero(), nullptr, {},
          std::make_shared<const std::vector<CompoundChild>>(std::move(children))};
}

const char* ShapeTypeName(ShapeType type) {
  switch (type) {
    case ShapeType::kBox: return "box";
    case ShapeType::kSphere: return "sphere";
    case ShapeType::kCylinder: return "cylinder";
    case ShapeType::kCapsule: return "capsule";
    case ShapeType::kPlane: return "plane";
    case ShapeType::kMesh: return "mesh";
    case ShapeType::kCompound: return "compound";
  }
  return "?";
}

ShapeType ParseShapeType(const std::string& name) {
  for (auto t : {ShapeType::kBox, ShapeType::kSphere, ShapeType::kCylinder, ShapeType::kCapsule,
                 ShapeType::kPlane, ShapeType::kMesh, ShapeType::kCompound}) {
    if (name == ShapeTypeName(t)) return t;
  }
  throw UsageError("unknown shape type '" + name + "' (box, sphere, cylinder, capsule, plane, mesh)");
}

TriangleMesh Tessellate(const Shape& shape, double plane_extent_m) {
  constexpr int kSlices = 32;
  TriangleMesh m;
  switch (shape.type) {
    case ShapeType::kBox:
      return BoxMesh(shape.size);
    case ShapeType::kSphere:
      AddSphereBand(m, static_cast<float>(shape.size.x()), Vector3f::Zero(), 0.0, std::numbers::pi, kSlices, 16);
      return m;
    case ShapeType::kCylinder: {
      const auto hz = static_cast<float>(0.5 * shape.size.z());
      AddCylinder(m, static_cast<float>(shape.size.x()), -hz, hz, kSlices, true);
      return m;
    }
    case ShapeType::kCapsule: {
      const auto r = static_cast<float>(shape.size.x());
      const auto hz = static_cast<float>(0.5 * shape.size.z());
      AddCylinder(m, r, -hz, hz, kSlices, false);
      AddSphereBand(m, r, Vector3f(0, 0, hz), 0.0, 0.5 * std::numbers::pi, kSlices, 8);
      AddSphereBand(m, r, Vector3f(0, 0, -hz), 0.5 * std::numbers::pi, std::numbers::pi, kSlices, 8);
      return m;
    }
    case ShapeType::kPlane: {
      const auto h = static_cast<float>(0.5 * plane_extent_m);
      AddQuad(m, {-h, -h, 0}, {h, -h, 0}, {h, h, 0}, {-h, h, 0});
      return m;
    }
    case ShapeType::kMesh:
      if (shape.mesh == nullptr) throw UsageError("mesh shape without a mesh");
      return *shape.mesh;
    case ShapeType::kCompound:
      for (const CompoundChild& c : *shape.children) {
        TriangleMesh piece = Tessellate(c.shape, plane_extent_m);
        const Eigen::Isometry3f X = c.X_BC.cast<float>();
        for (auto& v : piece.vertices) v = X * v;
        for (auto& n : piece.normals) n = X.linear() * n;
        m.Append(piece);
      }
      return m;
  }
  return m;
}

}  // namespace pac
