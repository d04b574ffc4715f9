#pragma once
// Videos of rendered frames: MP4 (H.264 where OpenCV's FFmpeg has an encoder
// for it, else MPEG-4 part 2), or any container OpenCV writes by extension.
#include <filesystem>
#include <memory>
#include <string>

#include "core/render/image.h"

namespace pac {

class VideoWriter {
 public:
  // Opens `file` for frames of width x height at `fps`. Throws ResourceError
  // naming the file if its folder cannot be written or no encoder opens it.
  VideoWriter(const std::filesystem::path& file, int width, int height, double fps);
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // Appends a frame (its size must be the video's), with `caption` drawn in
  // its top-left corner.
  void Write(const RgbImage& frame, const std::string& caption = "");
  int frames() const { return frames_; }
  const std::string& codec() const { return codec_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::filesystem::path file_;
  int width_, height_, frames_ = 0;
  std::string codec_;
};

}  // namespace pac
