#pragma once
// Writing and reading camera images and their calibration: what `pacstudio
// render` writes and what the datasets' image fields are stored as.
#include <filesystem>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "core/render/image.h"
#include "core/render/renderer.h"
#include "core/scene/camera.h"
#include "core/scene/scene.h"

namespace pac {

// Each writer throws std::runtime_error naming the file when it cannot write.
void WritePng(const std::filesystem::path& path, const RgbImage& image);
void WritePng(const std::filesystem::path& path, const RgbaImage& image);
void WriteDepthTiff(const std::filesystem::path& path, const DepthImage& depth);       // float32 metres
void WriteDepthMillimetresPng(const std::filesystem::path& path, const DepthImage& depth);  // uint16 mm, 0 = none
void WriteMaskPng(const std::filesystem::path& path, const MaskImage& mask);           // uint16 body ids

// Readers throw std::runtime_error naming the file when it is missing or of another kind.
RgbImage ReadRgbPng(const std::filesystem::path& path);
DepthImage ReadDepthTiff(const std::filesystem::path& path);
MaskImage ReadMaskPng(const std::filesystem::path& path);

// camera.json: width, height, fx, fy, cx, cy, near, far, X_WC (4 x 4 row-major,
// OpenCV camera frame), plus the body names behind the mask's ids.
nlohmann::json CameraToCalibrationJson(const Camera& camera, const SceneDesc* scene = nullptr);
Camera CameraFromCalibrationJson(const nlohmann::json& j);

// Makes `dir` (and its parents) if missing and checks that a file can be
// created in it; throws std::runtime_error naming the folder otherwise.
void EnsureWritableDir(const std::filesystem::path& dir);

// Writes rgb.png, depth.tiff, depth_mm.png, mask.png and camera.json into `dir`.
void WriteCameraImages(const std::filesystem::path& dir, const CameraImages& images, const Camera& camera,
                       const SceneDesc& scene);

}  // namespace pac
