#pragma once
// Small Dear ImGui helpers the panels share.
#include <imgui.h>

#include <string>

namespace pac {

// Text in a colour, wrapped at the panel's width (ImGui::TextColored does not
// wrap: an error or a guarantee longer than the panel was cut off).
inline void ColouredTextWrapped(const ImVec4& colour, const std::string& text) {
  ImGui::PushStyleColor(ImGuiCol_Text, colour);
  ImGui::TextWrapped("%s", text.c_str());
  ImGui::PopStyleColor();
}

}  // namespace pac
