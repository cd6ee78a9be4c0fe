// The 22 Laban-movement-analysis (LMA) features of the hands (paper Sec. 2.3)
// from a stream of timestamped 2D skeletons, and their recording into fixed
// length observation intervals V_f(t).
//
// Pipeline: Skeleton2D stream -> LmaFeatureExtractor (here, one LmaFrame per
// skeleton) -> IntervalRecorder (here, one LmaInterval per 1 s window) ->
// per-feature similarity (hand_similarity.h) -> Sugeno fuzzy integral
// (fuzzy_measure.h) -> HandBehaviorLibrary (hand_behavior_library.h).
//
//   bcm::perception::LmaFeatureExtractor extractor;
//   std::vector<bcm::perception::LmaFrame> frames;
//   for (const auto& [t_s, skeleton] : stream) frames.push_back(extractor.Add(t_s, skeleton));
//   bcm::perception::IntervalRecorder recorder;
//   auto result = recorder.Record(frames, frames.back().t_s);
//   if (result.interval) { ... result.interval->values ... }
//
// Definitions (all on the image plane, pixels, y pointing down):
// - "hands" are the COCO wrists (r_wrist, l_wrist); the COCO-18 layout has
//   no hand keypoint.
// - head = the nose if present, else the midpoint of the two ears if both
//   are present, else missing.
// - shoulder width w = |r_shoulder - l_shoulder| (both needed, w > 0).
// - shoulder centre = (r_shoulder + l_shoulder) / 2; hip centre = (r_hip +
//   l_hip) / 2.
// - body height b = |neck - hip centre| (the trunk length: neck and both
//   hips needed, b > 0). The trunk rather than head-to-ankle because a
//   robot's camera often cuts the legs off.
// Distances are divided by w (unit "w", shoulder widths); hand heights by b
// (unit "b"); areas by w * b (unit "w*b"). Derivatives are divided
// differences over the timestamps (not the frame count) of the pixel
// positions, divided by the current frame's w (units w/s, w/s^2, w/s^3);
// the feature is the magnitude of the 2D vector. With samples at t_k the
// velocity v_k = (p_k - p_{k-1}) / (t_k - t_{k-1}) sits at the midpoint
// m_k = (t_k + t_{k-1}) / 2, the acceleration a_k = (v_k - v_{k-1}) /
// (m_k - m_{k-1}) at (m_k + m_{k-1}) / 2, the jerk likewise from a; each is
// reported at the newest sample t_k (causal). Velocity needs 2 frames,
// acceleration 3, jerk 4, all with the keypoint present, and no step longer
// than Options::max_step_s.
//
// A feature that cannot be computed (a needed keypoint missing, w or b not
// positive, too few samples for a derivative) is missing (std::nullopt); it
// is never computed from a zero and never NaN.
#ifndef BCM_PERCEPTION_HAND_LMA_FEATURES_H_
#define BCM_PERCEPTION_HAND_LMA_FEATURES_H_

#include <array>
#include <deque>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "bcm/perception/skeleton.h"

namespace bcm::perception {

// The 22 features, in the paper's order (Body 9, Effort 8, Shape 3, Space 2).
enum class LmaFeature : int {
  // Body: distances in shoulder widths (w).
  kRHandRShoulderDistance = 0,   // |r_wrist - r_shoulder| / w
  kLHandLShoulderDistance = 1,   // |l_wrist - l_shoulder| / w
  kRElbowRShoulderDistance = 2,  // |r_elbow - r_shoulder| / w
  kLElbowLShoulderDistance = 3,  // |l_elbow - l_shoulder| / w
  kHandHandDistance = 4,         // |r_wrist - l_wrist| / w
  kRHandHeadDistance = 5,        // |r_wrist - head| / w
  kLHandHeadDistance = 6,        // |l_wrist - head| / w
  kRHandRHipDistance = 7,        // |r_wrist - r_hip| / w
  kLHandLHipDistance = 8,        // |l_wrist - l_hip| / w
  // Effort: time (velocity, w/s), weight (acceleration, w/s^2), flow (jerk,
  // w/s^3); magnitudes of the image-plane vectors.
  kRHandVelocity = 9,
  kLHandVelocity = 10,
  kRHandAcceleration = 11,
  kLHandAcceleration = 12,
  kRHandJerk = 13,
  kLHandJerk = 14,
  kRHipJerk = 15,
  kLHipJerk = 16,
  // Shape.
  kRHandHeight = 17,  // (hip centre.y - r_wrist.y) / b: > 0 above the hips
  kLHandHeight = 18,  // (hip centre.y - l_wrist.y) / b
  // |r_wrist - shoulder centre| / (|r_wrist - sc| + |l_wrist - sc|), in
  // [0, 1] (0.5 = symmetric); a ratio d_r / d_l would blow up when a hand
  // passes the shoulder centre. Missing when both distances are 0.
  kHandsShoulderCentreRatio = 19,
  // Space: areas in w * b.
  kHandsHeadArea = 20,  // triangle r_wrist, l_wrist, head
  kHandsHipsArea = 21,  // convex hull of r_wrist, l_wrist, r_hip, l_hip
};
inline constexpr int kNumLmaFeatures = 22;

// "r_hand_r_shoulder_distance", ... (snake_case of the enumerator).
std::string_view ToString(LmaFeature f);
// Throws InputError for an unknown name, listing the known ones.
LmaFeature LmaFeatureFromString(std::string_view name);
// "w", "w/s", "w/s^2", "w/s^3", "b", "1" or "w*b".
std::string_view UnitOf(LmaFeature f);

// One value per feature; std::nullopt = missing.
using LmaValues = std::array<std::optional<double>, kNumLmaFeatures>;

// The features of one skeleton at time t_s.
struct LmaFrame {
  double t_s = 0.0;
  LmaValues values{};
  int NumPresent() const;
};

// Computes the features frame by frame; keeps the last few frames for the
// derivatives. A step longer than max_step_s breaks the derivative history
// (the derivatives are missing until enough new frames arrive).
class LmaFeatureExtractor {
 public:
  struct Options {
    // Longest time step (s) across which a derivative is taken; > 0.
    double max_step_s = 0.5;
    bool IsValid(std::string* why) const;
  };

  LmaFeatureExtractor();
  // Throws std::invalid_argument on invalid options.
  explicit LmaFeatureExtractor(const Options& options);

  // Adds the skeleton seen at t_s and returns its features. Throws
  // InputError (state unchanged) if t_s is not finite, is not after the
  // previous frame's time (repeated or decreasing timestamps), or the
  // skeleton is invalid (ValidateSkeleton).
  LmaFrame Add(double t_s, const Skeleton2D& skeleton);
  // Forgets the history (a new person or a new stream).
  void Reset();

  const Options& options() const { return options_; }
  std::size_t history_size() const { return history_.size(); }

 private:
  struct Sample {
    double t_s;
    Skeleton2D skeleton;
  };
  Options options_;
  std::deque<Sample> history_;  // newest last, at most 4
};

// Computes the features of a whole stream; throws InputError (naming the
// index) as Add does.
std::vector<LmaFrame> ExtractLmaFeatures(const std::vector<double>& t_s,
                                         const std::vector<Skeleton2D>& skeletons,
                                         const LmaFeatureExtractor::Options& options = {});

// One observation interval: per feature, the vector V_f(t) of its samples
// resampled at num_samples equally spaced times ending at t_end_s.
struct LmaInterval {
  double t_end_s = 0.0;
  std::array<std::optional<Eigen::VectorXd>, kNumLmaFeatures> values{};
  int NumPresent() const;
};

// Why an interval could not be recorded.
enum class IntervalStatus : int {
  kOk = 0,
  kTooEarly = 1,  // the stream starts after the interval's first sample time
  kGap = 2,       // a step longer than max_gap_s inside the interval
  kNoFrame = 3,   // no frame at or after t_end_s - tolerance (t_end beyond the stream)
};
std::string_view ToString(IntervalStatus s);

struct IntervalResult {
  IntervalStatus status = IntervalStatus::kOk;
  std::optional<LmaInterval> interval;  // set iff status == kOk
  std::string message;                  // why not, when not kOk
};

// Records intervals from a stream of LmaFrames. The resampling times are
// t_end - interval_s + (i + 1) * interval_s / num_samples, i = 0..n-1 (so at
// 5 fps with 1 s and 5 samples they are exactly the last 5 frames). A value
// at a sample time is linearly interpolated in time between the two frames
// around it (a frame within time_tolerance_s is used as is); if either of
// them lacks the feature, the feature is missing in the interval.
class IntervalRecorder {
 public:
  struct Options {
    double interval_s = 1.0;         // observation period (s); > 0 (paper: 1 s)
    int num_samples = 5;             // samples per interval; >= 2 (paper: 5 at 5 fps)
    double max_gap_s = 0.5;          // longest step between frames inside an interval; > 0
    double time_tolerance_s = 1e-6;  // a frame this close to a sample time is used as is; >= 0
    bool IsValid(std::string* why) const;
  };

  IntervalRecorder();
  // Throws std::invalid_argument on invalid options.
  explicit IntervalRecorder(const Options& options);

  // The interval ending at t_end_s. Throws InputError if the frames' times
  // are not finite and strictly increasing (naming the index) or t_end_s is
  // not finite; a stream that does not cover the interval gives a non-kOk
  // status.
  IntervalResult Record(const std::vector<LmaFrame>& frames, double t_end_s) const;
  // One interval ending at each frame (sliding by one frame), with the
  // statuses of those that could not be recorded.
  std::vector<IntervalResult> RecordSliding(const std::vector<LmaFrame>& frames) const;

  const Options& options() const { return options_; }

 private:
  Options options_;
};

}  // namespace bcm::perception

#endif  // BCM_PERCEPTION_HAND_LMA_FEATURES_H_
