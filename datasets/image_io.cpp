#include "datasets/image_io.h"
#include "core/util/error.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace pac {
namespace {

void Write(const std::filesystem::path& path, const cv::Mat& mat) {
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), mat);
  } catch (const cv::Exception& e) {
    throw ResourceError("cannot write " + path.string() + ": " + e.what());
  }
  if (!ok) throw ResourceError("cannot write " + path.string());
}

cv::Mat Read(const std::filesystem::path& path, int expected_type, const char* what) {
  if (!std::filesystem::exists(path)) throw InputError(path.string() + " does not exist");
  cv::Mat m = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (m.empty()) throw InputError(path.string() + " is not a readable image");
  if (m.type() != expected_type) {
    throw InputError(path.string() + " is not " + what + " (OpenCV type " + std::to_string(m.type()) + ")");
  }
  return m;
}

}  // namespace

void WritePng(const std::filesystem::path& path, const RgbImage& image) {
  cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.data.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  Write(path, bgr);
}

void WritePng(const std::filesystem::path& path, const RgbaImage& image) {
  cv::Mat rgba(image.height, image.width, CV_8UC4, const_cast<std::uint8_t*>(image.data.data()));
  cv::Mat bgra;
  cv::cvtColor(rgba, bgra, cv::COLOR_RGBA2BGRA);
  Write(path, bgra);
}

void WriteDepthTiff(const std::filesystem::path& path, const DepthImage& depth) {
  cv::Mat m(depth.height, depth.width, CV_32FC1, const_cast<float*>(depth.data.data()));
  Write(path, m);
}

void WriteDepthMillimetresPng(const std::filesystem::path& path, const DepthImage& depth) {
  cv::Mat m(depth.height, depth.width, CV_16UC1);
  for (int v = 0; v < depth.height; ++v) {
    for (int u = 0; u < depth.width; ++u) {
      const double mm = std::round(1000.0 * depth.at(u, v));
      m.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(std::clamp(mm, 0.0, 65535.0));
    }
  }
  Write(path, m);
}

void WriteMaskPng(const std::filesystem::path& path, const MaskImage& mask) {
  cv::Mat m(mask.height, mask.width, CV_16UC1);
  for (int v = 0; v < mask.height; ++v) {
    for (int u = 0; u < mask.width; ++u) {
      const std::uint32_t id = mask.at(u, v);
      if (id > 65535) throw ResourceError("cannot write " + path.string() + ": body id over 65535");
      m.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(id);
    }
  }
  Write(path, m);
}

RgbImage ReadRgbPng(const std::filesystem::path& path) {
  const cv::Mat bgr = Read(path, CV_8UC3, "an 8-bit RGB image");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  RgbImage out;
  out.Resize(rgb.cols, rgb.rows);
  std::memcpy(out.data.data(), rgb.data, out.data.size());
  return out;
}

namespace {
// A one-channel image from a matrix of element type M, converted to T.
template <typename T, typename M>
Image<T, 1> FromMat(const cv::Mat& m) {
  Image<T, 1> out;
  out.Resize(m.cols, m.rows);
  for (int v = 0; v < m.rows; ++v) {
    for (int u = 0; u < m.cols; ++u) out.at(u, v) = static_cast<T>(m.at<M>(v, u));
  }
  return out;
}
}  // namespace

DepthImage ReadDepthTiff(const std::filesystem::path& path) {
  return FromMat<float, float>(Read(path, CV_32FC1, "a float32 depth image"));
}

MaskImage ReadMaskPng(const std::filesystem::path& path) {
  return FromMat<std::uint32_t, std::uint16_t>(Read(path, CV_16UC1, "a 16-bit mask image"));
}

nlohmann::json CameraToCalibrationJson(const Camera& c, const SceneDesc* scene) {
  nlohmann::json j{{"width", c.width}, {"height", c.height}, {"fx", c.fx()}, {"fy", c.fy()},
                   {"cx", c.cx()}, {"cy", c.cy()}, {"near", c.near_m}, {"far", c.far_m},
                   {"depth_unit", "metres along the optical axis (z_C); 0 = no surface"},
                   {"frame", "OpenCV: x right, y down, z forward; X_WC maps camera to world"}};
  nlohmann::json rows = nlohmann::json::array();
  const Eigen::Matrix4d X = c.X_WC.matrix();
  for (int r = 0; r < 4; ++r) rows.push_back({X(r, 0), X(r, 1), X(r, 2), X(r, 3)});
  j["X_WC"] = rows;
  if (scene != nullptr) {
    nlohmann::json ids = nlohmann::json::object();
    ids["0"] = "(none)";
    const auto bodies = SceneVisualBodies(*scene);
    for (std::size_t i = 0; i < bodies.size(); ++i) ids[std::to_string(i + 1)] = bodies[i].name;
    j["mask_ids"] = ids;
  }
  return j;
}

Camera CameraFromCalibrationJson(const nlohmann::json& j) {
  Camera c;
  c.width = j.at("width").get<int>();
  c.height = j.at("height").get<int>();
  const double fy = j.at("fy").get<double>();
  c.fov_y_rad = 2.0 * std::atan(0.5 * c.height / fy);
  c.near_m = j.at("near").get<double>();
  c.far_m = j.at("far").get<double>();
  const auto& rows = j.at("X_WC");
  Eigen::Matrix4d X;
  for (int r = 0; r < 4; ++r) {
    for (int k = 0; k < 4; ++k) X(r, k) = rows.at(static_cast<std::size_t>(r)).at(static_cast<std::size_t>(k)).get<double>();
  }
  c.X_WC.matrix() = X;
  return c;
}

void EnsureWritableDir(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    throw ResourceError("cannot create output folder " + dir.string() + (ec ? ": " + ec.message() : ""));
  }
  const auto probe = dir / ".pacstudio-write-test";
  {
    std::ofstream f(probe);
    if (!f) throw ResourceError("output folder " + dir.string() + " is not writable");
  }
  std::filesystem::remove(probe, ec);
}

void WriteCameraImages(const std::filesystem::path& dir, const CameraImages& images, const Camera& camera,
                       const SceneDesc& scene) {
  EnsureWritableDir(dir);
  WritePng(dir / "rgb.png", images.rgb);
  WriteDepthTiff(dir / "depth.tiff", images.depth);
  WriteDepthMillimetresPng(dir / "depth_mm.png", images.depth);
  WriteMaskPng(dir / "mask.png", images.mask);
  const auto json_path = dir / "camera.json";
  std::ofstream f(json_path);
  f << CameraToCalibrationJson(camera, &scene).dump(2) << "\n";
  if (!f) throw ResourceError("cannot write " + json_path.string());
}

}  // namespace pac
