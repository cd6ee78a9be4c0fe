// The 2D pose CNN (paper Sec. 2.1): an OpenPose-style two-branch network run
// through OpenCV DNN, from a camera image to confidence maps and PAFs
// (PoseMaps) and, through PafDecoder, to people in the image's pixels.
//
// Models:
//  - TensorFlow frozen graph (.pb), e.g. the shared
//    models/pose/mobilenet_v2_small_graph_opt_opencv_368x432.pb
//    (tf-pose-estimation's MobileNetV2-small; input 432 x 368 fixed).
//  - OpenPose Caffe COCO model (pose_deploy_linevec.prototxt +
//    pose_iter_440000.caffemodel) when a user supplies one: same path, its
//    own input scaling (OpenPose's x / 256 - 0.5, BGR). Not tested here: the
//    files are not in shared/.
// Either must output 1 x 57 x H/s x W/s (19 heatmaps in COCO-18 order + 38
// PAF channels in CocoLimbs() order) for an input of W x H; anything else is
// an InputError naming the model and the shape.
//
// Frames are resized (letterboxed by default: aspect ratio kept, the rest
// padded with black, centred) to the network input and the keypoints mapped
// back to the original image.
//
// Input scaling of the shared graph, checked on images/*.jpg (keypoints
// printed and drawn): BGR channel order (cv::imread's), values mapped to
// [-1, 1] as (x - 127.5) / 127.5. OpenCV imports the graph's first batch norm
// as a per-image mean-variance normalisation, so any pure scale (0-255 or
// 0-1) gives identical maps; the offset matters only through the zero
// padding of the first convolution: centred input found 40 keypoints on
// p1-p3 (p3: 14/13/13 per person) against 37 (13/13/11) for 0-255, and 4
// people on handsup1 against 3. RGB order loses people (p3: 2 of 3).
//
//   bcm::perception::PoseNetwork::Options options;
//   options.model_path = ".../mobilenet_v2_small_graph_opt_opencv_368x432.pb";
//   bcm::perception::PoseNetwork network(options);
//   bcm::perception::PafDecoder::Result r = network.EstimateFile("p3.jpg");
//   r.people.size();  // 3
#ifndef BCM_PERCEPTION_POSE_NETWORK_H_
#define BCM_PERCEPTION_POSE_NETWORK_H_

#include <memory>
#include <string>
#include <string_view>

#include "bcm/core/image.h"
#include "bcm/perception/pose/paf_decoder.h"
#include "bcm/perception/pose/pose_maps.h"

namespace bcm::perception {

enum class ModelFormat : int { kTensorflow = 0, kCaffe = 1 };
// "tensorflow", "caffe"; FromString throws InputError for other names.
std::string_view ToString(ModelFormat f);
ModelFormat ModelFormatFromString(std::string_view name);

// How a frame is placed in the network input, and back.
struct InputTransform {
  double scale_x = 1.0;  // network pixels per image pixel
  double scale_y = 1.0;
  double pad_x = 0.0;  // network pixels left of the image
  double pad_y = 0.0;
  // Network input pixel -> original image pixel (pixel centres at integers).
  Eigen::Vector2d ToImage(const Eigen::Vector2d& p_net) const {
    return Eigen::Vector2d((p_net.x() - pad_x + 0.5) / scale_x - 0.5,
                           (p_net.y() - pad_y + 0.5) / scale_y - 0.5);
  }
};

class PoseNetwork {
 public:
  struct Options {
    // The model: a .pb file (TensorFlow) or a .caffemodel (Caffe). Required.
    std::string model_path;
    // Caffe only: the .prototxt; must be empty for TensorFlow.
    std::string prototxt_path;
    // Network input size, pixels; multiples of 8 in [8, 4096]. The shared
    // graph accepts only 432 x 368.
    int input_width = 432;
    int input_height = 368;
    // Keep the aspect ratio and pad (true), or stretch to the input (false).
    bool letterbox = true;
    // Input value = (pixel - input_mean) * input_scale, per channel, in BGR
    // order unless input_rgb. Negative input_scale = the format's default:
    // TensorFlow graph 1/127.5 with mean 127.5 (BGR in [-1, 1], see above);
    // Caffe 1/256 with mean 128 (OpenPose's x / 256 - 0.5). input_scale in
    // (0, 1] otherwise.
    double input_scale = -1.0;
    double input_mean = 0.0;
    bool input_rgb = false;
    // OpenCV worker threads (cv::setNumThreads) set by the constructor, for
    // the forward pass and the resizing; 0 = leave OpenCV's setting alone.
    // The setting is process-wide in OpenCV: the last network built wins.
    // Range [0, 256].
    int num_threads = 0;
    PafDecoder::Options decoder;

    bool IsValid(std::string* why) const;
  };

  // Loads the model. Throws std::invalid_argument for invalid options,
  // InputError if a model file is missing or OpenCV cannot load it, and
  // InputError if a test forward pass does not give 1 x 57 x h x w maps with
  // the same stride in both directions.
  explicit PoseNetwork(const Options& options);
  ~PoseNetwork();
  PoseNetwork(PoseNetwork&&) noexcept;
  PoseNetwork& operator=(PoseNetwork&&) noexcept;

  ModelFormat format() const;
  // Image pixels of the network input per map cell (8 for the shared graph).
  double stride_px() const;

  // The maps of one frame (RGB image), in network-input coordinates, and the
  // transform back to the image. Throws InputError for an empty image.
  PoseMaps ComputeMaps(const Image& image, InputTransform* transform);
  // ComputeMaps + PafDecoder, keypoints in the image's pixels.
  [[nodiscard]] PafDecoder::Result Estimate(const Image& image);
  // Reads an image file (JPEG, PNG, ... as OpenCV reads them). Throws
  // InputError naming the path if it is missing or not a readable image.
  [[nodiscard]] PafDecoder::Result EstimateFile(const std::string& path);
  // Reads an image file into an RGB Image (for drawing, or for Estimate).
  static Image ReadImage(const std::string& path);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bcm::perception

#endif  // BCM_PERCEPTION_POSE_NETWORK_H_
