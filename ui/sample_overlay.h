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

// Green for success, red for failure; `alpha` 255 is opaque.
ImU32 OutcomeColour(bool success, int alpha = 255);

// A grasp (x, y, z, yaw): two fingers straddling the rim, their bar, and the orientation tail up from the hand.
void DrawGraspMarker(ImDrawList* draw, const Projector& px, const Eigen::VectorXd& grasp, ImU32 colour, float width);
// A path, with a dot at its start and a ring at its end when `ends`.
void DrawPathOverlay(ImDrawList* draw, const Projector& px, const std::vector<Eigen::Vector3d>& path, ImU32 colour, float width, bool ends);
// The Samples view: prior policies thin, posterior ones thick, green on success, red on failure.
void DrawSampleDraws(ImDrawList* draw, const Projector& px, const std::vector<SampleDraw>& draws, bool show_prior, bool show_posterior);

}  // namespace pac
