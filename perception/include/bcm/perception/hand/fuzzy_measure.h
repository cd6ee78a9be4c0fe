// The Sugeno lambda fuzzy measure and the fuzzy integrals that fuse the
// per-feature similarities of the hand behavior identifier (paper Sec. 2.3,
// Eqs. 15-18; read ../shared/docs/paper-notes.md, the seed text lost its
// minus signs).
//
// Pipeline: LMA intervals -> per-feature similarities h_i (hand_similarity.h)
// -> fused similarity (here) -> HandBehaviorLibrary.
//
// Given densities g_i = g({e_i}) in [0, 1] (the features' F-scores, Eq. 19),
// lambda is the root > -1, != 0, of (18)
//     prod_i (1 + lambda g_i) = 1 + lambda,
// unique: sum g > 1 gives lambda in (-1, 0), sum g < 1 gives lambda > 0,
// sum g = 1 gives lambda = 0 (additive measure). A density of exactly 1
// (with sum g > 1) gives lambda = -1, the limit of the root, where
// g(A u B) = g(A) + g(B) - g(A) g(B). The measure of a set follows (17):
//     g(A u {e}) = g(A) + g_e + lambda g(A) g_e,  equivalently
//     g(A) = (prod_{i in A} (1 + lambda g_i) - 1) / lambda,
// so g(all) = 1. Sorting h_(1) >= ... >= h_(n), A_(i) = {e_(1)..e_(i)}:
//     Sugeno   (15)  S = max_i min(h_(i), g(A_(i)))
//     Choquet        C = sum_i (h_(i) - h_(i+1)) g(A_(i)),  h_(n+1) = 0.
//
//   bcm::perception::LambdaFuzzyMeasure measure({0.8, 0.7, 0.6});
//   double lambda = measure.lambda();               // in (-1, 0)
//   double s = measure.Integrate({0.9, 0.2, 0.5});  // Sugeno
//   auto fused = bcm::perception::FuseWithMissing({0.9, std::nullopt, 0.5}, {0.8, 0.7, 0.6});
#ifndef BCM_PERCEPTION_HAND_FUZZY_MEASURE_H_
#define BCM_PERCEPTION_HAND_FUZZY_MEASURE_H_

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bcm::perception {

enum class FuzzyIntegral : int { kSugeno = 0, kChoquet = 1 };
// "sugeno", "choquet"; FromString throws InputError for an unknown name.
std::string_view ToString(FuzzyIntegral k);
FuzzyIntegral FuzzyIntegralFromString(std::string_view name);

// Solves (18). Throws InputError if `densities` is empty, holds a value that
// is not finite or outside [0, 1] (naming index and value), or admits no
// normalised measure: all zeros, or a sum below 1 with fewer than two
// nonzero densities. |sum - 1| <= 1e-12 counts as sum = 1 (lambda = 0).
// Safeguarded Newton on a bracket (bisection when a Newton step leaves it),
// on log(1 + lambda) for the negative root so that roots near -1 (the paper's
// 22 F-scores give about -0.99999998) keep their relative precision.
double SolveLambda(const std::vector<double>& densities);

class LambdaFuzzyMeasure {
 public:
  // Validates the densities and solves lambda (SolveLambda's errors).
  explicit LambdaFuzzyMeasure(std::vector<double> densities);

  double lambda() const { return lambda_; }
  const std::vector<double>& densities() const { return densities_; }
  std::size_t size() const { return densities_.size(); }

  // g(A) of a set of element indices (no repeats; InputError otherwise or
  // for an index out of range). g({}) = 0, g(all) = 1.
  double Measure(const std::vector<int>& subset) const;

  // The fuzzy integral of h (one value per element, each finite and in
  // [0, 1]; InputError otherwise).
  double Integrate(const std::vector<double>& h, FuzzyIntegral kind = FuzzyIntegral::kSugeno) const;

 private:
  std::vector<double> densities_;
  double lambda_ = 0.0;
};

// The fuzzy integral over the present values only: the measure is rebuilt
// over the densities of the features whose h is present (lambda re-solved),
// so that missing features neither count as 0 nor as 1. Returns nullopt when
// no measure exists over the present ones (none present, all their densities
// zero, or one nonzero density below 1). Throws InputError if the sizes
// differ or a present h or a density is invalid.
std::optional<double> FuseWithMissing(const std::vector<std::optional<double>>& h,
                                      const std::vector<double>& densities,
                                      FuzzyIntegral kind = FuzzyIntegral::kSugeno);

// Whether a measure exists over these (already validated) densities, i.e.
// whether SolveLambda would succeed.
bool HasLambdaMeasure(const std::vector<double>& densities);

}  // namespace bcm::perception

#endif  // BCM_PERCEPTION_HAND_FUZZY_MEASURE_H_
