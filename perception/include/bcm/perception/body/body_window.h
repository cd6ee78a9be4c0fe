// The input of the body behavior networks: a window of consecutive 2D
// skeletons of one person (5 frames = 1 s at the paper's 5 fps) encoded as
// a normalised feature matrix, and the training-time augmentations.
//
// Pipeline: Skeleton2D frames (pose network or KinectProjector) ->
// EncodeBodyWindow (here) -> BodyNetwork (body_network.h).
//
// Encoding ("coco18_xy_mask"): one column per frame, 54 rows = for each
// COCO-18 keypoint k (skeleton.h order) x_k, y_k, mask_k. A present keypoint
// has mask 1 and its normalised coordinates; a missing one (confidence 0)
// has mask 0 and x = y = 0. The zeros are never data on their own: the
// network always sees the mask beside them, so "missing" and "at the
// centre" are different inputs.
//
// Normalisation ("window_hip_centre_torso"): one centre and one scale for
// the whole window, so that motion inside the window (the hips going down
// when sitting) is kept. Hip centre of a frame = midpoint of both hips
// (both must be present). Centre = mean hip centre over the frames that
// have one, else the mean neck; scale = mean torso length |neck - hip
// centre| over the frames that have both. Coordinates become
// ((x, y) - centre) / scale (image axes: x right, y down). A window with no
// centre or no torso length cannot be encoded (EncodeBodyWindow returns
// false and says why).
//
// Augmentation. The normalisation removes the image scale and position, so
// the paper's "scale down" and "random shift" are applied after it, to the
// normalised present keypoints: a scale in [min_scale, 1] and a shift in
// [-max_shift, max_shift]^2 (torso lengths), one draw per window; they model
// errors of the centre and torso estimates. Mirroring negates x and swaps
// the left and right keypoints (mask included).
//
//   std::vector<bcm::perception::Skeleton2D> frames = ...;  // 5 frames
//   Eigen::MatrixXd window;
//   std::string why;
//   if (!bcm::perception::EncodeBodyWindow(frames, &window, &why)) { ... why ... }
#ifndef BCM_PERCEPTION_BODY_BODY_WINDOW_H_
#define BCM_PERCEPTION_BODY_BODY_WINDOW_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "bcm/perception/skeleton.h"

namespace bcm::perception {

inline constexpr int kBodyFeaturesPerKeypoint = 3;                                // x, y, mask
inline constexpr int kBodyFrameFeatures = kNumCoco18 * kBodyFeaturesPerKeypoint;  // 54
inline constexpr int kBodyWindowFrames = 5;  // 1 s at 5 fps (paper)
inline constexpr std::string_view kBodyInputLayout = "coco18_xy_mask";
inline constexpr std::string_view kBodyNormalisation = "window_hip_centre_torso";

// A small deterministic generator (SplitMix64): the same seed gives the
// same numbers on every platform, so training is repeatable bit for bit.
class BodyRandom {
 public:
  explicit BodyRandom(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next();
  // Uniform in [0, 1).
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n), n > 0.
  int Index(int n) { return static_cast<int>(Next() % static_cast<std::uint64_t>(n)); }

 private:
  std::uint64_t state_;
};

// Encodes `frames` (oldest first) into `window` (54 x frames.size()).
// Returns false, `window` untouched, when the window cannot be normalised
// (the reason in `why`). Throws InputError for an empty window or a skeleton
// that ValidateSkeleton rejects (NaN coordinates, confidence outside [0, 1]).
bool EncodeBodyWindow(const std::vector<Skeleton2D>& frames,
                      Eigen::MatrixXd* window,
                      std::string* why = nullptr);

struct BodyAugmentation {
  double min_scale = 0.8;  // scale drawn in [min_scale, 1]; in (0, 1]
  double max_shift = 0.1;  // torso lengths, >= 0, finite
  bool mirror = true;      // mirror half of the windows
  bool IsValid(std::string* why) const;
};

// Negates x and swaps left/right keypoints of an encoded window.
void MirrorBodyWindow(Eigen::MatrixXd* window);
// One random scale, shift and (maybe) mirroring. Throws
// std::invalid_argument for invalid options, InputError for a window that
// is not 54 rows.
void AugmentBodyWindow(const BodyAugmentation& options, BodyRandom* rng, Eigen::MatrixXd* window);

}  // namespace bcm::perception

#endif  // BCM_PERCEPTION_BODY_BODY_WINDOW_H_
