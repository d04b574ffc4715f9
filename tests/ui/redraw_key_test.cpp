// The key a 3D view is redrawn by: the first call draws, the same inputs do
// not, and each thing the picture depends on does.
#include "ui/redraw_key.h"

#include <gtest/gtest.h>

namespace pac {
namespace {

TEST(RedrawKeyTest, EachInputThePictureDependsOnRedrawsItAndNothingElseDoes) {
  RedrawKey key;
  Camera camera;
  std::vector<Eigen::Isometry3d> poses(3, Eigen::Isometry3d::Identity());
  RenderOptions options;
  EXPECT_TRUE(key.Changed(camera, poses, options, 1)) << "nothing drawn yet";
  EXPECT_FALSE(key.Changed(camera, poses, options, 1));
  poses[1].translation().x() = 1e-9;
  EXPECT_TRUE(key.Changed(camera, poses, options, 1)) << "a body moved";
  EXPECT_FALSE(key.Changed(camera, poses, options, 1));
  EXPECT_TRUE(key.Changed(camera, poses, options, 2)) << "a new scene with as many bodies";
  camera.X_WC.translation().z() = 0.5;
  EXPECT_TRUE(key.Changed(camera, poses, options, 2)) << "the camera moved";
  camera.width = 151;
  EXPECT_TRUE(key.Changed(camera, poses, options, 2)) << "the view was resized";
  options.hidden = {false, true};
  EXPECT_TRUE(key.Changed(camera, poses, options, 2)) << "a body hidden";
  options.draw_grid = true;
  EXPECT_TRUE(key.Changed(camera, poses, options, 2)) << "the grid";
  poses.pop_back();
  EXPECT_TRUE(key.Changed(camera, poses, options, 2)) << "a body fewer";
  EXPECT_FALSE(key.Changed(camera, poses, options, 2));
}

}  // namespace
}  // namespace pac
