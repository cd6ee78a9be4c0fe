// Camera images to camera frames: the pose CNN (perception/pose/network.h,
// OpenCV DNN, paper Sec. 2.1) and the PAF decoder run on one image, the
// people decoded in the image's pixels as an estimation::CameraRecord,
// the input SLAMMOT takes (Pipeline::AddImage runs it; it also serves a
// caller that logs camera frames itself).
//
//   odometry, scans          -> Pipeline::AddOdometry / AddScan
//   (t, RGB image) -> ImageSkeletons: rate limit -> network -> decoder
//                  -> CameraRecord{t, people} -> Pipeline (as AddCamera)
//
// The rate. The network costs far more than the rest of a frame's work
// (docs/pipeline.md "Camera images"), so a frame closer in time than
// 1 / max_rate_hz to the last frame processed is skipped: not run, counted
// (Summary::skipped_by_rate), nothing returned. The comparison allows
// 1 microsecond, so a camera at exactly max_rate_hz loses no frame to
// rounding of its time stamps; a camera whose stamps jitter around its
// rate wants max_rate_hz a little above it (or +infinity: every frame).
//
//   bcm::pipeline::ImageSkeletons::Options o;
//   o.network.model_path = ".../mobilenet_v2_small_graph_opt_opencv_368x432.pb";
//   o.max_rate_hz = 5.0;
//   bcm::pipeline::ImageSkeletons skeletons(o);
//   if (std::optional<bcm::estimation::CameraRecord> f = skeletons.Process(t, image))
//     f->people.size();  // p3.jpg: 3
//
// Bad input (InputError, the state unchanged): an empty image, a time that
// is not finite or earlier than the last frame processed.
#ifndef BCM_PIPELINE_IMAGE_SKELETONS_H_
#define BCM_PIPELINE_IMAGE_SKELETONS_H_

#include <cstddef>
#include <optional>
#include <string>

#include "bcm/core/image.h"
#include "bcm/estimation/log/log.h"
#include "bcm/perception/pose/network.h"

namespace bcm::pipeline {

class ImageSkeletons {
 public:
  struct Options {
    // The model, its format (a .caffemodel with its prototxt_path is Caffe,
    // anything else a TensorFlow graph), input size and scaling, OpenCV
    // threads and the PAF decoder's options (network.decoder). model_path
    // is required.
    perception::PoseNetwork::Options network;
    // Frames per second of sensor time the network runs at, at most (see
    // the header comment). > 0; +infinity runs every frame.
    double max_rate_hz = 5.0;
    bool IsValid(std::string* why) const;
  };

  struct Summary {
    std::size_t processed = 0;        // frames run through the network
    std::size_t skipped_by_rate = 0;  // frames within 1 / max_rate_hz of the last processed
    std::size_t people = 0;           // people decoded over the processed frames
  };

  // Loads the model. Throws std::invalid_argument for invalid options and
  // the network's InputError for a missing or unreadable model.
  explicit ImageSkeletons(const Options& options);

  // Whether a frame at t_s would be processed now (the rate limit only).
  bool Due(double t_s) const;
  // The people in `image` (RGB, any size) as the camera frame at t_s, or
  // nullopt when the rate limit skips it (counted).
  [[nodiscard]] std::optional<estimation::CameraRecord> Process(double t_s, const Image& image);

  const Options& options() const { return options_; }
  const Summary& summary() const { return summary_; }
  // The time of the last frame processed, if any.
  std::optional<double> last_processed_s() const { return last_processed_s_; }

 private:
  Options options_;
  perception::PoseNetwork network_;
  std::optional<double> last_processed_s_;
  Summary summary_;
};

}  // namespace bcm::pipeline

#endif  // BCM_PIPELINE_IMAGE_SKELETONS_H_
