#include "datasets/video_io.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/util/error.h"
#include "datasets/image_io.h"

namespace pac {

struct VideoWriter::Impl {
  cv::VideoWriter writer;
  cv::Mat bgr;
};

VideoWriter::VideoWriter(const std::filesystem::path& file, int width, int height, double fps)
    : impl_(std::make_unique<Impl>()), file_(file), width_(width), height_(height) {
  if (width <= 0 || height <= 0 || !(fps > 0)) throw UsageError("video " + file.string() + ": bad frame size or rate");
  const auto parent = std::filesystem::absolute(file).parent_path();
  EnsureWritableDir(parent.string());
  // H.264 plays everywhere; MPEG-4 part 2 is the encoder every FFmpeg build has.
  for (const char* codec : {"avc1", "mp4v"}) {
    const int fourcc = cv::VideoWriter::fourcc(codec[0], codec[1], codec[2], codec[3]);
    if (impl_->writer.open(file.string(), cv::CAP_FFMPEG, fourcc, fps, cv::Size(width, height))) {
      codec_ = codec;
      return;
    }
  }
  throw ResourceError("cannot write video " + file.string() +
                   ": OpenCV's FFmpeg backend opened no encoder for it (try a .mp4 or .avi name)");
}

VideoWriter::~VideoWriter() { impl_->writer.release(); }

void VideoWriter::Write(const RgbImage& frame, const std::string& caption) {
  if (frame.width != width_ || frame.height != height_) {
    throw std::invalid_argument("video " + file_.string() + ": frame size differs from the video's");
  }
  const cv::Mat rgb(frame.height, frame.width, CV_8UC3, const_cast<std::uint8_t*>(frame.data.data()));
  cv::cvtColor(rgb, impl_->bgr, cv::COLOR_RGB2BGR);
  if (!caption.empty()) {
    // Dark outline under light text: readable on the table and on the sky.
    const cv::Point at(10, 24);
    cv::putText(impl_->bgr, caption, at, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(30, 30, 30), 4, cv::LINE_AA);
    cv::putText(impl_->bgr, caption, at, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(245, 245, 245), 1, cv::LINE_AA);
  }
  impl_->writer.write(impl_->bgr);
  ++frames_;
}

}  // namespace pac
