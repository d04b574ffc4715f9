#include "ui/camera_panel.h"

#include <algorithm>
#include <string>

#include "core/render/colormap.h"
#include "core/util/log.h"
#include "ui/panel_layout.h"

namespace pac {

void CameraPanel::Draw(ImVec2 pos, ImVec2 panel_size, Renderer& renderer, const CameraView& view) {
  BeginPanel("Camera", pos, panel_size);
  // What the network sees: the task camera's images from this snapshot.
  const Camera& camera = view.camera;
  redrew_ = drawn_.Changed(camera, *view.poses, view.options, view.bodies_version);
  if (redrew_) {
    RenderCameraImages(renderer, target_, camera, *view.poses, images_, view.options);
    depth_min_ = depth_max_ = 0.0;
    ColorizeDepth(images_.depth, depth_min_, depth_max_, depth_rgba_);
    depth_texture_.Upload(depth_rgba_);
  }

  ImGui::Text("task camera %d x %d, fov %.0f deg", camera.width, camera.height,
              camera.fov_y_rad * 180.0 / 3.14159265358979);
  const bool map = view.map != nullptr;
  const float avail_w = ImGui::GetContentRegionAvail().x;
  const bool replaying = view.replay != nullptr;
  // Replaying leaves room below for the stored observation beside the drawn one.
  const float avail_h = (replaying ? 0.62f : 1.0f) * ImGui::GetContentRegionAvail().y - 4.0f * ImGui::GetTextLineHeightWithSpacing();
  // With a map (nav), RGB and depth sit side by side above it.
  const float side = map ? 0.5f * avail_w - 4.0f : std::max(32.0f, std::min(avail_w, 0.5f * avail_h));
  const float scale_y = side / static_cast<float>(camera.height);
  const ImVec2 size(static_cast<float>(camera.width) * scale_y, side);
  ImGui::TextUnformatted(map ? "RGB | depth" : "RGB");
  ImGui::Image(ToImTexture(target_.color_texture()), size, ImVec2(0, 1), ImVec2(1, 0));
  if (map) {
    ImGui::SameLine();
  } else {
    ImGui::Text("Depth %.3f m (bright) to %.3f m (dark)", depth_min_, depth_max_);
  }
  const ImVec2 depth_origin = ImGui::GetCursorScreenPos();
  ImGui::Image(ToImTexture(depth_texture_.id()), size);
  if (map) ImGui::Text("Depth %.3f m (bright) to %.3f m (dark)", depth_min_, depth_max_);
  if (ImGui::IsItemHovered()) {
    const ImVec2 m = ImGui::GetIO().MousePos;
    const int u = std::clamp(static_cast<int>((m.x - depth_origin.x) / scale_y), 0, camera.width - 1);
    const int v = std::clamp(static_cast<int>((m.y - depth_origin.y) / scale_y), 0, camera.height - 1);
    hover_u_ = u;
    hover_v_ = v;
  }
  if (hover_u_ >= 0) {
    const float d = images_.depth.at(hover_u_, hover_v_);
    const std::uint32_t id = images_.mask.at(hover_u_, hover_v_);
    const char* body = id == 0 || id > view.bodies->size() ? "(none)" : (*view.bodies)[id - 1].name.c_str();
    ImGui::Text("pixel (%d, %d): %.4f m, %s", hover_u_, hover_v_, d, body);
  } else {
    ImGui::TextDisabled("hover the depth image for values");
  }
  if (const DemoRecord* r = view.replay) {
    // Replaying: the stored observation of this step beside the one drawn now.
    // After k actions the state is the one observation k was taken in.
    const std::size_t n = std::max(r->depth.size(), r->rgb.size());
    const auto step = std::min(static_cast<std::size_t>(std::max(view.replay_step, 0)), n - 1);
    ImGui::Separator();
    ImGui::Text("stored in the file (step %zu) | drawn now", step);
    const float half = 0.5f * ImGui::GetContentRegionAvail().x - 4.0f;
    if (step < r->rgb.size()) {
      stored_texture_.Upload(ToRgba(r->rgb[step]));
    } else if (step < r->depth.size()) {
      stored_texture_.Upload(ToRgba(r->depth[step]));
    }
    ImGui::Image(ToImTexture(stored_texture_.id()), ImVec2(half, half));
    ImGui::SameLine();
    ImGui::Image(ToImTexture(r->rgb.empty() ? depth_texture_.id() : target_.color_texture()), ImVec2(half, half),
                 r->rgb.empty() ? ImVec2(0, 0) : ImVec2(0, 1), r->rgb.empty() ? ImVec2(1, 1) : ImVec2(1, 0));
    if (step > 0 && !replay_compared_logged_) {  // once per replay: a re-simulated observation is on screen
      LogInfo("replay: step " + std::to_string(step) + " drawn beside its stored observation");
      replay_compared_logged_ = true;
    }
  } else {
    replay_compared_logged_ = false;
  }
  if (map) {
    // The room from above: obstacles, the expert's margin, the target, the trajectory.
    map_rgba_ = ToRgba(*view.map);
    map_texture_.Upload(map_rgba_);
    ImGui::Separator();
    ImGui::TextUnformatted("Map (from above, +x right)");
    const float mw = ImGui::GetContentRegionAvail().x;
    const float mh = mw * static_cast<float>(map_rgba_.height) / static_cast<float>(std::max(1, map_rgba_.width));
    ImGui::Image(ToImTexture(map_texture_.id()), ImVec2(mw, mh));
  }
  ImGui::End();
}

}  // namespace pac
