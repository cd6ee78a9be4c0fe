// Reads the frames of a video file (anything OpenCV's videoio opens: AVI
// with Motion JPEG always, MP4/MKV/... when OpenCV has FFmpeg or GStreamer)
// as RGB bcm::Images with their timestamps, so that callers of the pose
// network (e.g. `bcm pose --video`) never see OpenCV.
//
// Pipeline: video file -> VideoReader -> Image per frame -> PoseNetwork ->
// people per frame.
//
//   bcm::perception::VideoReader video("walk.avi");
//   bcm::Image frame;
//   while (video.Read(&frame)) {
//     auto result = network.Estimate(frame);  // video.timestamp_s(), video.frames_read()
//   }
#ifndef BCM_PERCEPTION_POSE_VIDEO_READER_H_
#define BCM_PERCEPTION_POSE_VIDEO_READER_H_

#include <memory>
#include <string>

#include "bcm/core/image.h"

namespace bcm::perception {

class VideoReader {
 public:
  // Opens `path`. Throws InputError naming the path if it does not exist,
  // is not a regular file, or OpenCV cannot open it as a video (or cannot
  // decode its first frame: a file that opens but yields nothing is not a
  // video either).
  explicit VideoReader(const std::string& path);
  ~VideoReader();
  VideoReader(VideoReader&&) noexcept;
  VideoReader& operator=(VideoReader&&) noexcept;

  // The next frame into `*frame` (RGB); false at the end of the video, with
  // `*frame` unchanged. Throws InputError for a null `frame`.
  bool Read(Image* frame);

  const std::string& path() const;
  // Frames returned so far by Read.
  int frames_read() const;
  // Timestamp of the last frame returned, seconds from the start: its index
  // (from 0) / fps(), as for a constant frame rate; 0 when the container
  // declares no rate, and before the first Read.
  double timestamp_s() const;
  // Frame rate the container declares, Hz; 0 if it declares none.
  double fps() const;
  // Number of frames the container declares; 0 if unknown. An estimate for
  // some formats: Read's false is the authoritative end.
  int declared_frame_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bcm::perception

#endif  // BCM_PERCEPTION_POSE_VIDEO_READER_H_
