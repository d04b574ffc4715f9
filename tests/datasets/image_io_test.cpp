#include "datasets/image_io.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/support/test_paths.h"

namespace pac {
namespace {

DepthImage Ramp(int w, int h) {
  DepthImage d;
  d.Resize(w, h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) d.at(u, v) = (u == 0 && v == 0) ? 0.0f : 0.1f + 0.0012345f * static_cast<float>(u + 7 * v);
  return d;
}

TEST(ImageIoTest, DepthTiffKeepsFloat32Exactly) {
  const auto dir = test::OutputDir("image_io");
  const DepthImage d = Ramp(33, 17);
  WriteDepthTiff(dir / "d.tiff", d);
  const DepthImage back = ReadDepthTiff(dir / "d.tiff");
  ASSERT_EQ(back.width, 33);
  ASSERT_EQ(back.height, 17);
  EXPECT_EQ(back.data, d.data);  // bit for bit: no lossy float compression
}

TEST(ImageIoTest, MillimetrePngRoundsAndMaskKeepsIds) {
  const auto dir = test::OutputDir("image_io_mm");
  DepthImage d;
  d.Resize(3, 1);
  d.data = {0.0f, 0.6504f, 0.7006f};
  WriteDepthMillimetresPng(dir / "mm.png", d);
  const MaskImage mm = ReadMaskPng(dir / "mm.png");  // both are uint16 PNGs
  EXPECT_EQ(mm.data, (std::vector<std::uint32_t>{0, 650, 701}));
  MaskImage m;
  m.Resize(2, 2);
  m.data = {0, 1, 7, 65535};
  WriteMaskPng(dir / "mask.png", m);
  EXPECT_EQ(ReadMaskPng(dir / "mask.png").data, m.data);
}

TEST(ImageIoTest, RgbRowZeroIsTheTop) {
  const auto dir = test::OutputDir("image_io_rgb");
  RgbImage im;
  im.Resize(2, 2);
  im.data = {255, 0, 0, 0, 255, 0, 0, 0, 255, 10, 20, 30};
  WritePng(dir / "rgb.png", im);
  EXPECT_EQ(ReadRgbPng(dir / "rgb.png").data, im.data);
}

TEST(ImageIoTest, CalibrationJsonRoundTrips) {
  Camera c;
  c.width = 640;
  c.height = 480;
  c.fov_y_rad = 1.0;
  c.X_WC = LookAt({1, 2, 3}, {0, 0, 0}, {0, 0, 1});
  const nlohmann::json j = CameraToCalibrationJson(c);
  EXPECT_DOUBLE_EQ(j["fx"].get<double>(), c.fx());
  EXPECT_DOUBLE_EQ(j["cy"].get<double>(), 239.5);
  EXPECT_DOUBLE_EQ(j["X_WC"][0][3].get<double>(), 1.0);  // row-major: translation in the last column
  const Camera back = CameraFromCalibrationJson(j);
  EXPECT_NEAR(back.fov_y_rad, 1.0, 1e-12);
  EXPECT_TRUE(back.X_WC.isApprox(c.X_WC, 1e-12));
}

TEST(ImageIoTest, ErrorsNameTheFile) {
  const auto dir = test::OutputDir("image_io_err");
  const auto file = dir / "plain_file";
  std::ofstream(file) << "x";
  try {
    EnsureWritableDir(file / "sub");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find((file / "sub").string()), std::string::npos) << e.what();
  }
  try {
    ReadDepthTiff(dir / "missing.tiff");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.tiff"), std::string::npos);
  }
  // A PNG is not a depth TIFF.
  RgbImage im;
  im.Resize(1, 1);
  WritePng(dir / "x.png", im);
  EXPECT_THROW(ReadDepthTiff(dir / "x.png"), std::runtime_error);
}

}  // namespace
}  // namespace pac
