// VideoReader on a Motion-JPEG AVI written here with OpenCV (the codec
// OpenCV always has): frame count, size, colors, timestamps, the end, and
// files that are no video.
#include "bcm/perception/pose/video_reader.h"

#include <cstdlib>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "bcm/core/error.h"

#include "testing/test_data.h"

namespace bcm::perception {
namespace {

// Frame i: a solid color, BGR (40 i, 200 - 30 i, 90) (MJPEG keeps solid
// colors within a few levels).
Rgb FrameColor(int i) {
  return Rgb{90, static_cast<std::uint8_t>(200 - 30 * i), static_cast<std::uint8_t>(40 * i)};
}

std::string WriteTestVideo(int frames, double fps) {
  const std::string path = testing::TempDir() + "/colors.avi";
  cv::VideoWriter writer(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, cv::Size(64, 48));
  EXPECT_TRUE(writer.isOpened());
  for (int i = 0; i < frames; ++i) {
    const Rgb c = FrameColor(i);
    writer.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(c.b, c.g, c.r)));
  }
  writer.release();
  return path;
}

std::string ErrorOf(const std::string& path) {
  try {
    VideoReader video(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no throw";
}

TEST(VideoReader, ReadsEveryFrameInOrderWithTimestamps) {
  const std::string path = WriteTestVideo(5, 10.0);
  VideoReader video(path);
  EXPECT_EQ(video.path(), path);
  EXPECT_DOUBLE_EQ(video.fps(), 10.0);
  EXPECT_EQ(video.declared_frame_count(), 5);
  EXPECT_EQ(video.frames_read(), 0);
  Image frame;
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(video.Read(&frame)) << "frame " << i;
    EXPECT_EQ(video.frames_read(), i + 1);
    EXPECT_NEAR(video.timestamp_s(), 0.1 * i, 1e-9);
    ASSERT_EQ(frame.width(), 64);
    ASSERT_EQ(frame.height(), 48);
    const Rgb got = frame.At(32, 24);
    const Rgb want = FrameColor(i);
    EXPECT_NEAR(got.r, want.r, 6) << "frame " << i;  // RGB, not BGR
    EXPECT_NEAR(got.g, want.g, 6) << "frame " << i;
    EXPECT_NEAR(got.b, want.b, 6) << "frame " << i;
  }
  const Image last = frame;
  EXPECT_FALSE(video.Read(&frame));
  EXPECT_EQ(frame, last);  // unchanged at the end
  EXPECT_EQ(video.frames_read(), 5);
  EXPECT_THROW(video.Read(nullptr), InputError);
}

TEST(VideoReader, FilesThatAreNoVideoAreInputErrorsNamingThePath) {
  const std::string dir = testing::TempDir();
  EXPECT_NE(ErrorOf(dir + "/missing.avi").find("missing.avi' does not exist"), std::string::npos);
  EXPECT_NE(ErrorOf(dir).find("is not a file"), std::string::npos);
  const std::string text = testing::WriteTempFile("notes.avi", "not a video\n");
  const std::string e = ErrorOf(text);
  EXPECT_NE(e.find("notes.avi"), std::string::npos) << e;
  EXPECT_EQ(e.find("no throw"), std::string::npos);
}

}  // namespace
}  // namespace bcm::perception
