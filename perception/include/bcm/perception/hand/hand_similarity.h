// Per-feature similarity of two LMA observation intervals (paper Eqs. 12-13)
// and the learning of per-feature thresholds and F-score densities (16), (19)
// from labelled same/different pairs.
//
// Pipeline: LmaInterval (lma_features.h) -> FeatureSimilarities (here) ->
// Sugeno fuzzy integral with the learnt densities (fuzzy_measure.h) ->
// HandBehaviorLibrary.
//
//   bcm::perception::HandSimilarity similarity;                 // 13 and 0.3
//   bcm::perception::FeatureSimilarities h = similarity.Compare(observed, recorded);
//   bcm::perception::DensityLearner learner;
//   learner.AddPair(h, /*same=*/true);  ...
//   bcm::perception::DensityLearner::Summary s = learner.Learn();
//   // s.density[f] = F1 of feature f as a same/different classifier.
//   // Learnt alternatives (docs/hand-behavior.md): LearnWithinClassScales,
//   // LearnLosoDensities (leave-one-subject-out accuracy of each feature).
//
// For feature f with series V_f (observed) and V_f^r (recorded):
//   (12) distance = ||V_f - V_f^r||_2
//   (13) similarity = 1 / (1 + exp(slope (distance - offset)))
// computed without overflow (an enormous distance gives 0, never NaN). A
// feature missing in either interval has no similarity (std::nullopt).
#ifndef BCM_PERCEPTION_HAND_HAND_SIMILARITY_H_
#define BCM_PERCEPTION_HAND_HAND_SIMILARITY_H_

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "bcm/perception/hand/lma_features.h"

namespace bcm::perception {

// One similarity in [0, 1] per feature; std::nullopt = not comparable.
using FeatureSimilarities = std::array<std::optional<double>, kNumLmaFeatures>;
// One distance (12) >= 0 per feature; std::nullopt = not comparable.
using FeatureDistances = std::array<std::optional<double>, kNumLmaFeatures>;
// Per-feature distance scales, each finite and > 0.
using FeatureScales = std::array<double, kNumLmaFeatures>;
FeatureScales UnitFeatureScales();
// Throws InputError naming `where`, the feature and the value unless every
// scale is finite and > 0.
void ValidateFeatureScales(const FeatureScales& scales, const std::string& where);

class HandSimilarity {
 public:
  struct Options {
    double slope = 13.0;  // steepness of the logistic (13); finite, > 0 (paper: 13)
    double offset = 0.3;  // distance at which the similarity is 0.5; finite, >= 0 (paper: 0.3)
    bool IsValid(std::string* why) const;
  };

  HandSimilarity();
  // Throws std::invalid_argument on invalid options.
  explicit HandSimilarity(const Options& options);

  // (13) of a distance >= 0 (InputError for a negative or NaN distance).
  double FromDistance(double distance) const;
  // Per-feature similarities. Throws InputError if two present series have
  // different lengths or hold a non-finite value.
  FeatureSimilarities Compare(const LmaInterval& a, const LmaInterval& b) const;
  // The same with per-feature scales (InputError for an invalid scale).
  FeatureSimilarities Compare(const LmaInterval& a,
                              const LmaInterval& b,
                              const FeatureScales& scales) const;
  // (12) per feature, unscaled; the same errors as Compare.
  static FeatureDistances Distances(const LmaInterval& a, const LmaInterval& b);

  const Options& options() const { return options_; }

 private:
  Options options_;
};

// Learns, per feature, the similarity threshold that maximises the F-score
// of "similarity >= threshold means the same behavior" over labelled pairs,
// and uses that F-score as the feature's density (16), (19).
class DensityLearner {
 public:
  struct FeatureReport {
    double threshold = 0.0;  // similarity threshold chosen
    double precision = 0.0;
    double recall = 0.0;
    double fscore = 0.0;  // the density; 0 if no pair had this feature
    // F of the trivial classifier that calls every pair "same" (recall 1,
    // precision = the share of same pairs): 2 p / (1 + p).
    double chance_fscore = 0.0;
    std::size_t pairs = 0;       // pairs in which the feature was present
    std::size_t same_pairs = 0;  // of those, labelled "same"
    std::size_t missing = 0;     // pairs skipped because the feature was missing
  };
  struct Summary {
    std::array<FeatureReport, kNumLmaFeatures> features{};
    std::size_t pairs = 0;       // pairs added
    std::size_t same_pairs = 0;  // of those, labelled "same"
    // The F-scores (16), (19): the paper's densities.
    std::array<double, kNumLmaFeatures> Densities() const;
    // (F - F_chance) / (1 - F_chance), 0 when F <= F_chance: a feature that
    // does no better than calling everything "same" gets no weight. Not in
    // the paper: with many more different than same pairs, F of a useless
    // feature is already 2p / (1 + p) and the paper's densities barely
    // separate useful from useless features.
    std::array<double, kNumLmaFeatures> ChanceCorrectedDensities() const;
    std::array<double, kNumLmaFeatures> Thresholds() const;
    // One line per feature: name, threshold, precision, recall, F, pairs.
    std::string BriefReport() const;
  };

  // Throws InputError (state unchanged) if a present similarity is not in
  // [0, 1].
  void AddPair(const FeatureSimilarities& h, bool same);
  std::size_t num_pairs() const { return same_.size(); }
  // Throws InputError if no "same" or no "different" pair was added (an F
  // score needs both).
  [[nodiscard]] Summary Learn() const;

 private:
  std::vector<FeatureSimilarities> h_;
  std::vector<bool> same_;
};

// Per-feature distance scales learnt from the within-class spread of
// labelled training intervals (not in the paper, whose (13) uses one fixed
// offset for features of very different ranges): for feature f,
//     scale_f = multiplier * median_f / offset,
// with median_f the median distance (12) of feature f over all pairs of
// intervals that have the same label and come from different sequences
// (intervals of one sequence overlap). Then (13) of distance / scale_f is
// 0.5 at multiplier times the typical distance between two executions of
// one behavior, whatever the feature's unit.
struct WithinClassScales {
  FeatureScales scales = UnitFeatureScales();
  // Same-label pairs from different sequences in which the feature was
  // present in both intervals.
  std::array<std::size_t, kNumLmaFeatures> pairs{};
  // Features left at scale 1 because they had no such pair or a median of 0
  // (constant over the training data); listed, never silent.
  std::vector<LmaFeature> kept_at_one;
  std::string BriefReport() const;
};

// Throws InputError if the three vectors differ in size, `multiplier` or
// `offset` is not finite and > 0, or an interval's present series differ in
// length or hold a non-finite value (HandSimilarity::Distances).
[[nodiscard]] WithinClassScales LearnWithinClassScales(const std::vector<LmaInterval>& intervals,
                                                       const std::vector<int>& labels,
                                                       const std::vector<int>& sequences,
                                                       double multiplier,
                                                       double offset);

// Densities from each feature's discriminative power across groups
// (subjects) of the training data, measured by leave-one-group-out (not in
// the paper, whose F-score (19) of one threshold over random pairs is about
// the same for every feature when "same" pairs are rare):
//   for every interval i of group G with feature f present, the nearest
//   interval by distance (12) of feature f alone among the intervals of the
//   other groups gives a predicted label; accuracy_f = share of correct
//   predictions; with C labels, density_f = (accuracy_f - 1/C) / (1 - 1/C),
//   or 0 when accuracy_f <= 1/C (no better than guessing).
// The nearest neighbour on one feature does not depend on the scale or the
// logistic (13), which are monotone in the distance.
struct LosoDensities {
  std::array<double, kNumLmaFeatures> accuracy{};        // leave-one-group-out 1-NN accuracy
  std::array<double, kNumLmaFeatures> density{};         // chance-corrected, in [0, 1]
  std::array<std::size_t, kNumLmaFeatures> evaluated{};  // intervals classified per feature
  std::size_t groups = 0;
  std::size_t labels = 0;
  double chance = 0.0;  // 1 / labels
  // One line per feature: name, accuracy, density, intervals evaluated.
  std::string BriefReport() const;
};

// Labels are any ints (their number C counts distinct values); groups any
// ints. Throws InputError if the vectors differ in size, fewer than two
// groups or two labels are present, or an interval's series are bad
// (HandSimilarity::Distances). A feature never comparable across groups
// gets accuracy 0 and density 0 (evaluated = 0).
[[nodiscard]] LosoDensities LearnLosoDensities(const std::vector<LmaInterval>& intervals,
                                               const std::vector<int>& labels,
                                               const std::vector<int>& groups);

}  // namespace bcm::perception

#endif  // BCM_PERCEPTION_HAND_HAND_SIMILARITY_H_
