// Reference classifiers over the LMA intervals (docs/hand-behavior.md
// "What the 22 features of a 1 s interval allow"): generic learnt classifiers
// on exactly the intervals the fuzzy-integral identifier sees, to measure how
// much the representation itself (22 features x 5 samples of a 1 s interval)
// tells the behaviors apart across subjects. They are a yardstick for the
// identifier (hand_evaluation.h), not a replacement: the robot's hand
// behavior is the Sugeno integral of perception::HandBehaviorLibrary.
//
// Pipeline: labelled 2D skeleton sequences -> RecordSequenceIntervals (the
// same LMA features and sliding intervals as EvaluateHandBehaviors) ->
// FlattenInterval -> IntervalClassifier (z-scored; nearest neighbours,
// shrinkage LDA or softmax regression) -> per-interval and per-sequence
// accuracy (EvaluateIntervalClassifier).
//
//   bcm::evaluation::IntervalClassifier::Options o;
//   o.method = bcm::evaluation::IntervalClassifierMethod::kShrinkageLda;
//   auto e = bcm::perception::EvaluateIntervalClassifier(train, test, {}, o);
//   std::cout << e.scores.accuracy;
//
// Vectors. An interval becomes one vector of 22 x num_samples values
// (feature-major: feature 0's samples, then feature 1's, ...) with a mask of
// the present ones. Each dimension is z-scored with the mean and standard
// deviation of its present training values; a missing value (a derivative
// at the start of a sequence, a keypoint out of view) is then set to 0, the
// training mean, so it moves no class score (never computed from a raw
// zero). A dimension without any present training value, or with zero
// spread, is left out.
#ifndef BCM_EVALUATION_HAND_HAND_REFERENCE_CLASSIFIERS_H_
#define BCM_EVALUATION_HAND_HAND_REFERENCE_CLASSIFIERS_H_

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "bcm/evaluation/hand/hand_evaluation.h"
#include "bcm/perception/hand/lma_features.h"

namespace bcm::evaluation {

// One interval as a vector; present[d] false = value[d] is missing (and 0).
struct IntervalVector {
  Eigen::VectorXd value;
  std::vector<bool> present;
};

// The interval's 22 features' samples, feature-major. Throws InputError if
// a present feature's vector does not have num_samples values.
IntervalVector FlattenInterval(const perception::LmaInterval& interval, int num_samples);

enum class IntervalClassifierMethod : int {
  kNearestNeighbour = 0,  // k nearest training vectors (Euclidean), majority vote
  kShrinkageLda = 1,      // Gaussian classes, one pooled covariance shrunk to its mean variance
  kSoftmax = 2,           // multinomial logistic regression, L2, batch gradient descent
};
std::string_view ToString(IntervalClassifierMethod m);
// "knn", "lda", "softmax"; throws InputError for another name, listing them.
IntervalClassifierMethod IntervalClassifierMethodFromString(std::string_view name);

class IntervalClassifier {
 public:
  struct Options {
    IntervalClassifierMethod method = IntervalClassifierMethod::kNearestNeighbour;
    int k = 1;               // kNearestNeighbour: >= 1; ties go to the nearer neighbour's class
    double shrinkage = 0.1;  // kShrinkageLda: (1 - s) S + s (tr S / D) I, s in [0, 1]
    double l2 = 0.01;        // kSoftmax: weight decay (not on the bias); finite, >= 0
    int iterations = 3000;   // kSoftmax: full-batch gradient steps; >= 1
    double step = 0.5;       // kSoftmax: gradient step; finite, > 0
    bool IsValid(std::string* why) const;
  };

  IntervalClassifier();
  // Throws std::invalid_argument on invalid options.
  explicit IntervalClassifier(const Options& options);

  // Learns from vectors of one length with labels in [0, num_classes).
  // Throws InputError (the classifier unchanged) if x is empty, the sizes of
  // x and labels differ, a vector's length or mask differs from the first's,
  // a present value is not finite, a label is outside [0, num_classes),
  // num_classes < 2, or no dimension has a spread.
  void Fit(const std::vector<IntervalVector>& x, const std::vector<int>& labels, int num_classes);
  // The class of one vector. Throws std::logic_error before Fit; InputError
  // if its length differs from the training vectors' or a present value is
  // not finite.
  [[nodiscard]] int Predict(const IntervalVector& x) const;

  bool fitted() const { return num_classes_ > 0; }
  // Dimensions used (present in training and with a spread).
  std::size_t dimensions_used() const { return static_cast<std::size_t>(dims_.size()); }
  const Options& options() const { return options_; }

 private:
  Eigen::VectorXd Standardise(const IntervalVector& x) const;

  Options options_;
  int num_classes_ = 0;
  std::size_t input_size_ = 0;
  std::vector<int> dims_;  // input dimensions kept
  Eigen::VectorXd mean_, sd_;
  std::vector<Eigen::VectorXd> train_;  // kNearestNeighbour
  std::vector<int> train_labels_;
  Eigen::MatrixXd weights_;  // kShrinkageLda / kSoftmax: num_classes x (dims + 1), last column bias
};

struct IntervalClassifierEvaluation {
  std::vector<std::string> labels;  // sorted training labels
  PredictionTally scores;           // per interval and per sequence (no unidentified)
  std::size_t train_intervals = 0;
  std::size_t dimensions_used = 0;
};

// Trains on every recorded training interval, classifies every recorded
// test interval (the protocol of EvaluateHandBehaviors: same features, same
// intervals, same vote). Throws std::invalid_argument for invalid options;
// InputError if train or test is empty, a test label was not trained, fewer
// than 2 labels are trained, or no training interval could be recorded.
[[nodiscard]] IntervalClassifierEvaluation EvaluateIntervalClassifier(
    const std::vector<LabelledSkeletonSequence>& train,
    const std::vector<LabelledSkeletonSequence>& test,
    const HandEvaluationOptions& features,
    const IntervalClassifier::Options& classifier);

}  // namespace bcm::evaluation

#endif  // BCM_EVALUATION_HAND_HAND_REFERENCE_CLASSIFIERS_H_
