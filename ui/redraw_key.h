#pragma once
// What a 3D view's picture depends on, so that a panel draws it again only
// when that changed. On a machine without a GPU (llvmpipe) a frame of the
// viewport costs tens of milliseconds of CPU: a studio showing a scene at rest
// while it trains or rolls out would spend its cores on the same picture 60
// times a second (an idle studio under Xvfb used 1.7 cores of 2).
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "core/render/renderer.h"
#include "core/scene/camera.h"

namespace pac {

class RedrawKey {
 public:
  // True when the camera, the bodies' poses, the options or the bodies drawn
  // (their version, which the studio raises with each new scene) differ from
  // the last call's; the key then becomes these.
  bool Changed(const Camera& camera, const std::vector<Eigen::Isometry3d>& poses, const RenderOptions& options, std::uint64_t bodies_version) {
    const bool same = valid_ && bodies_version == bodies_version_ && SameCamera(camera) && SamePoses(poses) && SameOptions(options);
    if (same) return false;
    valid_ = true;
    camera_ = camera;
    poses_ = poses;
    options_ = options;
    bodies_version_ = bodies_version;
    return true;
  }

 private:
  bool SameCamera(const Camera& c) const {
    return c.width == camera_.width && c.height == camera_.height && c.fov_y_rad == camera_.fov_y_rad && c.near_m == camera_.near_m &&
           c.far_m == camera_.far_m && c.X_WC.matrix() == camera_.X_WC.matrix();
  }
  bool SamePoses(const std::vector<Eigen::Isometry3d>& p) const {
    if (p.size() != poses_.size()) return false;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p[i].matrix() != poses_[i].matrix()) return false;
    }
    return true;
  }
  bool SameOptions(const RenderOptions& o) const {
    const RenderOptions& k = options_;
    return o.draw_grid == k.draw_grid && o.grid_z_m == k.grid_z_m && o.grid_half_extent_m == k.grid_half_extent_m &&
           o.grid_spacing_m == k.grid_spacing_m && o.background == k.background && o.light_dir_W == k.light_dir_W && o.hidden == k.hidden &&
           o.write_colour == k.write_colour && o.write_ids == k.write_ids;
  }

  bool valid_ = false;
  Camera camera_;
  std::vector<Eigen::Isometry3d> poses_;
  RenderOptions options_;
  std::uint64_t bodies_version_ = 0;
};

}  // namespace pac
