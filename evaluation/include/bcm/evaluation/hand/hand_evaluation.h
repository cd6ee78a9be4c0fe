// Evaluation of the hand behavior identifier on labelled skeleton
// sequences (paper Table 4): learn from training sequences, identify
// every 1 s interval of the test sequences, report accuracy per interval and
// per sequence (majority vote), the confusion matrix, the per-feature
// F-scores (19) and leave-one-subject-out accuracies.
//
// Pipeline: labelled 2D skeleton sequences (e.g. MSR Action3D through
// kinect_projection.h) -> LMA features -> sliding intervals -> feature
// scales and densities learnt from the training intervals ->
// perception::HandBehaviorLibrary of all training intervals (and of time-scaled copies
// of the training sequences) -> Identify each test interval (here).
//
//   std::vector<bcm::evaluation::LabelledSkeletonSequence> train = ..., test = ...;
//   bcm::evaluation::HandEvaluation e = bcm::evaluation::EvaluateHandBehaviors(train, test, {});
//   std::cout << e.BriefReport();   // accuracy, sequence accuracy, confusion
//
// Protocol. Features are computed over each whole sequence (so derivatives
// are available from its 4th frame on), and an interval ends at every frame
// (sliding by one frame); intervals that cannot be recorded (the first
// frames, gaps) are counted, not evaluated. Densities: pairs of training
// intervals from *different* sequences (intervals of one sequence overlap
// and would make every feature look good), labelled "same" when their
// behaviors are equal; all such pairs if there are at most max_pairs, else
// max_pairs drawn uniformly with a fixed seed (the natural same/different
// ratio is kept); they give the F-scores (19), and with
// HandScaleMethod::kPairQuantile the feature scales (scale_quantile).
// With kWithinClass the scales come from same-behavior pairs of different
// sequences (LearnWithinClassScales); with HandDensityMethod::kLoso the
// densities from leave-one-group-out over the training intervals grouped by
// LabelledSkeletonSequence::group (perception::LearnLosoDensities). Everything is
// learnt from the training sequences only. Every library_stride-th training
// interval is recorded, and so is every library_stride-th interval of each
// time-scaled copy (library_speeds).
// A test interval with no comparable recording counts as wrong (and as
// unidentified). A sequence's vote is the most frequent best match over its
// identified intervals (ties: the first label in order); a sequence without
// any identified interval counts as wrong.
#ifndef BCM_EVALUATION_HAND_HAND_EVALUATION_H_
#define BCM_EVALUATION_HAND_HAND_EVALUATION_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "bcm/evaluation/datasets/kinect_projection.h"
#include "bcm/evaluation/datasets/msr_action3d_reader.h"
#include "bcm/perception/hand/hand_behavior_library.h"
#include "bcm/perception/hand/hand_similarity.h"
#include "bcm/perception/hand/lma_features.h"

namespace bcm::evaluation {

struct LabelledSkeletonSequence {
  std::string label;                      // behavior name, [a-z0-9_]+
  std::string name;                       // for messages, e.g. "a01_s03_e02"
  std::vector<StampedSkeleton2D> frames;  // strictly increasing t_s
  // The subject (any group name, e.g. "s03") for the leave-one-group-out
  // densities; empty = the sequence is a group of its own.
  std::string group;
};

// How the per-feature distance scales of (13) are learnt.
enum class HandScaleMethod : int {
  // q-quantile of the feature's distances over the training pairs (same
  // and different) mapped to the logistic's midpoint (scale_quantile).
  kPairQuantile = 0,
  // The within-class spread: scale_multiplier x the median distance over
  // same-behavior pairs from different sequences maps to the midpoint
  // (LearnWithinClassScales).
  kWithinClass = 1,
};
// "pair-quantile", "within-class"; FromString throws InputError.
std::string_view ToString(HandScaleMethod m);
HandScaleMethod HandScaleMethodFromString(std::string_view name);

// How the densities g_i are learnt.
enum class HandDensityMethod : int {
  kFScore = 0,  // the paper's (19): F-score of the best threshold over training pairs
  // Leave-one-subject-out 1-NN accuracy of each feature alone, chance
  // corrected (perception::LearnLosoDensities; groups = LabelledSkeletonSequence::group).
  kLoso = 1,
};
// "fscore", "loso"; FromString throws InputError.
std::string_view ToString(HandDensityMethod m);
HandDensityMethod HandDensityMethodFromString(std::string_view name);

struct HandEvaluationOptions {
  perception::LmaFeatureExtractor::Options features;
  perception::IntervalRecorder::Options intervals;
  // num_samples must equal intervals.num_samples. Default: the library's
  // defaults (fixed feature scales, adaptive_scale_multiplier 0).
  perception::HandBehaviorLibrary::Options library;
  std::size_t max_pairs = 20000;  // training pairs for the densities; >= 2
  int library_stride = 1;         // record every k-th training interval; >= 1
  // Playback speeds of extra, time-scaled copies of every training sequence
  // (TimeScaledSequence) whose intervals are added to the library (not used
  // for the scales and densities): people perform a behavior faster or
  // slower, and two or three training subjects cover few tempos. Each
  // finite, > 0 and != 1; empty (the default) = no copies.
  std::vector<double> library_speeds;
  std::uint32_t seed = 1;  // for the pair draw
  // The defaults are the first design, "D", of docs/hand-behavior.md:
  // pair-quantile scales with quantile 1, F-score densities scaled to sum
  // 3, fixed scales, no time-scaled copies. The learnt alternatives
  // (kWithinClass, kLoso, adaptive scales, library_speeds) are opt-in: they
  // won leave-one-subject-out on the training subjects but not on the
  // held-out subjects, and pooled over both estimates the two designs are
  // equal (docs/hand-behavior.md).
  // Feature scales of (13).
  HandScaleMethod scale_method = HandScaleMethod::kPairQuantile;
  // kWithinClass: scale_f = scale_multiplier * (median same-behavior
  // distance of feature f) / offset; finite, > 0. 1.5: the similarity is
  // 0.5 at 1.5 times the typical distance between two executions of a
  // behavior.
  double scale_multiplier = 1.5;
  // kPairQuantile: scale_f = q_f / offset with q_f this quantile of feature
  // f's distances (12) over the training pairs, so that the quantile pair
  // has similarity 0.5 and the distances fall in the logistic's graded
  // range; in (0, 1], or 0 for unit scales (the paper's form; also when
  // offset = 0). 1: the largest training distance maps to the logistic's
  // midpoint.
  double scale_quantile = 1.0;
  // Densities before scaling: the paper's F-scores (kFScore) or the
  // features' leave-one-subject-out accuracy (kLoso). The F-scores are
  // computed and reported in both cases.
  HandDensityMethod density_method = HandDensityMethod::kFScore;
  // kFScore only: the chance-corrected F-scores (see
  // perception::DensityLearner::Summary::ChanceCorrectedDensities).
  bool chance_corrected_densities = false;
  // > 0: the densities are scaled to sum to this before lambda is solved
  // (ScaleDensitiesToSum); 0 keeps them as they are (the paper).
  // 22 F-scores of ~0.33 sum to ~7: lambda ~ -1 and g(A) saturates after
  // 3-4 features, so the Sugeno integral is about the 3rd-4th best
  // similarity. With a sum of 3 about a third of the features take part
  // (the LOSO design of docs/hand-behavior.md uses 2 with kLoso).
  // Finite, 0 or in (0, 22].
  double density_sum = 3.0;
  bool IsValid(std::string* why) const;
  // The leave-one-subject-out design of docs/hand-behavior.md (opt-in):
  // within-class scales x1.5, LOSO densities scaled to sum 2, adaptive
  // scales m = 2, tempo copies 0.8 and 1.25; the rest the defaults.
  static HandEvaluationOptions LosoDesign();
};

struct HandEvaluation {
  std::vector<std::string> labels;  // sorted training labels
  // confusion[true][predicted] over identified test intervals.
  std::vector<std::vector<std::size_t>> confusion;
  std::vector<std::size_t> unidentified;  // per true label
  std::size_t intervals = 0;              // test intervals evaluated
  std::size_t correct = 0;
  double accuracy = 0.0;  // correct / intervals
  std::size_t sequences = 0;
  std::size_t sequences_correct = 0;
  double sequence_accuracy = 0.0;
  std::size_t test_intervals_not_recorded = 0;  // too early / gaps
  std::size_t train_intervals = 0;
  std::size_t train_intervals_not_recorded = 0;
  std::size_t recordings = 0;                     // in the library (with the time-scaled copies)
  std::size_t recordings_time_scaled = 0;         // of those, from library_speeds copies
  perception::DensityLearner::Summary densities;  // the F-scores (19), always computed
  // The leave-one-subject-out accuracies and densities (computed with
  // HandDensityMethod::kLoso only; else all zero).
  perception::LosoDensities loso_densities;
  std::vector<perception::LmaFeature>
      scales_kept_at_one;  // kWithinClass: features without a spread
  std::array<double, perception::kNumLmaFeatures> feature_fscore{};
  // The densities the library used (after chance correction and scaling).
  std::array<double, perception::kNumLmaFeatures> densities_used{};
  std::size_t densities_capped = 0;  // scaled densities held at 1 (ScaleDensitiesToSum)
  perception::FeatureScales feature_scales = perception::UnitFeatureScales();
  std::string BriefReport() const;
};

// MSR Action3D sequences as labelled 2D sequences: each projected by a
// KinectProjector with `projection` (default: the recorded viewpoint,
// 640x480, 5 fps), labelled "aNN" by action, named "aNN_sSS_eEE" and
// grouped by subject "sSS".
// Throws InputError (naming the sequence) for invalid sequences.
std::vector<LabelledSkeletonSequence> LabelMsrAction3d(
    const MsrAction3dDataset& data, const KinectProjector::Options& projection = {});

// The sequence played `speed` times as fast: frame k at t_0 + k dt (dt =
// the mean frame step of `sequence`) shows the person as at t_0 + speed k dt,
// for as long as that stays within the sequence. A keypoint is linearly
// interpolated between the two frames around that time (confidence: the
// smaller of the two; a frame within 1e-9 s is used as is) and missing if
// either lacks it or they are more than max_gap_s apart. Throws InputError
// if speed or max_gap_s is not finite and > 0, or the sequence has fewer
// than 2 frames or times that are not finite and strictly increasing.
LabelledSkeletonSequence TimeScaledSequence(const LabelledSkeletonSequence& sequence,
                                            double speed,
                                            double max_gap_s = 0.5);

// The LMA features and sliding intervals of one sequence as the protocol
// records them: features over the whole sequence, an interval ending at
// every frame, kept if at least one feature is present; the others are
// counted in *not_recorded (if not null). Throws InputError "<where> sequence '<name>':
// ..." for bad frames (where: e.g. "EvaluateHandBehaviors: test").
std::vector<perception::LmaInterval> RecordSequenceIntervals(
    const LabelledSkeletonSequence& sequence,
    const perception::LmaFeatureExtractor::Options& features,
    const perception::IntervalRecorder::Options& intervals,
    const std::string& where,
    std::size_t* not_recorded);

// The scores of per-interval predictions: predicted[s][i] is the label
// index (in [0, num_labels)) given to interval i of test sequence s, or -1
// if it was not identified (counted wrong); truth[s] the sequence's label
// index. A sequence's vote is its most frequent prediction (ties: the
// first label); a sequence without an identified interval counts wrong.
// Throws InputError if the sizes differ or an index is out of range.
struct PredictionTally {
  std::vector<std::vector<std::size_t>> confusion;  // [true][predicted]
  std::vector<std::size_t> unidentified;            // per true label
  std::size_t intervals = 0;
  std::size_t correct = 0;
  double accuracy = 0.0;  // correct / intervals (0 without intervals)
  std::size_t sequences = 0;
  std::size_t sequences_correct = 0;
  double sequence_accuracy = 0.0;  // 0 without sequences
};
PredictionTally TallyPredictions(const std::vector<std::vector<int>>& predicted,
                                 const std::vector<int>& truth,
                                 std::size_t num_labels);

// Densities scaled by a common factor to sum to `sum`; one that would
// exceed 1 is held at 1 (counted in *capped) and the others rescaled to
// keep the sum. Throws InputError if a density is not finite or outside
// [0, 1], `sum` is not finite and > 0, or `sum` exceeds the number of
// nonzero densities (no scaling reaches it).
std::array<double, perception::kNumLmaFeatures> ScaleDensitiesToSum(
    const std::array<double, perception::kNumLmaFeatures>& densities,
    double sum,
    std::size_t* capped = nullptr);

// Throws std::invalid_argument for invalid options; InputError if train or
// test is empty, a label is not a valid name, a test label was not trained,
// a sequence's frames are bad (naming the sequence and frame), no interval
// could be recorded from the training data, or the pairs lack "same" or
// "different" ones.
[[nodiscard]] HandEvaluation EvaluateHandBehaviors(
    const std::vector<LabelledSkeletonSequence>& train,
    const std::vector<LabelledSkeletonSequence>& test,
    const HandEvaluationOptions& options = {});

}  // namespace bcm::evaluation

#endif  // BCM_EVALUATION_HAND_HAND_EVALUATION_H_
