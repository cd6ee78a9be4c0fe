#include "bcm/perception/body/body_window.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"

namespace bcm::perception {
namespace {

constexpr std::pair<Coco18, Coco18> kLeftRight[] = {
    {Coco18::kRShoulder, Coco18::kLShoulder},
    {Coco18::kRElbow, Coco18::kLElbow},
    {Coco18::kRWrist, Coco18::kLWrist},
    {Coco18::kRHip, Coco18::kLHip},
    {Coco18::kRKnee, Coco18::kLKnee},
    {Coco18::kRAnkle, Coco18::kLAnkle},
    {Coco18::kREye, Coco18::kLEye},
    {Coco18::kREar, Coco18::kLEar},
};

void CheckRows(const Eigen::MatrixXd& window, const char* where) {
  if (window.rows() != kBodyFrameFeatures) {
    std::ostringstream os;
    os << where << ": window has " << window.rows() << " rows, expected " << kBodyFrameFeatures
       << " (18 COCO keypoints x (x, y, mask))";
    throw InputError(os.str());
  }
}

}  // namespace

std::uint64_t BodyRandom::Next() {
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

bool EncodeBodyWindow(const std::vector<Skeleton2D>& frames,
                      Eigen::MatrixXd* window,
                      std::string* why) {
  if (frames.empty()) throw InputError("EncodeBodyWindow: empty window (no frames)");
  for (std::size_t i = 0; i < frames.size(); ++i) {
    // Checked here without building strings (the streaming classifier calls
    // this every frame); ValidateSkeleton words the error.
    bool ok = true;
    for (const Keypoint2D& kp : frames[i].keypoints) {
      ok = ok && kp.p.allFinite() && kp.confidence >= 0.0 && kp.confidence <= 1.0;
    }
    if (!ok) ValidateSkeleton(frames[i], "EncodeBodyWindow frame " + std::to_string(i));
  }
  Eigen::Vector2d hip_sum = Eigen::Vector2d::Zero(), neck_sum = Eigen::Vector2d::Zero();
  int hips = 0, necks = 0, torsos = 0;
  double torso_sum = 0.0;
  for (const Skeleton2D& s : frames) {
    const bool hip = s.IsPresent(Coco18::kRHip) && s.IsPresent(Coco18::kLHip);
    const bool neck = s.IsPresent(Coco18::kNeck);
    Eigen::Vector2d hip_centre = Eigen::Vector2d::Zero();
    if (hip) {
      hip_centre = 0.5 * (s[Coco18::kRHip].p + s[Coco18::kLHip].p);
      hip_sum += hip_centre;
      ++hips;
    }
    if (neck) {
      neck_sum += s[Coco18::kNeck].p;
      ++necks;
    }
    if (hip && neck) {
      torso_sum += (s[Coco18::kNeck].p - hip_centre).norm();
      ++torsos;
    }
  }
  if (hips == 0 && necks == 0) {
    if (why) *why = "no frame has both hips or the neck (no centre)";
    return false;
  }
  if (torsos == 0) {
    if (why) *why = "no frame has the neck and both hips (no torso length)";
    return false;
  }
  const Eigen::Vector2d centre = hips > 0 ? Eigen::Vector2d(hip_sum / hips) : neck_sum / necks;
  const double scale = torso_sum / torsos;
  if (!(scale > 1e-9)) {
    if (why) *why = "torso length is zero";
    return false;
  }
  window->resize(kBodyFrameFeatures, static_cast<Eigen::Index>(frames.size()));
  for (std::size_t f = 0; f < frames.size(); ++f) {
    for (int k = 0; k < kNumCoco18; ++k) {
      const Keypoint2D& kp = frames[f].keypoints[k];
      const int row = k * kBodyFeaturesPerKeypoint;
      if (kp.IsPresent()) {
        (*window)(row, f) = (kp.p.x() - centre.x()) / scale;
        (*window)(row + 1, f) = (kp.p.y() - centre.y()) / scale;
        (*window)(row + 2, f) = 1.0;
      } else {
        (*window)(row, f) = 0.0;
        (*window)(row + 1, f) = 0.0;
        (*window)(row + 2, f) = 0.0;
      }
    }
  }
  return true;
}

bool BodyAugmentation::IsValid(std::string* why) const {
  return OptionCheck(why, {"", " = "})
      .InLeftOpenRange("min_scale", min_scale, 0.0, 1.0, "(0, 1]")
      .NonNegative("max_shift", max_shift)
      .ok();
}

void MirrorBodyWindow(Eigen::MatrixXd* window) {
  CheckRows(*window, "MirrorBodyWindow");
  for (int k = 0; k < kNumCoco18; ++k) window->row(k * kBodyFeaturesPerKeypoint) *= -1.0;
  for (const auto& [right, left] : kLeftRight) {
    const int a = static_cast<int>(right) * kBodyFeaturesPerKeypoint;
    const int b = static_cast<int>(left) * kBodyFeaturesPerKeypoint;
    for (int i = 0; i < kBodyFeaturesPerKeypoint; ++i) window->row(a + i).swap(window->row(b + i));
  }
}

void AugmentBodyWindow(const BodyAugmentation& options, BodyRandom* rng, Eigen::MatrixXd* window) {
  ThrowIfInvalid<std::invalid_argument>(options, "BodyAugmentation: ");
  CheckRows(*window, "AugmentBodyWindow");
  const double scale = rng->Uniform(options.min_scale, 1.0);
  const double dx = rng->Uniform(-options.max_shift, options.max_shift);
  const double dy = rng->Uniform(-options.max_shift, options.max_shift);
  const bool mirror = options.mirror && rng->Uniform() < 0.5;
  for (Eigen::Index f = 0; f < window->cols(); ++f) {
    for (int k = 0; k < kNumCoco18; ++k) {
      const int row = k * kBodyFeaturesPerKeypoint;
      if ((*window)(row + 2, f) == 0.0) continue;  // missing stays (0, 0, 0)
      (*window)(row, f) = scale * (*window)(row, f) + dx;
      (*window)(row + 1, f) = scale * (*window)(row + 1, f) + dy;
    }
  }
  if (mirror) MirrorBodyWindow(window);
}

}  // namespace bcm::perception
