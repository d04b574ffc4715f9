#pragma once
// Procedural mugs: body, bottom, rim and handle from a few parameters, as a
// smooth render mesh and a compound of convex pieces for collision. The mug
// frame M has its origin at the centre of the bottom, z up, the handle on +x.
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

  static MugParams Sample(Rng& rng);  // SPEC.md's ranges
  nlohmann::json ToJson() const;
  static MugParams FromJson(const nlohmann::json& j);
};

struct MugModel {
  TriangleMesh mesh;                   // in M, for drawing and OBJ export
  std::vector<CompoundChild> pieces;   // convex collision pieces in M
  Eigen::Vector3d com_M = Eigen::Vector3d::Zero();      // centre of mass, uniform density
  Eigen::Vector3d inertia_diagonal = Eigen::Vector3d::Zero();  // kg m^2 about the COM, M's axes
};

MugModel BuildMug(const MugParams& p);

}  // namespace pac
