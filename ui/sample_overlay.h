#pragma once
// Decoded grasps and rolled-out paths drawn over a 3D view: the studio's
// latent explorer and Samples view, and the reports' samples figures.
#include <Eigen/Core>
#include <imgui.h>

#include <functional>
#include <vector>

#include "core/learn/posterior.h"

namespace pac {

// A world point to the draw list's pixel coordinates.
using Projector = std::function<ImVec2(const Eigen::Vector3d&)>;

// Where the samples are looked at from in an environment: close over the
// mug, above the pushing workspace, or high over the nav room. The reports'
// samples figures and the studio's framed view share it.
struct SamplesViewpoint {
  Eigen::Vector3d eye, target;  // world, m
  double fov_y_rad = 0.8;
};
SamplesViewpoint SamplesViewpointFor(const EnvSpec& spec);

// Green for success, red for failure; `alpha` 255 is opaque.
ImU32 OutcomeColour(bool success, int alpha = 255);

// A grasp (x, y, z, yaw): two fingers straddling the rim, their bar, and the orientation tail up from the hand.
void DrawGraspMarker(ImDrawList* draw, const Projector& px, const Eigen::VectorXd& grasp, ImU32 colour, float width);
// A path, with a dot at its start and a ring at its end when `ends`.
void DrawPathOverlay(ImDrawList* draw, const Projector& px, const std::vector<Eigen::Vector3d>& path, ImU32 colour, float width, bool ends);
// The Samples view: prior policies thin, posterior ones thick, green on success, red on failure.
void DrawSampleDraws(ImDrawList* draw, const Projector& px, const std::vector<SampleDraw>& draws, bool show_prior, bool show_posterior);

}  // namespace pac
