#pragma once
// The studio's tiled layout: the panels' rectangles for a window size, and
// how each panel window begins (fixed, no title-bar collapse, no saved settings).
#include <imgui.h>

#include <algorithm>

namespace pac {

struct PanelLayout {
  ImVec2 sim_pos, sim_size, view_pos, view_size, cam_pos, cam_size, log_pos, log_size, status_pos, status_size;

  static PanelLayout For(float w, float h) {
    constexpr float kLeft = 300.0f, kRight = 330.0f, kLog = 160.0f, kStatus = 26.0f;
    const float top_h = std::max(100.0f, h - kLog - kStatus);
    PanelLayout l;
    l.sim_pos = {0, 0};
    l.sim_size = {kLeft, top_h};
    l.view_pos = {kLeft, 0};
    l.view_size = {std::max(100.0f, w - kLeft - kRight), top_h};
    l.cam_pos = {w - kRight, 0};
    l.cam_size = {kRight, top_h};
    l.log_pos = {0, top_h};
    l.log_size = {w, kLog};
    l.status_pos = {0, h - kStatus};
    l.status_size = {w, kStatus};
    return l;
  }
};

inline void BeginPanel(const char* name, ImVec2 pos, ImVec2 size, ImGuiWindowFlags extra = 0) {
  constexpr ImGuiWindowFlags kPanelFlags = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                                           ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoSavedSettings;
  ImGui::SetNextWindowPos(pos, ImGuiCond_Always);
  ImGui::SetNextWindowSize(size, ImGuiCond_Always);
  ImGui::Begin(name, nullptr, kPanelFlags | extra);
}

}  // namespace pac
