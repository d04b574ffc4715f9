#pragma once
// Procedural mugs: body, bottom, rim and handle from a few parameters, as a
// smooth render mesh and a compound of convex pieces for collision. The mug
// frame M has its origin at the centre of the bottom, z up, the handle on +x.
#include <filesystem>
#include <nlohmann/json_fwd.hpp>

#include "core/scene/geometry.h"
#include "core/util/rng.h"

namespace pac {

struct MugParams {
  double radius_m = 0.05;          // outer radius of the body (diameter 8.5 to 13 cm)
  double height_m = 0.10;
  double wall_m = 0.006;           // wall and bottom thickness
  double handle_radius_m = 0.03;   // radius of the handle's centre line (a half circle)
  double handle_thickness_m = 0.01;
  double handle_height_m = 0.05;   // height of the handle's centre above the bottom
  double mass_kg = 0.3;

  static MugParams Sample(Rng& rng);  // the paper's ranges (docs/TASKS.md)
  nlohmann::json ToJson() const;
  static MugParams FromJson(const nlohmann::json& j);
};

// Where a grasp can take the rim, in the mug frame M.
struct RimGeometry {
  Eigen::Vector2d centre_M = Eigen::Vector2d::Zero();  // of the rim circle
  double radius_m = 0.0;        // of the wall's centre line at the rim
  double wall_m = 0.0;          // wall thickness at the rim
  double height_m = 0.0;        // of the rim above the bottom
  double handle_angle = 0.0;    // direction of the handle from the centre (rad, about z)
};

struct MugModel {
  TriangleMesh mesh;                   // in M, for drawing and OBJ export
  std::vector<CompoundChild> pieces;   // convex collision pieces in M
  Eigen::Vector3d com_M = Eigen::Vector3d::Zero();      // centre of mass, uniform density
  Eigen::Vector3d inertia_diagonal = Eigen::Vector3d::Zero();  // kg m^2 about the COM, M's axes
  RimGeometry rim;
};

MugModel BuildMug(const MugParams& p);

// A mug-like object from a mesh file (any format assimp reads), standing
// upright (z up) with its bottom put at z = 0 and its rim centred on the
// origin. The rim is found from the mesh: the ring of vertices within 5 mm of
// the top, its centre, mean radius and thickness; the handle is the direction
// of the vertices furthest from the rim's axis. Collision: a bottom puck, the
// wall as convex hulls of 20 angular sectors, the handle as hulls of height
// bands. Throws InputError naming the file if it is unreadable or not mug-like
// (no open top ring).
MugModel ImportMug(const std::filesystem::path& file, double scale, double mass_kg);

}  // namespace pac
