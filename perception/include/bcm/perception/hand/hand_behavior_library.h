// The learnt hand behaviors: recorded LMA observation intervals per named
// behavior, the fused similarity of an observed interval to each behavior,
// the best match and whether it is "the same as" a learnt one (paper Sec.
// 2.3: the LMA features recorded in the cognitive map are compared with the
// observed ones by a Sugeno fuzzy integral).
//
// Pipeline: Skeleton2D stream -> LmaFeatureExtractor -> IntervalRecorder ->
// HandBehaviorLibrary::Match (here) -> cognitive map / response policy.
//
//   bcm::perception::HandBehaviorLibrary library;
//   library.SetDensities(learner.Learn().Densities());
//   library.AddRecording("wave", interval);   // learnt intervals
//   auto match = library.Identify(observed);
//   if (match.computable && match.same) use(match.behavior, match.score);
//   library.Save("hands.bcmlib");
//   auto again = bcm::perception::HandBehaviorLibrary::Load("hands.bcmlib");
//
// Fusion: against one recording, the per-feature similarities (13) (with
// the feature scales, fixed or adapted to the observed interval, see
// Options::adaptive_scale_multiplier) of the
// features present in both intervals are fused by the fuzzy integral with
// the lambda measure rebuilt over those features' densities
// (FuseWithMissing). A behavior's score is the best (largest) fused
// similarity over its recordings (Options::best_recordings = 1; k > 1
// averages the k best), i.e. the observed interval is compared with its
// nearest recording: a behavior is a set of different-looking executions
// (phases of a wave, left- or right-handed), so an average over all its
// recordings would blur them. A recording with which no measure exists
// (too few common features) is skipped and counted.
//
// File format (text, version 2; blank lines and lines starting with '#'
// are ignored; numbers with 17 significant digits; version 1 files, without
// the adaptive_scale_multiplier line, are read with it 0):
//   bcm_hand_behavior_library 2
//   num_samples 5
//   similarity_slope 13
//   similarity_offset 0.3
//   integral sugeno
//   same_threshold 0.5
//   best_recordings 1
//   adaptive_scale_multiplier 0
//   densities <22 numbers in [0, 1]>        or: densities none
//   feature_scales <22 numbers > 0>
//   recordings <N>
//   then N times: "recording <behavior> <t_end_s>" followed by 22 lines, one
//   per feature in LmaFeature order: "<feature_name> <num_samples numbers>"
//   or "<feature_name> missing"
//   end
#ifndef BCM_PERCEPTION_HAND_HAND_BEHAVIOR_LIBRARY_H_
#define BCM_PERCEPTION_HAND_HAND_BEHAVIOR_LIBRARY_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "bcm/perception/hand/fuzzy_measure.h"
#include "bcm/perception/hand/hand_similarity.h"
#include "bcm/perception/hand/lma_features.h"

namespace bcm::perception {

class HandBehaviorLibrary {
 public:
  struct Options {
    int num_samples = 5;                              // samples per feature series; >= 2
    HandSimilarity::Options similarity;               // (13): slope 13, offset 0.3
    FuzzyIntegral integral = FuzzyIntegral::kSugeno;  // (15), or Choquet
    // Fused similarity at or above which the best match counts as "the same
    // as" that learnt behavior; in [0, 1].
    double same_threshold = 0.5;
    // A behavior's score is the mean fused similarity of its this many best
    // recordings; 1 = the nearest recording (see the header comment); >= 1.
    int best_recordings = 1;
    // > 0: the scale of feature f in (13) is set per observed interval to
    //   adaptive_scale_multiplier * m_f / similarity.offset,
    // m_f the median distance (12) of feature f from the observed interval
    // to the recordings that have it (the fixed feature_scales when m_f is
    // 0): the similarity is 0.5 at this multiple of the observed interval's
    // typical distance to the library, so a feature on which a new person is
    // far from every recording (an idle hand held differently) still ranks
    // the recordings instead of giving 0 to all. 0: the fixed scales (the
    // paper's form with SetFeatureScales). Finite, 0 or > 0 (needs
    // similarity.offset > 0).
    double adaptive_scale_multiplier = 0.0;
    bool IsValid(std::string* why) const;
  };

  struct Match {
    bool computable = false;  // false: no recording could be compared
    std::string behavior;     // best behavior (ties: first by name)
    double score = 0.0;       // its fused similarity in [0, 1]
    bool same = false;        // score >= same_threshold
    // Score per behavior; nullopt if none of its recordings was comparable.
    std::map<std::string, std::optional<double>> scores;
    std::size_t compared = 0;        // recordings fused
    std::size_t not_comparable = 0;  // recordings skipped (no measure over the common features)
    // The scales of (13) used for this interval (the fixed ones, or the
    // adaptive ones, see Options::adaptive_scale_multiplier).
    FeatureScales feature_scales = UnitFeatureScales();
  };

  HandBehaviorLibrary();
  // Throws std::invalid_argument on invalid options.
  explicit HandBehaviorLibrary(const Options& options);

  // Sets the densities g_f (e.g. DensityLearner::Summary::Densities()).
  // Throws InputError (state unchanged) if one is not finite or outside
  // [0, 1], or no lambda measure exists over all 22.
  void SetDensities(const std::array<double, kNumLmaFeatures>& densities);
  bool has_densities() const { return has_densities_; }
  const std::array<double, kNumLmaFeatures>& densities() const { return densities_; }

  // Sets the per-feature distance scales of (13) (default: all 1, the
  // paper's form). Throws InputError (state unchanged) for a scale that is
  // not finite and > 0.
  void SetFeatureScales(const FeatureScales& scales);
  const FeatureScales& feature_scales() const { return scales_; }

  // Adds a learnt interval. Throws InputError (state unchanged) if the name
  // is not [a-z0-9_]+, or a present series does not have num_samples finite
  // values, or the interval has no feature at all.
  void AddRecording(const std::string& behavior, const LmaInterval& interval);

  std::vector<std::string> behaviors() const;
  std::size_t num_recordings() const { return recordings_.size(); }
  std::size_t num_recordings(const std::string& behavior) const;
  const Options& options() const { return options_; }

  // The best learnt behavior for an observed interval. Throws InputError if
  // the library is empty, the densities are not set, or a present series of
  // `observed` does not have num_samples finite values.
  [[nodiscard]] Match Identify(const LmaInterval& observed) const;

  // Writes the file atomically (bcm::WriteFileAtomically); IoError on failure.
  void Save(const std::string& path) const;
  std::string ToText() const;
  // Reads a file written by Save. Throws ParseError with the line and the
  // field for anything out of place (unknown version, wrong counts, bad
  // numbers, features out of order, trailing content).
  static HandBehaviorLibrary Load(const std::string& path);

 private:
  struct Recording {
    std::string behavior;
    LmaInterval interval;
  };
  void ValidateInterval(const LmaInterval& interval, const std::string& where) const;

  Options options_;
  HandSimilarity similarity_;
  std::array<double, kNumLmaFeatures> densities_{};
  FeatureScales scales_ = UnitFeatureScales();
  bool has_densities_ = false;
  std::vector<Recording> recordings_;
};

}  // namespace bcm::perception

#endif  // BCM_PERCEPTION_HAND_HAND_BEHAVIOR_LIBRARY_H_
