// The renderer against analytic truth, in an EGL context (no display needed).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <thread>

#include "core/render/gl_context.h"
#include "core/render/renderer.h"
#include "core/sim/world.h"

namespace pac {
namespace {

// Counter-clockwise convex hull of 2-D points (Andrew's monotone chain).
std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  auto turn = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && turn(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && turn(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

class DepthTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scene_ = LoadScene("tabletop");
    poses_ = World(scene_).VisualPoses();  // initial poses: the cube's centre is exactly at z = 0.025
    renderer_ = std::make_unique<Renderer>();
    renderer_->SetScene(scene_);
    table_id_ = static_cast<std::uint32_t>(scene_.BodyIndex("table_top") + 1);
    cube_id_ = static_cast<std::uint32_t>(scene_.BodyIndex("cube") + 1);
  }
  void TearDown() override { renderer_.reset(); }

  CameraImages Render(const Camera& camera) {
    CameraImages images;
    RenderCameraImages(*renderer_, target_, camera, poses_, images);
    return images;
  }

  // Checks, for a camera looking straight down from height h over the table:
  // every table pixel reads h; every pixel whose ray meets the cube's top face
  // reads h - 0.05; the cube's silhouette is where the pinhole model puts its
  // corners, and its centre projects onto a cube pixel.
  void CheckLookingDown(const Camera& camera, double h) {
    const CameraImages im = Render(camera);
    const Eigen::Vector3d cube = poses_[static_cast<std::size_t>(cube_id_ - 1)].translation();
    const Eigen::Matrix3d R = camera.X_WC.linear();
    const Eigen::Vector3d eye = camera.X_WC.translation();
    int table_pixels = 0, top_pixels = 0;
    double worst_table = 0.0, worst_top = 0.0;
    int cube_pixels = 0;
    double cube_su = 0.0, cube_sv = 0.0;
    for (int v = 0; v < camera.height; ++v) {
      for (int u = 0; u < camera.width; ++u) {
        const float d = im.depth.at(u, v);
        const std::uint32_t id = im.mask.at(u, v);
        if (id == table_id_) {
          ++table_pixels;
          worst_table = std::max(worst_table, std::abs(d - h));
        }
        if (id == cube_id_) {
          ++cube_pixels;
          cube_su += u;
          cube_sv += v;
        }
        // Where does this pixel's ray meet the plane of the cube's top (z = 0.05)?
        const Eigen::Vector3d ray = R * Eigen::Vector3d((u - camera.cx()) / camera.fx(), (v - camera.cy()) / camera.fy(), 1);
        const Eigen::Vector3d hit = eye + ray * ((0.05 - eye.z()) / ray.z());
        if (std::abs(hit.x() - cube.x()) < 0.024 && std::abs(hit.y() - cube.y()) < 0.024) {
          ++top_pixels;
          EXPECT_EQ(id, cube_id_) << "pixel " << u << ", " << v;
          worst_top = std::max(worst_top, std::abs(d - (h - 0.05)));
        }
      }
    }
    EXPECT_GT(table_pixels, camera.width * camera.height / 2);
    EXPECT_LT(worst_table, 1e-3) << "table depth off by " << worst_table << " m";
    ASSERT_GT(top_pixels, 10);
    EXPECT_LT(worst_top, 1e-3) << "cube top depth off by " << worst_top << " m";
    // The silhouette against the convex hull of the projected corners: same
    // area, same centroid (the centroid of covered pixel centres is within a
    // small fraction of a pixel of the polygon's).
    std::vector<Eigen::Vector2d> corners;
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d p = cube + 0.025 * Eigen::Vector3d(corner & 1 ? 1 : -1, corner & 2 ? 1 : -1, corner & 4 ? 1 : -1);
      corners.push_back(camera.Project(p));
    }
    const auto hull = ConvexHull(corners);
    double area = 0.0;
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (std::size_t i = 0; i < hull.size(); ++i) {
      const Eigen::Vector2d& a = hull[i];
      const Eigen::Vector2d& b = hull[(i + 1) % hull.size()];
      const double cross = a.x() * b.y() - b.x() * a.y();
      area += 0.5 * cross;
      centroid += (a + b) * cross / 6.0;
    }
    centroid /= area;
    EXPECT_NEAR(cube_pixels, area, 0.05 * area + 4.0);
    EXPECT_NEAR(cube_su / cube_pixels, centroid.x(), 1.0);
    EXPECT_NEAR(cube_sv / cube_pixels, centroid.y(), 1.0);
    const Eigen::Vector2d c_uv = camera.Project(cube);
    EXPECT_EQ(im.mask.at(static_cast<int>(std::lround(c_uv.x())), static_cast<int>(std::lround(c_uv.y()))), cube_id_);
  }

  EglContext context_;
  SceneDesc scene_;
  std::vector<Eigen::Isometry3d> poses_;
  std::unique_ptr<Renderer> renderer_;
  RenderTarget target_;
  std::uint32_t table_id_ = 0, cube_id_ = 0;
};

TEST_F(DepthTest, TaskCameraSeesTableAtSeventyCentimetresAndCubeTopAtSixtyFive) {
  const Camera& cam = scene_.GetCamera(kTaskCamera);
  ASSERT_EQ(cam.width, 150);
  CheckLookingDown(cam, 0.7);
  // The cube's centre (0.5, 0.1, 0.025): y = +0.1 is to the image's left.
  const Eigen::Vector2d uv = cam.Project({0.5, 0.1, 0.025});
  EXPECT_NEAR(uv.x(), 74.5 - 75.0 * 0.1 / 0.675, 1e-9);
  EXPECT_NEAR(uv.y(), 74.5, 1e-9);
}

TEST_F(DepthTest, AnotherSizeAndPoseLookingDown) {
  Camera cam;
  cam.width = 640;
  cam.height = 480;
  cam.fov_y_rad = 60.0 * M_PI / 180.0;
  cam.near_m = 0.1;
  cam.far_m = 4.0;
  // 0.9 m above the table, off-centre, image up turned 30 degrees from +x.
  cam.X_WC = LookAt({0.45, 0.05, 0.9}, {0.45, 0.05, 0.0}, {std::cos(0.52), std::sin(0.52), 0});
  CheckLookingDown(cam, 0.9);
}

TEST_F(DepthTest, ObliqueViewMatchesRayPlaneIntersection) {
  Camera cam;
  cam.width = 320;
  cam.height = 240;
  cam.fov_y_rad = 50.0 * M_PI / 180.0;
  cam.near_m = 0.05;
  cam.far_m = 5.0;
  cam.X_WC = LookAt({-0.1, -0.5, 0.6}, {0.55, 0.1, 0.0}, {0, 0, 1});
  const CameraImages im = Render(cam);
  const Eigen::Matrix3d R = cam.X_WC.linear();
  const Eigen::Vector3d eye = cam.X_WC.translation();
  int checked = 0;
  double worst = 0.0;
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      if (im.mask.at(u, v) != table_id_) continue;
      // Neighbouring pixels of other bodies: skip edges, whose centre may straddle two surfaces.
      bool interior = u > 0 && v > 0 && u + 1 < cam.width && v + 1 < cam.height;
      for (int dv = -1; interior && dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) interior = interior && im.mask.at(u + du, v + dv) == table_id_;
      if (!interior) continue;
      const Eigen::Vector3d ray_C((u - cam.cx()) / cam.fx(), (v - cam.cy()) / cam.fy(), 1.0);
      const Eigen::Vector3d ray_W = R * ray_C;
      const double t = -eye.z() / ray_W.z();  // z_C of the hit, as ray_C.z() = 1
      worst = std::max(worst, std::abs(im.depth.at(u, v) - t));
      ++checked;
    }
  }
  EXPECT_GT(checked, cam.width * cam.height / 4);
  EXPECT_LT(worst, 1e-3) << "worst table depth error " << worst << " m";
}

TEST_F(DepthTest, NothingDrawnReadsZeroAndMaskZero) {
  Camera cam = scene_.GetCamera(kTaskCamera);
  cam.X_WC = LookAt({0, 0, 1}, {0, 0, 2}, {1, 0, 0});  // looking up at an empty sky
  const CameraImages im = Render(cam);
  for (std::size_t i = 0; i < im.depth.data.size(); ++i) {
    ASSERT_EQ(im.depth.data[i], 0.0f);
    ASSERT_EQ(im.mask.data[i], 0u);
  }
}

TEST_F(DepthTest, RgbShowsTheBodiesColours) {
  const Camera& cam = scene_.GetCamera(kTaskCamera);
  const CameraImages im = Render(cam);
  const Eigen::Vector2d uv = cam.Project({0.5, 0.1, 0.05});
  const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
  // The cube is red, the table brownish: red dominates on the cube, green and blue are low.
  EXPECT_GT(im.rgb.at(u, v, 0), 2 * im.rgb.at(u, v, 1));
  EXPECT_GT(im.rgb.at(10, 10, 0), im.rgb.at(10, 10, 2));
  EXPECT_NE(im.rgb.at(u, v, 0), im.rgb.at(10, 10, 0));
}

// What an observation that reads depth alone (push, grasp) or no body ids
// (nav) asks for: the images it reads are the full render's to the bit, and
// the ones it skips keep what the last render wrote there.
TEST_F(DepthTest, ARenderOfFewerImagesWritesTheSameOnesAndLeavesTheOthers) {
  const Camera& cam = scene_.GetCamera(kTaskCamera);
  const CameraImages full = Render(cam);
  Camera sky = cam;
  sky.X_WC = LookAt({0, 0, 1}, {0, 0, 2}, {1, 0, 0});  // nothing drawn: colour is the background, ids 0
  const CameraImages empty = Render(sky);
  // Renders with these outputs over the empty render, then reads all three images.
  const auto render_writing = [&](bool colour, bool ids) {
    RenderOptions o;
    o.write_colour = colour;
    o.write_ids = ids;
    CameraImages im;
    RenderCameraImages(*renderer_, target_, cam, poses_, im, o);
    return im;
  };
  const CameraImages depth_only = render_writing(false, false);
  EXPECT_EQ(depth_only.depth.data, full.depth.data);
  EXPECT_EQ(depth_only.rgb.data, empty.rgb.data);
  EXPECT_EQ(depth_only.mask.data, empty.mask.data);
  const CameraImages no_ids = render_writing(true, false);
  EXPECT_EQ(no_ids.depth.data, full.depth.data);
  EXPECT_EQ(no_ids.rgb.data, full.rgb.data);
  EXPECT_EQ(no_ids.mask.data, empty.mask.data);
  EXPECT_NE(full.mask.data, empty.mask.data);
}

TEST(EglContextTest, EachThreadMakesItsOwnContext) {
  // Two worker threads render the same scene in their own contexts at once.
  const SceneDesc scene = LoadScene("tabletop");
  const auto poses = World(scene).VisualPoses();
  std::vector<DepthImage> depths(2);
  std::vector<std::thread> threads;
  for (int i = 0; i < 2; ++i) {
    threads.emplace_back([&, i] {
      EglContext ctx;
      Renderer r;
      r.SetScene(scene);
      RenderTarget t;
      CameraImages im;
      for (int k = 0; k < 20; ++k) RenderCameraImages(r, t, scene.GetCamera(kTaskCamera), poses, im);
      depths[static_cast<std::size_t>(i)] = im.depth;
    });
  }
  for (auto& t : threads) t.join();
  ASSERT_EQ(depths[0].data.size(), 150u * 150u);
  EXPECT_EQ(depths[0].data, depths[1].data);
}

}  // namespace
}  // namespace pac
