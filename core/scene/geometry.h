#pragma once
// Shapes as plain data, and their triangle meshes for rendering.
// Lengths are metres; every shape is expressed in its body's frame B.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace pac {

// An indexed triangle mesh with per-vertex normals, in metres.
struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3f> normals;   // Same size as vertices, unit length.
  std::vector<std::uint32_t> indices;     // Three per triangle, counter-clockwise seen from outside.

  std::size_t num_triangles() const { return indices.size() / 3; }
  void Append(const TriangleMesh& other);
};

enum class ShapeType { kBox, kSphere, kCylinder, kCapsule, kPlane, kMesh, kCompound };

struct Shape;
// One piece of a compound shape, posed in the compound's frame.
struct CompoundChild;

// A collision and render shape. Cylinders and capsules run along the body's z
// axis; a plane is z = 0 of the body frame with its normal along +z.
struct Shape {
  ShapeType type = ShapeType::kBox;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // box: full extents; sphere: (r, -, -);
                                                   // cylinder/capsule: (r, -, length of the straight part)
  std::shared_ptr<const TriangleMesh> mesh;        // kMesh only, already in metres.
  std::string mesh_source;                         // kMesh: where it came from (a file path), for JSON.
  std::shared_ptr<const std::vector<CompoundChild>> children;  // kCompound: convex pieces

  static Shape Box(double sx, double sy, double sz);
  static Shape Sphere(double radius);
  static Shape Cylinder(double radius, double length);
  static Shape Capsule(double radius, double length);
  static Shape Plane();
  static Shape Mesh(std::shared_ptr<const TriangleMesh> mesh, std::string source = {});
  static Shape Compound(std::vector<CompoundChild> children);
};

struct CompoundChild {
  Shape shape;  // not itself a compound
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
};

const char* ShapeTypeName(ShapeType type);
ShapeType ParseShapeType(const std::string& name);  // Throws UsageError.

// One drawn shape of a body, in the body's frame B.
struct Visual {
  Shape shape;
  Eigen::Isometry3d X_BV = Eigen::Isometry3d::Identity();
  Eigen::Vector3f color = Eigen::Vector3f(0.75f, 0.75f, 0.78f);  // RGB in [0, 1]
};

// What the renderer draws as one body (one mask id): its visuals, posed together.
struct VisualBody {
  std::string name;
  std::vector<Visual> visuals;
};

// The triangles that draw `shape` in its body frame. A plane is drawn as a
// square of side `plane_extent_m` centred on the body origin.
TriangleMesh Tessellate(const Shape& shape, double plane_extent_m = 40.0);

}  // namespace pac
