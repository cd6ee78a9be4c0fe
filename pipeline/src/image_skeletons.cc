#include "bcm/pipeline/image_skeletons.h"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "bcm/core/error.h"
#include "bcm/core/format.h"
#include "bcm/core/option_check.h"

namespace bcm::pipeline {
namespace {

// Time stamps this close to the rate's period count as a full period.
constexpr double kRateToleranceS = 1e-6;

const ImageSkeletons::Options& Checked(const ImageSkeletons::Options& o) {
  ThrowIfInvalid<std::invalid_argument>(o, "ImageSkeletons::Options: ");
  return o;
}

}  // namespace

bool ImageSkeletons::Options::IsValid(std::string* why) const {
  OptionCheck check(why);
  check.Nested(network, "network.");
  check.Rule(max_rate_hz > 0.0, "max_rate_hz", max_rate_hz, "must be > 0 (+infinity: every frame)");
  return check.ok();
}

ImageSkeletons::ImageSkeletons(const Options& options)
    : options_(Checked(options)), network_(options.network) {}

bool ImageSkeletons::Due(double t_s) const {
  if (!last_processed_s_) return true;
  return t_s - *last_processed_s_ >= 1.0 / options_.max_rate_hz - kRateToleranceS;
}

std::optional<estimation::CameraRecord> ImageSkeletons::Process(double t_s, const Image& image) {
  const std::string what = "ImageSkeletons: image at " + FormatNumber(t_s, 17) + " s";
  if (!std::isfinite(t_s)) throw InputError(what + ": time is not finite");
  if (last_processed_s_ && t_s < *last_processed_s_) {
    throw InputError(what + ": time goes back from the last frame processed at " +
                     FormatNumber(*last_processed_s_, 17) + " s (times must not decrease)");
  }
  if (image.empty()) throw InputError(what + ": the image is empty (0 x 0 pixels)");
  if (!Due(t_s)) {
    ++summary_.skipped_by_rate;
    return std::nullopt;
  }
  estimation::CameraRecord frame;
  frame.t = t_s;
  frame.people = network_.Estimate(image).people;
  last_processed_s_ = t_s;
  ++summary_.processed;
  summary_.people += frame.people.size();
  return frame;
}

}  // namespace bcm::pipeline
