#include "core/tasks/mug.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include "core/scene/mesh_io.h"
#include "core/util/error.h"

namespace pac {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kWallPieces = 20;
constexpr int kHandlePieces = 7;
constexpr int kSlices = 40;

using Eigen::Vector3f;

void AddVertex(TriangleMesh& m, const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  m.vertices.push_back(p.cast<float>());
  m.normals.push_back(n.normalized().cast<float>());
}

// A cylindrical band of radius r from z0 to z1; normals outward (or inward).
void AddBand(TriangleMesh& m, double r, double z0, double z1, bool outward) {
  const auto base = static_cast<std::uint32_t>(m.vertices.size());
  for (int j = 0; j <= kSlices; ++j) {
    const double a = 2 * kPi * j / kSlices;
    const Eigen::Vector3d n(std::cos(a), std::sin(a), 0);
    AddVertex(m, Eigen::Vector3d(r * n.x(), r * n.y(), z0), outward ? n : -n);
    AddVertex(m, Eigen::Vector3d(r * n.x(), r * n.y(), z1), outward ? n : -n);
  }
  for (std::uint32_t j = 0; j < kSlices; ++j) {
    const std::uint32_t a = base + 2 * j;
    if (outward) {
      m.indices.insert(m.indices.end(), {a, a + 2, a + 1, a + 1, a + 2, a + 3});
    } else {
      m.indices.insert(m.indices.end(), {a, a + 1, a + 2, a + 1, a + 3, a + 2});
    }
  }
}

// A flat ring between radii r0 < r1 at height z, facing up or down (r0 = 0: a disk).
void AddRing(TriangleMesh& m, double r0, double r1, double z, bool up) {
  const auto base = static_cast<std::uint32_t>(m.vertices.size());
  const Eigen::Vector3d n(0, 0, up ? 1 : -1);
  for (int j = 0; j <= kSlices; ++j) {
    const double a = 2 * kPi * j / kSlices;
    AddVertex(m, Eigen::Vector3d(r0 * std::cos(a), r0 * std::sin(a), z), n);
    AddVertex(m, Eigen::Vector3d(r1 * std::cos(a), r1 * std::sin(a), z), n);
  }
  for (std::uint32_t j = 0; j < kSlices; ++j) {
    const std::uint32_t a = base + 2 * j;
    if (up) {
      m.indices.insert(m.indices.end(), {a, a + 1, a + 2, a + 1, a + 3, a + 2});
    } else {
      m.indices.insert(m.indices.end(), {a, a + 2, a + 1, a + 1, a + 2, a + 3});
    }
  }
}

// The handle: a tube of radius `tube` along a half circle of radius `r`
// centred at `c` in the xz plane, from below (angle -90 deg) to above (+90 deg).
void AddHandleTube(TriangleMesh& m, const Eigen::Vector3d& c, double r, double tube) {
  constexpr int kAlong = 24, kAround = 12;
  const auto base = static_cast<std::uint32_t>(m.vertices.size());
  for (int i = 0; i <= kAlong; ++i) {
    const double a = -kPi / 2 + kPi * i / kAlong;
    const Eigen::Vector3d centre = c + r * Eigen::Vector3d(std::cos(a), 0, std::sin(a));
    const Eigen::Vector3d radial(std::cos(a), 0, std::sin(a));
    const Eigen::Vector3d side(0, 1, 0);
    for (int k = 0; k <= kAround; ++k) {
      const double b = 2 * kPi * k / kAround;
      const Eigen::Vector3d n = std::cos(b) * radial + std::sin(b) * side;
      AddVertex(m, centre + tube * n, n);
    }
  }
  const auto row = static_cast<std::uint32_t>(kAround + 1);
  for (std::uint32_t i = 0; i < kAlong; ++i) {
    for (std::uint32_t k = 0; k < kAround; ++k) {
      const std::uint32_t a = base + i * row + k, b = a + row;
      m.indices.insert(m.indices.end(), {a, b, a + 1, a + 1, b, b + 1});
    }
  }
}

// Volume and inertia (about its own centre, own axes, for density 1) of a piece.
void PieceMass(const Shape& s, double& volume, Eigen::Vector3d& inertia_unit_density) {
  if (s.type == ShapeType::kBox) {
    const Eigen::Vector3d d = s.size;
    volume = d.prod();
    inertia_unit_density = volume / 12.0 * Eigen::Vector3d(d.y() * d.y() + d.z() * d.z(), d.x() * d.x() + d.z() * d.z(),
                                                            d.x() * d.x() + d.y() * d.y());
  } else {  // cylinder or capsule along z, treated as a cylinder of the full length
    const double r = s.size.x(), h = s.size.z() + (s.type == ShapeType::kCapsule ? 2 * r : 0.0);
    volume = kPi * r * r * h;
    const double ixx = volume * (3 * r * r + h * h) / 12.0;
    inertia_unit_density = Eigen::Vector3d(ixx, ixx, volume * r * r / 2.0);
  }
}

}  // namespace

MugParams MugParams::Sample(Rng& rng) {
  MugParams p;
  p.radius_m = 0.5 * rng.Uniform(0.085, 0.13);
  p.height_m = rng.Uniform(0.08, 0.12);
  p.wall_m = rng.Uniform(0.004, 0.008);
  p.handle_radius_m = rng.Uniform(0.022, 0.034);
  p.handle_thickness_m = rng.Uniform(0.008, 0.012);
  p.handle_height_m = p.height_m * rng.Uniform(0.45, 0.6);
  // The handle stays between the bottom and the rim, 1 cm clear of each.
  p.handle_radius_m = std::min({p.handle_radius_m, p.handle_height_m - 0.01, p.height_m - p.handle_height_m - 0.01});
  p.mass_kg = rng.Uniform(0.1, 0.5);
  return p;
}

nlohmann::json MugParams::ToJson() const {
  return {{"radius_m", radius_m}, {"height_m", height_m}, {"wall_m", wall_m}, {"handle_radius_m", handle_radius_m},
          {"handle_thickness_m", handle_thickness_m}, {"handle_height_m", handle_height_m}, {"mass_kg", mass_kg}};
}

MugParams MugParams::FromJson(const nlohmann::json& j) {
  MugParams p;
  p.radius_m = j.at("radius_m").get<double>();
  p.height_m = j.at("height_m").get<double>();
  p.wall_m = j.at("wall_m").get<double>();
  p.handle_radius_m = j.at("handle_radius_m").get<double>();
  p.handle_thickness_m = j.at("handle_thickness_m").get<double>();
  p.handle_height_m = j.at("handle_height_m").get<double>();
  p.mass_kg = j.at("mass_kg").get<double>();
  return p;
}

MugModel BuildMug(const MugParams& p) {
  MugModel mug;
  const double R = p.radius_m, H = p.height_m, t = p.wall_m, ri = R - t;
  // Drawn surfaces: outside, inside, rim, bottom, inner floor, handle.
  AddBand(mug.mesh, R, 0.0, H, true);
  AddBand(mug.mesh, ri, t, H, false);
  AddRing(mug.mesh, ri, R, H, true);
  AddRing(mug.mesh, 0.0, R, 0.0, false);
  AddRing(mug.mesh, 0.0, ri, t, true);
  const Eigen::Vector3d handle_centre(R - 0.5 * t, 0, p.handle_height_m);
  AddHandleTube(mug.mesh, handle_centre, p.handle_radius_m, 0.5 * p.handle_thickness_m);

  // Collision: a bottom disk, the wall as boxes around the circumference, the handle as capsules.
  mug.pieces.push_back({Shape::Cylinder(R, t), Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.5 * t))});
  const double chord = 2.0 * (R - 0.5 * t) * std::sin(kPi / kWallPieces) * 1.05;
  for (int k = 0; k < kWallPieces; ++k) {
    const double a = 2 * kPi * k / kWallPieces;
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = Eigen::Vector3d((R - 0.5 * t) * std::cos(a), (R - 0.5 * t) * std::sin(a), t + 0.5 * (H - t));
    X.linear() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    mug.pieces.push_back({Shape::Box(t, chord, H - t), X});
  }
  for (int k = 0; k < kHandlePieces; ++k) {
    const double a0 = -kPi / 2 + kPi * k / kHandlePieces, a1 = -kPi / 2 + kPi * (k + 1) / kHandlePieces;
    const Eigen::Vector3d p0 = handle_centre + p.handle_radius_m * Eigen::Vector3d(std::cos(a0), 0, std::sin(a0));
    const Eigen::Vector3d p1 = handle_centre + p.handle_radius_m * Eigen::Vector3d(std::cos(a1), 0, std::sin(a1));
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = 0.5 * (p0 + p1);
    X.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), (p1 - p0).normalized()).toRotationMatrix();
    mug.pieces.push_back({Shape::Capsule(0.5 * p.handle_thickness_m, (p1 - p0).norm()), X});
  }

  // Uniform density over the pieces: mass, centre of mass, inertia (parallel axes).
  double volume = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  std::vector<double> volumes;
  std::vector<Eigen::Vector3d> inertias;
  for (const auto& piece : mug.pieces) {
    double v = 0;
    Eigen::Vector3d i;
    PieceMass(piece.shape, v, i);
    volumes.push_back(v);
    inertias.push_back(i);
    volume += v;
    first += v * piece.X_BC.translation();
  }
  mug.com_M = first / volume;
  const double density = p.mass_kg / volume;
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < mug.pieces.size(); ++k) {
    const Eigen::Matrix3d R_MC = mug.pieces[k].X_BC.linear();
    const Eigen::Vector3d d = mug.pieces[k].X_BC.translation() - mug.com_M;
    const double m = density * volumes[k];
    I += density * R_MC * inertias[k].asDiagonal() * R_MC.transpose() +
         m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  // The mug is symmetric about its xz plane; the small xz product (from the handle) is dropped.
  mug.inertia_diagonal = I.diagonal();
  mug.rim = {Eigen::Vector2d::Zero(), R - 0.5 * t, t, H, 0.0};
  return mug;
}

namespace {

// Uniform-density mass properties of convex pieces given as hull point sets.
void HullMassProperties(MugModel& mug, double mass_kg) {
  double volume = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  std::vector<MassProperties> props;
  for (const auto& piece : mug.pieces) {
    // The hull's mass properties from its own points (a closed convex hull mesh).
    props.push_back(ComputeMassProperties(*piece.shape.mesh));
    volume += props.back().volume_m3;
    first += props.back().volume_m3 * props.back().com;
  }
  mug.com_M = first / volume;
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  for (const auto& mp : props) {
    const double m = mass_kg * mp.volume_m3 / volume;
    const Eigen::Vector3d d = mp.com - mug.com_M;
    I += m * mp.inertia + m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  mug.inertia_diagonal = I.diagonal().cwiseMax(1e-7);
}

}  // namespace

MugModel ImportMug(const std::filesystem::path& file, double scale, double mass_kg) {
  const auto loaded = LoadMesh(file, Eigen::Vector3d::Constant(scale));
  MugModel mug;
  mug.mesh = *loaded;
  // Bottom at z = 0.
  float zmin = 1e9f, zmax = -1e9f;
  for (const auto& v : mug.mesh.vertices) zmin = std::min(zmin, v.z()), zmax = std::max(zmax, v.z());
  // The rim ring: vertices within 5 mm of the top. Its centre from its extent.
  Eigen::Vector2f lo(1e9f, 1e9f), hi(-1e9f, -1e9f);
  for (const auto& v : mug.mesh.vertices) {
    if (v.z() > zmax - 0.005f) lo = lo.cwiseMin(v.head<2>()), hi = hi.cwiseMax(v.head<2>());
  }
  const Eigen::Vector3f shift(-0.5f * (lo.x() + hi.x()), -0.5f * (lo.y() + hi.y()), -zmin);
  for (auto& v : mug.mesh.vertices) v += shift;
  const double height = zmax - zmin;
  double r_in = 1e9, r_out = 0.0, r_sum = 0.0;
  int n_top = 0;
  for (const auto& v : mug.mesh.vertices) {
    if (v.z() > height - 0.005) {
      const double r = v.head<2>().cast<double>().norm();
      r_in = std::min(r_in, r), r_out = std::max(r_out, r), r_sum += r;
      ++n_top;
    }
  }
  if (n_top < 8 || r_in < 0.2 * r_out || r_out - r_in > 0.03) {
    throw InputError("object " + file.string() + " is not mug-like: no open ring of vertices at its top (rim radii " +
                     std::to_string(r_in) + " to " + std::to_string(r_out) + " m)");
  }
  // The handle: the direction of the vertex furthest from the rim's axis.
  double r_max = 0.0, handle_angle = 0.0;
  for (const auto& v : mug.mesh.vertices) {
    const double r = v.head<2>().cast<double>().norm();
    if (r > r_max) r_max = r, handle_angle = std::atan2(v.y(), v.x());
  }
  mug.rim = {Eigen::Vector2d::Zero(), 0.5 * (r_in + r_out), r_out - r_in, height, handle_angle};

  // Convex pieces from vertex sets: bottom puck, wall sectors, handle bands.
  const double puck = std::min(0.01, 0.2 * height);
  std::vector<std::vector<Eigen::Vector3f>> sets(1 + kWallPieces + 4);
  for (const auto& v : mug.mesh.vertices) {
    const double r = v.head<2>().cast<double>().norm();
    if (v.z() < puck) sets[0].push_back(v);
    if (r > r_out + 0.002) {
      const int band = std::clamp(static_cast<int>(4.0 * v.z() / height), 0, 3);
      sets[static_cast<std::size_t>(1 + kWallPieces + band)].push_back(v);
    } else if (r >= r_in - 0.001) {
      double a = std::atan2(v.y(), v.x());
      if (a < 0) a += 2 * kPi;
      const int sector = std::min(static_cast<int>(a / (2 * kPi) * kWallPieces), kWallPieces - 1);
      sets[static_cast<std::size_t>(1 + sector)].push_back(v);
      // Vertices on a sector's edge belong to both neighbours, so the wall has no gaps.
      const double frac = a / (2 * kPi) * kWallPieces - sector;
      if (frac < 0.1) sets[static_cast<std::size_t>(1 + (sector + kWallPieces - 1) % kWallPieces)].push_back(v);
      if (frac > 0.9) sets[static_cast<std::size_t>(1 + (sector + 1) % kWallPieces)].push_back(v);
    }
  }
  for (const auto& set : sets) {
    if (set.size() < 4) continue;
    auto hull = std::make_shared<TriangleMesh>(ConvexHullMesh(set));
    if (hull->indices.empty() || ComputeMassProperties(*hull).volume_m3 < 1e-9) continue;
    mug.pieces.push_back({Shape::Mesh(hull, file.string()), Eigen::Isometry3d::Identity()});
  }
  if (mug.pieces.size() < 4) throw InputError("object " + file.string() + " gives too few collision pieces");
  HullMassProperties(mug, mass_kg);
  return mug;
}

}  // namespace pac
