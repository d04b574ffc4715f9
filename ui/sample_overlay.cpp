#include "ui/sample_overlay.h"

#include <cmath>
#include <numbers>

namespace pac {

ImU32 OutcomeColour(bool success, int alpha) {
  return success ? IM_COL32(60, 220, 90, alpha) : IM_COL32(235, 60, 50, alpha);
}

void DrawGraspMarker(ImDrawList* draw, const Projector& px, const Eigen::VectorXd& a, ImU32 c, float width) {
  const Eigen::Vector3d p(a[0], a[1], a[2]);
  const Eigen::Vector3d across(std::sin(a[3]), -std::cos(a[3]), 0.0);
  const Eigen::Vector3d up(0, 0, 0.05), left = p + 0.04 * across, right = p - 0.04 * across;
  draw->AddLine(px(left), px(left + up), c, width);
  draw->AddLine(px(right), px(right + up), c, width);
  draw->AddLine(px(left + up), px(right + up), c, width);
  draw->AddLine(px(p + up), px(p + 2.2 * up), c, 0.7f * width);  // the orientation tail
  draw->AddCircleFilled(px(p), width, c);
}

void DrawPathOverlay(ImDrawList* draw, const Projector& px, const std::vector<Eigen::Vector3d>& path, ImU32 c, float width, bool ends) {
  if (path.size() < 2) return;
  std::vector<ImVec2> pts;
  pts.reserve(path.size());
  for (const auto& q : path) pts.push_back(px(q));
  draw->AddPolyline(pts.data(), static_cast<int>(pts.size()), c, ImDrawFlags_None, width);
  if (ends) {
    draw->AddCircleFilled(pts.front(), width + 1.0f, c);
    draw->AddCircle(pts.back(), 2.0f * width + 1.0f, c, 0, 0.8f * width);
  }
}

void DrawSampleDraws(ImDrawList* draw, const Projector& px, const std::vector<SampleDraw>& draws, bool show_prior, bool show_posterior) {
  for (const SampleDraw& d : draws) {
    if (d.posterior ? !show_posterior : !show_prior) continue;
    const ImU32 c = OutcomeColour(d.success, d.posterior ? 255 : 170);
    const float width = d.posterior ? 3.0f : 1.5f;
    if (d.grasp) {
      DrawGraspMarker(draw, px, *d.grasp, c, width);
    } else {
      DrawPathOverlay(draw, px, d.path, c, width, false);
    }
  }
}

}  // namespace pac
