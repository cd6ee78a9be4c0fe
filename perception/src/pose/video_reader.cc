#include "bcm/perception/pose/video_reader.h"

#include <cmath>
#include <filesystem>
#include <utility>

#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "bcm/core/error.h"

namespace bcm::perception {

struct VideoReader::Impl {
  std::string path;
  cv::VideoCapture capture;
  // The first frame, decoded by the constructor to prove the file is a
  // video, handed out by the first Read.
  cv::Mat pending;
  int frames_read = 0;
  double timestamp_s = 0.0;
  double fps = 0.0;
  int declared_frames = 0;
};

VideoReader::VideoReader(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError("VideoReader: '" + path + "' does not exist");
  if (!fs::is_regular_file(path, ec)) {
    throw InputError("VideoReader: '" + path + "' is not a file");
  }
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  try {
    // The library never prints: OpenCV logs failed attempts while it
    // opens; silence them for the open. Only FFmpeg is asked: with CAP_ANY
    // OpenCV also probes cameras (libdc1394 enumerates USB devices and leaks)
    // when a file is not a video.
    const cv::utils::logging::LogLevel level =
        cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    bool opened = false;
    try {
      opened = impl->capture.open(path, cv::CAP_FFMPEG);
    } catch (...) {
      cv::utils::logging::setLogLevel(level);
      throw;
    }
    cv::utils::logging::setLogLevel(level);
    if (!opened) {
      throw InputError("VideoReader: OpenCV cannot open '" + path + "' as a video");
    }
    impl->fps = impl->capture.get(cv::CAP_PROP_FPS);
    if (!(std::isfinite(impl->fps) && impl->fps > 0.0)) impl->fps = 0.0;
    const double n = impl->capture.get(cv::CAP_PROP_FRAME_COUNT);
    impl->declared_frames = std::isfinite(n) && n > 0.0 ? static_cast<int>(std::lround(n)) : 0;
    if (!impl->capture.read(impl->pending) || impl->pending.empty()) {
      throw InputError("VideoReader: '" + path + "' opens but no frame can be decoded from it");
    }
  } catch (const cv::Exception& e) {
    throw InputError("VideoReader: OpenCV failed on '" + path + "': " + e.what());
  }
  impl_ = std::move(impl);
}

VideoReader::~VideoReader() = default;
VideoReader::VideoReader(VideoReader&&) noexcept = default;
VideoReader& VideoReader::operator=(VideoReader&&) noexcept = default;

bool VideoReader::Read(Image* frame) {
  if (frame == nullptr) throw InputError("VideoReader::Read: frame is null");
  cv::Mat bgr;
  if (!impl_->pending.empty()) {
    bgr = impl_->pending;
    impl_->pending = cv::Mat();
  } else {
    try {
      if (!impl_->capture.read(bgr) || bgr.empty()) return false;
    } catch (const cv::Exception& e) {
      throw InputError("VideoReader: OpenCV failed on frame " + std::to_string(impl_->frames_read) +
                       " of '" + impl_->path + "': " + e.what());
    }
  }
  cv::Mat bgr8;
  if (bgr.type() == CV_8UC3) {
    bgr8 = bgr;
  } else if (bgr.type() == CV_8UC1) {
    cv::cvtColor(bgr, bgr8, cv::COLOR_GRAY2BGR);
  } else if (bgr.type() == CV_8UC4) {
    cv::cvtColor(bgr, bgr8, cv::COLOR_BGRA2BGR);
  } else {
    throw InputError("VideoReader: frame " + std::to_string(impl_->frames_read) + " of '" +
                     impl_->path + "' has OpenCV type " + std::to_string(bgr.type()) +
                     "; expected 8-bit grey, BGR or BGRA");
  }
  Image image(bgr8.cols, bgr8.rows);
  for (int y = 0; y < bgr8.rows; ++y) {
    const cv::Vec3b* row = bgr8.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr8.cols; ++x) image.Set(x, y, Rgb{row[x][2], row[x][1], row[x][0]});
  }
  impl_->timestamp_s = impl_->fps > 0.0 ? impl_->frames_read / impl_->fps : 0.0;
  ++impl_->frames_read;
  *frame = std::move(image);
  return true;
}

const std::string& VideoReader::path() const { return impl_->path; }
int VideoReader::frames_read() const { return impl_->frames_read; }
double VideoReader::timestamp_s() const { return impl_->timestamp_s; }
double VideoReader::fps() const { return impl_->fps; }
int VideoReader::declared_frame_count() const { return impl_->declared_frames; }

}  // namespace bcm::perception
