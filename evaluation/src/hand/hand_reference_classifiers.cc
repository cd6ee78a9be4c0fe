#include "bcm/evaluation/hand/hand_reference_classifiers.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <Eigen/Cholesky>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"

namespace bcm::evaluation {

IntervalVector FlattenInterval(const perception::LmaInterval& interval, int num_samples) {
  if (num_samples < 1) {
    throw InputError("FlattenInterval: num_samples = " + std::to_string(num_samples) +
                     " must be >= 1");
  }
  IntervalVector v;
  v.value = Eigen::VectorXd::Zero(perception::kNumLmaFeatures * num_samples);
  v.present.assign(v.value.size(), false);
  for (int f = 0; f < perception::kNumLmaFeatures; ++f) {
    const auto& values = interval.values[f];
    if (!values) continue;
    if (values->size() != num_samples) {
      throw InputError(
          "FlattenInterval: feature " + std::string(ToString(perception::LmaFeature(f))) + " has " +
          std::to_string(values->size()) + " samples, expected " + std::to_string(num_samples));
    }
    for (int i = 0; i < num_samples; ++i) {
      v.value(f * num_samples + i) = (*values)(i);
      v.present[f * num_samples + i] = true;
    }
  }
  return v;
}

std::string_view ToString(IntervalClassifierMethod m) {
  switch (m) {
    case IntervalClassifierMethod::kNearestNeighbour:
      return "knn";
    case IntervalClassifierMethod::kShrinkageLda:
      return "lda";
    case IntervalClassifierMethod::kSoftmax:
      return "softmax";
  }
  return "unknown";
}

IntervalClassifierMethod IntervalClassifierMethodFromString(std::string_view name) {
  for (auto m : {IntervalClassifierMethod::kNearestNeighbour,
                 IntervalClassifierMethod::kShrinkageLda,
                 IntervalClassifierMethod::kSoftmax}) {
    if (name == ToString(m)) return m;
  }
  throw InputError("unknown interval classifier '" + std::string(name) +
                   "' (known: knn, lda, softmax)");
}

bool IntervalClassifier::Options::IsValid(std::string* why) const {
  return OptionCheck(why, {"", " = "})
      .AtLeast("k", k, 1)
      .InRange("shrinkage", shrinkage, 0.0, 1.0, "[0, 1]")
      .NonNegative("l2", l2)
      .AtLeast("iterations", iterations, 1)
      .Positive("step", step)
      .ok();
}

IntervalClassifier::IntervalClassifier() : IntervalClassifier(Options{}) {}

IntervalClassifier::IntervalClassifier(const Options& options) : options_(options) {
  ThrowIfInvalid<std::invalid_argument>(options_, "IntervalClassifier::Options: ");
}

namespace {

void CheckFinite(const IntervalVector& x, const std::string& where) {
  if (x.present.size() != static_cast<std::size_t>(x.value.size())) {
    throw InputError(where + ": mask of " + std::to_string(x.present.size()) + " entries for " +
                     std::to_string(x.value.size()) + " values");
  }
  for (Eigen::Index d = 0; d < x.value.size(); ++d) {
    if (x.present[d] && !std::isfinite(x.value(d))) {
      throw InputError(where + ": value " + std::to_string(d) + " is not finite");
    }
  }
}

// The training set's checks; returns the length of its vectors.
std::size_t CheckTrainingSet(const std::vector<IntervalVector>& x,
                             const std::vector<int>& labels,
                             int num_classes) {
  if (x.empty()) throw InputError("IntervalClassifier::Fit: no training vector");
  if (x.size() != labels.size()) {
    throw InputError("IntervalClassifier::Fit: " + std::to_string(x.size()) + " vectors but " +
                     std::to_string(labels.size()) + " labels");
  }
  if (num_classes < 2) {
    throw InputError("IntervalClassifier::Fit: num_classes = " + std::to_string(num_classes) +
                     " must be >= 2");
  }
  const std::size_t n_in = static_cast<std::size_t>(x[0].value.size());
  for (std::size_t j = 0; j < x.size(); ++j) {
    const std::string where = "IntervalClassifier::Fit: vector " + std::to_string(j);
    if (static_cast<std::size_t>(x[j].value.size()) != n_in) {
      throw InputError(where + " has " + std::to_string(x[j].value.size()) + " values, the first " +
                       std::to_string(n_in));
    }
    CheckFinite(x[j], where);
    if (labels[j] < 0 || labels[j] >= num_classes) {
      throw InputError(where + ": label " + std::to_string(labels[j]) + " outside [0, " +
                       std::to_string(num_classes) + ")");
    }
  }
  return n_in;
}

// The dimensions with a spread over the present training values, with
// their mean and standard deviation.
struct Standardisation {
  std::vector<int> dims;
  std::vector<double> mean, sd;
};

Standardisation SpreadOfDimensions(const std::vector<IntervalVector>& x, std::size_t n_in) {
  Standardisation out;
  for (std::size_t d = 0; d < n_in; ++d) {
    double sum = 0.0, sum2 = 0.0;
    std::size_t n = 0;
    for (const auto& v : x) {
      if (!v.present[d]) continue;
      sum += v.value(d);
      ++n;
    }
    if (n == 0) continue;
    const double m = sum / n;
    for (const auto& v : x) {
      if (v.present[d]) sum2 += (v.value(d) - m) * (v.value(d) - m);
    }
    const double s = std::sqrt(sum2 / n);
    if (!(s > 0.0)) continue;
    out.dims.push_back(static_cast<int>(d));
    out.mean.push_back(m);
    out.sd.push_back(s);
  }
  if (out.dims.empty()) throw InputError("IntervalClassifier::Fit: no dimension has a spread");
  return out;
}

// Linear discriminant weights (num_classes x (D + 1), the bias last) of the
// standardised vectors z with a pooled covariance shrunk towards its mean
// variance; equal class priors, and a class without training vectors never
// wins.
Eigen::MatrixXd FitShrinkageLda(const std::vector<Eigen::VectorXd>& z,
                                const std::vector<int>& labels,
                                int num_classes,
                                int D,
                                double shrinkage) {
  std::vector<Eigen::VectorXd> means(num_classes, Eigen::VectorXd::Zero(D));
  std::vector<std::size_t> count(num_classes, 0);
  for (std::size_t j = 0; j < z.size(); ++j) {
    means[labels[j]] += z[j];
    ++count[labels[j]];
  }
  for (int c = 0; c < num_classes; ++c) {
    if (count[c] > 0) means[c] /= static_cast<double>(count[c]);
  }
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(D, D);
  for (std::size_t j = 0; j < z.size(); ++j) {
    const Eigen::VectorXd e = z[j] - means[labels[j]];
    S.noalias() += e * e.transpose();
  }
  S /= static_cast<double>(z.size());
  const double mean_variance = S.trace() / D;
  const Eigen::MatrixXd shrunk =
      (1.0 - shrinkage) * S + shrinkage * mean_variance * Eigen::MatrixXd::Identity(D, D);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(shrunk);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0.0)) {
    throw InputError("IntervalClassifier::Fit: the pooled covariance is singular (shrinkage " +
                     std::to_string(shrinkage) + "); raise the shrinkage");
  }
  Eigen::MatrixXd weights = Eigen::MatrixXd::Zero(num_classes, D + 1);
  for (int c = 0; c < num_classes; ++c) {
    if (count[c] == 0) {
      weights(c, D) = -std::numeric_limits<double>::infinity();
      continue;
    }
    const Eigen::VectorXd w = ldlt.solve(means[c]);
    weights.row(c).head(D) = w.transpose();
    weights(c, D) = -0.5 * w.dot(means[c]);
  }
  return weights;
}

// Multinomial logistic regression weights (num_classes x (D + 1), the bias
// last) by full-batch gradient descent, L2 on the weights but not the bias.
Eigen::MatrixXd FitSoftmax(const std::vector<Eigen::VectorXd>& z,
                           const std::vector<int>& labels,
                           int num_classes,
                           int D,
                           const IntervalClassifier::Options& options) {
  Eigen::MatrixXd X(static_cast<Eigen::Index>(z.size()), D + 1);
  for (std::size_t j = 0; j < z.size(); ++j) {
    X.row(j).head(D) = z[j].transpose();
    X(j, D) = 1.0;
  }
  Eigen::MatrixXd Y = Eigen::MatrixXd::Zero(X.rows(), num_classes);
  for (std::size_t j = 0; j < z.size(); ++j) Y(j, labels[j]) = 1.0;
  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(num_classes, D + 1);
  for (int it = 0; it < options.iterations; ++it) {
    Eigen::MatrixXd P = X * W.transpose();  // n x C scores
    for (Eigen::Index j = 0; j < P.rows(); ++j) {
      P.row(j).array() -= P.row(j).maxCoeff();
      P.row(j) = P.row(j).array().exp().matrix();
      P.row(j) /= P.row(j).sum();
    }
    Eigen::MatrixXd G = (P - Y).transpose() * X / static_cast<double>(X.rows());
    G.leftCols(D) += options.l2 * W.leftCols(D);
    W -= options.step * G;
  }
  return W;
}

}  // namespace

void IntervalClassifier::Fit(const std::vector<IntervalVector>& x,
                             const std::vector<int>& labels,
                             int num_classes) {
  const std::size_t n_in = CheckTrainingSet(x, labels, num_classes);
  Standardisation st = SpreadOfDimensions(x, n_in);

  IntervalClassifier next(options_);
  next.num_classes_ = num_classes;
  next.input_size_ = n_in;
  next.dims_ = st.dims;
  next.mean_ = Eigen::Map<Eigen::VectorXd>(st.mean.data(), st.mean.size());
  next.sd_ = Eigen::Map<Eigen::VectorXd>(st.sd.data(), st.sd.size());
  const int D = static_cast<int>(st.dims.size());
  std::vector<Eigen::VectorXd> z;
  z.reserve(x.size());
  for (const auto& v : x) z.push_back(next.Standardise(v));

  switch (options_.method) {
    case IntervalClassifierMethod::kNearestNeighbour:
      next.train_ = std::move(z);
      next.train_labels_ = labels;
      break;
    case IntervalClassifierMethod::kShrinkageLda:
      next.weights_ = FitShrinkageLda(z, labels, num_classes, D, options_.shrinkage);
      break;
    case IntervalClassifierMethod::kSoftmax:
      next.weights_ = FitSoftmax(z, labels, num_classes, D, options_);
      break;
  }
  *this = std::move(next);
}

Eigen::VectorXd IntervalClassifier::Standardise(const IntervalVector& x) const {
  Eigen::VectorXd z(static_cast<Eigen::Index>(dims_.size()));
  for (std::size_t i = 0; i < dims_.size(); ++i) {
    const int d = dims_[i];
    z(i) = x.present[d] ? (x.value(d) - mean_(i)) / sd_(i) : 0.0;
  }
  return z;
}

int IntervalClassifier::Predict(const IntervalVector& x) const {
  if (!fitted()) throw std::logic_error("IntervalClassifier::Predict before Fit");
  if (static_cast<std::size_t>(x.value.size()) != input_size_) {
    throw InputError("IntervalClassifier::Predict: " + std::to_string(x.value.size()) +
                     " values, trained on " + std::to_string(input_size_));
  }
  CheckFinite(x, "IntervalClassifier::Predict");
  const Eigen::VectorXd z = Standardise(x);
  if (options_.method == IntervalClassifierMethod::kNearestNeighbour) {
    std::vector<std::pair<double, std::size_t>> d(train_.size());
    for (std::size_t j = 0; j < train_.size(); ++j) d[j] = {(z - train_[j]).squaredNorm(), j};
    const std::size_t k = std::min<std::size_t>(options_.k, d.size());
    std::partial_sort(d.begin(), d.begin() + k, d.end());
    std::vector<int> votes(num_classes_, 0);
    std::vector<std::size_t> first(num_classes_, k);  // rank of each class's nearest
    for (std::size_t r = 0; r < k; ++r) {
      const int c = train_labels_[d[r].second];
      ++votes[c];
      first[c] = std::min(first[c], r);
    }
    int best = -1;
    for (int c = 0; c < num_classes_; ++c) {
      if (votes[c] == 0) continue;
      if (best < 0 || votes[c] > votes[best] ||
          (votes[c] == votes[best] && first[c] < first[best])) {
        best = c;
      }
    }
    return best;
  }
  const Eigen::Index D = z.size();
  Eigen::VectorXd score = weights_.leftCols(D) * z + weights_.col(D);
  Eigen::Index best = 0;
  score.maxCoeff(&best);
  return static_cast<int>(best);
}

IntervalClassifierEvaluation EvaluateIntervalClassifier(
    const std::vector<LabelledSkeletonSequence>& train,
    const std::vector<LabelledSkeletonSequence>& test,
    const HandEvaluationOptions& features,
    const IntervalClassifier::Options& classifier) {
  { ThrowIfInvalid<std::invalid_argument>(features, "EvaluateIntervalClassifier: options: "); }
  IntervalClassifier model(classifier);  // validates
  if (train.empty()) throw InputError("EvaluateIntervalClassifier: no training sequence");
  if (test.empty()) throw InputError("EvaluateIntervalClassifier: no test sequence");
  IntervalClassifierEvaluation e;
  std::map<std::string, int> index;
  for (const auto& s : train) index.emplace(s.label, 0);
  for (const auto& [label, i] : index) e.labels.push_back(label);
  for (std::size_t i = 0; i < e.labels.size(); ++i) index[e.labels[i]] = static_cast<int>(i);
  if (e.labels.size() < 2) {
    throw InputError("EvaluateIntervalClassifier: " + std::to_string(e.labels.size()) +
                     " trained label(s); at least 2 are needed");
  }
  for (const auto& s : test) {
    if (!index.count(s.label)) {
      throw InputError("EvaluateIntervalClassifier: test sequence '" + s.name + "' has label '" +
                       s.label + "', which no training sequence has");
    }
  }
  const int n = features.intervals.num_samples;
  std::vector<IntervalVector> x;
  std::vector<int> y;
  std::size_t not_recorded = 0;
  for (const auto& s : train) {
    for (const auto& in : RecordSequenceIntervals(s,
                                                  features.features,
                                                  features.intervals,
                                                  "EvaluateIntervalClassifier: training",
                                                  &not_recorded)) {
      x.push_back(FlattenInterval(in, n));
      y.push_back(index[s.label]);
    }
  }
  if (x.empty()) {
    throw InputError("EvaluateIntervalClassifier: no interval could be recorded from the " +
                     std::to_string(train.size()) + " training sequences");
  }
  e.train_intervals = x.size();
  model.Fit(x, y, static_cast<int>(e.labels.size()));
  e.dimensions_used = model.dimensions_used();
  std::vector<std::vector<int>> predicted(test.size());
  std::vector<int> truth(test.size());
  for (std::size_t s = 0; s < test.size(); ++s) {
    truth[s] = index[test[s].label];
    for (const auto& in : RecordSequenceIntervals(test[s],
                                                  features.features,
                                                  features.intervals,
                                                  "EvaluateIntervalClassifier: test",
                                                  &not_recorded)) {
      predicted[s].push_back(model.Predict(FlattenInterval(in, n)));
    }
  }
  e.scores = TallyPredictions(predicted, truth, e.labels.size());
  return e;
}

}  // namespace bcm::evaluation
