#include "bcm/perception/pose/network.h"

#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"
#include "bcm/perception/pose/keypoint_layout.h"

namespace bcm::perception {
namespace {

namespace fs = std::filesystem;

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void RequireFile(const std::string& path, const char* what) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw InputError(std::string("PoseNetwork: ") + what + " '" + path + "' does not exist");
  }
  if (!fs::is_regular_file(path, ec)) {
    throw InputError(std::string("PoseNetwork: ") + what + " '" + path + "' is not a file");
  }
}

std::string ShapeString(const cv::Mat& m) {
  std::ostringstream out;
  for (int i = 0; i < m.dims; ++i) out << (i ? " x " : "") << m.size[i];
  return out.str();
}

}  // namespace

std::string_view ToString(ModelFormat f) {
  switch (f) {
    case ModelFormat::kTensorflow:
      return "tensorflow";
    case ModelFormat::kCaffe:
      return "caffe";
  }
  BCM_CHECK(false, "ModelFormat value " << static_cast<int>(f));
}

ModelFormat ModelFormatFromString(std::string_view name) {
  if (name == "tensorflow") return ModelFormat::kTensorflow;
  if (name == "caffe") return ModelFormat::kCaffe;
  throw InputError("unknown model format '" + std::string(name) + "' (known: tensorflow, caffe)");
}

bool PoseNetwork::Options::IsValid(std::string* why) const {
  const bool caffe = EndsWith(model_path, ".caffemodel");
  // Input sides in pixels: multiples of 8 in [8, 4096].
  auto side = [](int px) { return px >= 8 && px <= 4096 && px % 8 == 0; };
  OptionCheck check(why);
  check.Rule(caffe || EndsWith(model_path, ".pb"),
             "model_path",
             "'" + model_path + "'",
             "must end in .pb (TensorFlow) or .caffemodel (Caffe)");
  check.Require(!caffe || !prototxt_path.empty(),
                "prototxt_path is empty; a .caffemodel needs its .prototxt");
  check.Rule(caffe || prototxt_path.empty(),
             "prototxt_path",
             "'" + prototxt_path + "'",
             "is set but the model is a TensorFlow .pb");
  check.Rule(side(input_width), "input_width", input_width, "must be a multiple of 8 in [8, 4096]");
  check.Rule(
      side(input_height), "input_height", input_height, "must be a multiple of 8 in [8, 4096]");
  check.Rule(input_scale < 0.0 || (input_scale > 0.0 && input_scale <= 1.0),
             "input_scale",
             input_scale,
             "must be in (0, 1], or negative for the default");
  check.InRange("input_mean", input_mean, 0.0, 255.0, "[0, 255]");
  check.InRange("num_threads", num_threads, 0, 256, "[0, 256] (0 = OpenCV's setting)");
  check.Nested(decoder, "decoder.");
  return check.ok();
}

struct PoseNetwork::Impl {
  Options options;
  ModelFormat format = ModelFormat::kTensorflow;
  cv::dnn::Net net;
  double scale = 1.0;
  double mean = 0.0;
  double stride = 8.0;
  PafDecoder decoder;

  explicit Impl(const Options& o) : options(o), decoder(o.decoder) {}

  // Forward pass of a frame already at the network input size.
  cv::Mat Forward(const cv::Mat& bgr_input) {
    const cv::Mat blob = cv::dnn::blobFromImage(bgr_input,
                                                scale,
                                                cv::Size(),
                                                cv::Scalar(mean, mean, mean),
                                                options.input_rgb,
                                                /*crop=*/false,
                                                CV_32F);
    try {
      net.setInput(blob);
      return net.forward().clone();
    } catch (const cv::Exception& e) {
      std::ostringstream msg;
      msg << "PoseNetwork: forward pass of '" << options.model_path << "' on a " << bgr_input.cols
          << " x " << bgr_input.rows
          << " input failed (a frozen graph may accept only its own input size, e.g. 432 x 368 "
             "for the shared one): "
          << e.what();
      throw InputError(msg.str());
    }
  }

  PoseMaps Maps(const cv::Mat& bgr, InputTransform* transform) {
    if (bgr.empty() || bgr.cols < 1 || bgr.rows < 1) {
      throw InputError("PoseNetwork: the image is empty");
    }
    BCM_CHECK(bgr.type() == CV_8UC3, "image type " << bgr.type());
    const int W = options.input_width;
    const int H = options.input_height;
    InputTransform t;
    cv::Mat input;
    if (options.letterbox) {
      const double s =
          std::min(static_cast<double>(W) / bgr.cols, static_cast<double>(H) / bgr.rows);
      const int w = std::clamp(static_cast<int>(std::lround(bgr.cols * s)), 1, W);
      const int h = std::clamp(static_cast<int>(std::lround(bgr.rows * s)), 1, H);
      cv::Mat resized;
      cv::resize(bgr, resized, cv::Size(w, h), 0, 0, s < 1.0 ? cv::INTER_AREA : cv::INTER_CUBIC);
      input = cv::Mat(H, W, CV_8UC3, cv::Scalar(0, 0, 0));
      const int x0 = (W - w) / 2;
      const int y0 = (H - h) / 2;
      resized.copyTo(input(cv::Rect(x0, y0, w, h)));
      t.scale_x = static_cast<double>(w) / bgr.cols;
      t.scale_y = static_cast<double>(h) / bgr.rows;
      t.pad_x = x0;
      t.pad_y = y0;
    } else {
      cv::resize(bgr, input, cv::Size(W, H), 0, 0, cv::INTER_AREA);
      t.scale_x = static_cast<double>(W) / bgr.cols;
      t.scale_y = static_cast<double>(H) / bgr.rows;
    }
    const cv::Mat out = Forward(input);
    if (transform) *transform = t;
    return PoseMapsFromChannels(out.ptr<float>(), out.size[1], out.size[2], out.size[3], stride);
  }

  PafDecoder::Result Estimate(const cv::Mat& bgr) {
    InputTransform t;
    const PoseMaps maps = Maps(bgr, &t);
    PafDecoder::Result r = decoder.Decode(maps);
    for (Skeleton2D& s : r.people) {
      for (Keypoint2D& k : s.keypoints) {
        if (k.IsPresent()) k.p = t.ToImage(k.p);
      }
    }
    return r;
  }
};

PoseNetwork::PoseNetwork(const Options& options) {
  ThrowIfInvalid<std::invalid_argument>(options, "PoseNetwork::Options: ");
  auto impl = std::make_unique<Impl>(options);
  if (options.num_threads > 0) cv::setNumThreads(options.num_threads);
  impl->format =
      EndsWith(options.model_path, ".caffemodel") ? ModelFormat::kCaffe : ModelFormat::kTensorflow;
  RequireFile(options.model_path, "model file");
  if (impl->format == ModelFormat::kCaffe) RequireFile(options.prototxt_path, "prototxt file");
  try {
    impl->net = impl->format == ModelFormat::kCaffe
                    ? cv::dnn::readNetFromCaffe(options.prototxt_path, options.model_path)
                    : cv::dnn::readNetFromTensorflow(options.model_path);
  } catch (const cv::Exception& e) {
    throw InputError("PoseNetwork: OpenCV cannot load '" + options.model_path + "' as a " +
                     std::string(ToString(impl->format)) + " model: " + e.what());
  }
  if (impl->net.empty()) {
    throw InputError("PoseNetwork: '" + options.model_path + "' loaded as an empty network");
  }
  impl->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  impl->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  const bool caffe = impl->format == ModelFormat::kCaffe;
  impl->scale =
      options.input_scale > 0.0 ? options.input_scale : (caffe ? 1.0 / 256.0 : 1.0 / 127.5);
  impl->mean = options.input_scale > 0.0 ? options.input_mean : (caffe ? 128.0 : 127.5);

  // A test forward pass checks the output layout once, here.
  const cv::Mat probe(options.input_height, options.input_width, CV_8UC3, cv::Scalar(0, 0, 0));
  const cv::Mat out = impl->Forward(probe);
  const int expected_channels = kNumCocoHeatmaps + kNumCocoPafChannels;
  const bool shape_ok = out.dims == 4 && out.size[0] == 1 && out.size[1] == expected_channels &&
                        out.size[2] > 0 && out.size[3] > 0 &&
                        options.input_width * out.size[2] == options.input_height * out.size[3] &&
                        options.input_width % out.size[3] == 0;
  if (!shape_ok) {
    std::ostringstream msg;
    msg << "PoseNetwork: '" << options.model_path << "' outputs " << ShapeString(out) << " for a "
        << options.input_width << " x " << options.input_height << " input; expected 1 x "
        << expected_channels
        << " x H/s x W/s (19 COCO-18 heatmaps + 38 PAF channels, one integer stride s)";
    throw InputError(msg.str());
  }
  impl->stride = static_cast<double>(options.input_width) / out.size[3];
  impl_ = std::move(impl);
}

PoseNetwork::~PoseNetwork() = default;
PoseNetwork::PoseNetwork(PoseNetwork&&) noexcept = default;
PoseNetwork& PoseNetwork::operator=(PoseNetwork&&) noexcept = default;

ModelFormat PoseNetwork::format() const { return impl_->format; }
double PoseNetwork::stride_px() const { return impl_->stride; }

namespace {

cv::Mat ToBgr(const Image& image) {
  if (image.empty()) throw InputError("PoseNetwork: the image is empty");
  const cv::Mat rgb(
      image.height(), image.width(), CV_8UC3, const_cast<std::uint8_t*>(image.data().data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

cv::Mat ReadBgr(const std::string& path) {
  RequireFile(path, "image");
  cv::Mat bgr;
  try {
    bgr = cv::imread(path, cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    throw InputError("PoseNetwork: cannot read the image '" + path + "': " + e.what());
  }
  if (bgr.empty()) {
    throw InputError("PoseNetwork: '" + path + "' is not an image OpenCV can read");
  }
  return bgr;
}

}  // namespace

PoseMaps PoseNetwork::ComputeMaps(const Image& image, InputTransform* transform) {
  return impl_->Maps(ToBgr(image), transform);
}

PafDecoder::Result PoseNetwork::Estimate(const Image& image) {
  return impl_->Estimate(ToBgr(image));
}

PafDecoder::Result PoseNetwork::EstimateFile(const std::string& path) {
  return impl_->Estimate(ReadBgr(path));
}

Image PoseNetwork::ReadImage(const std::string& path) {
  const cv::Mat bgr = ReadBgr(path);
  Image image(bgr.cols, bgr.rows);
  for (int y = 0; y < bgr.rows; ++y) {
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; ++x) image.Set(x, y, Rgb{row[x][2], row[x][1], row[x][0]});
  }
  return image;
}

}  // namespace bcm::perception
