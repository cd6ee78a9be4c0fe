#include "bcm/perception/hand/hand_similarity.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"

namespace bcm::perception {

bool HandSimilarity::Options::IsValid(std::string* why) const {
  return OptionCheck(why, {"", " = "}).Positive("slope", slope).NonNegative("offset", offset).ok();
}

HandSimilarity::HandSimilarity() : HandSimilarity(Options{}) {}

HandSimilarity::HandSimilarity(const Options& options) : options_(options) {
  ThrowIfInvalid<std::invalid_argument>(options_, "HandSimilarity::Options: ");
}

double HandSimilarity::FromDistance(double distance) const {
  if (!(distance >= 0.0)) {
    std::ostringstream out;
    out << "HandSimilarity::FromDistance: distance " << distance << " must be >= 0";
    throw InputError(out.str());
  }
  const double z = options_.slope * (distance - options_.offset);
  // 1 / (1 + e^z) without overflow: for z > 0 use e^-z / (1 + e^-z).
  if (z > 0.0) {
    const double e = std::exp(-z);
    return e / (1.0 + e);
  }
  return 1.0 / (1.0 + std::exp(z));
}

FeatureDistances HandSimilarity::Distances(const LmaInterval& a, const LmaInterval& b) {
  FeatureDistances d{};
  for (int f = 0; f < kNumLmaFeatures; ++f) {
    if (!a.values[f] || !b.values[f]) continue;
    const Eigen::VectorXd& va = *a.values[f];
    const Eigen::VectorXd& vb = *b.values[f];
    if (va.size() != vb.size()) {
      std::ostringstream out;
      out << "HandSimilarity::Compare: feature " << ToString(static_cast<LmaFeature>(f)) << " has "
          << va.size() << " samples in one interval and " << vb.size()
          << " in the other (must match)";
      throw InputError(out.str());
    }
    const double x = (va - vb).norm();
    if (!std::isfinite(x)) {
      std::ostringstream out;
      out << "HandSimilarity::Compare: feature " << ToString(static_cast<LmaFeature>(f))
          << " holds a non-finite value (distance " << x << ")";
      throw InputError(out.str());
    }
    d[f] = x;
  }
  return d;
}

FeatureSimilarities HandSimilarity::Compare(const LmaInterval& a, const LmaInterval& b) const {
  FeatureSimilarities h{};
  const FeatureDistances d = Distances(a, b);
  for (int f = 0; f < kNumLmaFeatures; ++f) {
    if (d[f]) h[f] = FromDistance(*d[f]);
  }
  return h;
}

FeatureSimilarities HandSimilarity::Compare(const LmaInterval& a,
                                            const LmaInterval& b,
                                            const FeatureScales& scales) const {
  ValidateFeatureScales(scales, "HandSimilarity::Compare");
  FeatureSimilarities h{};
  const FeatureDistances d = Distances(a, b);
  for (int f = 0; f < kNumLmaFeatures; ++f) {
    if (d[f]) h[f] = FromDistance(*d[f] / scales[f]);
  }
  return h;
}

FeatureScales UnitFeatureScales() {
  FeatureScales s;
  s.fill(1.0);
  return s;
}

void ValidateFeatureScales(const FeatureScales& scales, const std::string& where) {
  for (int f = 0; f < kNumLmaFeatures; ++f) {
    if (!std::isfinite(scales[f]) || !(scales[f] > 0.0)) {
      std::ostringstream out;
      out << where << ": scale of " << ToString(static_cast<LmaFeature>(f)) << " = " << scales[f]
          << " must be finite and > 0";
      throw InputError(out.str());
    }
  }
}

void DensityLearner::AddPair(const FeatureSimilarities& h, bool same) {
  for (int f = 0; f < kNumLmaFeatures; ++f) {
    if (h[f] && !(*h[f] >= 0.0 && *h[f] <= 1.0)) {
      std::ostringstream out;
      out << "DensityLearner::AddPair: similarity of " << ToString(static_cast<LmaFeature>(f))
          << " = " << *h[f] << " must be in [0, 1]";
      throw InputError(out.str());
    }
  }
  h_.push_back(h);
  same_.push_back(same);
}

DensityLearner::Summary DensityLearner::Learn() const {
  Summary s;
  s.pairs = same_.size();
  for (bool b : same_) s.same_pairs += b ? 1 : 0;
  if (s.same_pairs == 0 || s.same_pairs == s.pairs) {
    throw InputError("DensityLearner::Learn: " + std::to_string(s.same_pairs) + " 'same' and " +
                     std::to_string(s.pairs - s.same_pairs) +
                     " 'different' pairs; F-scores need at least one of each");
  }
  for (int f = 0; f < kNumLmaFeatures; ++f) {
    FeatureReport& r = s.features[f];
    std::vector<std::pair<double, bool>> v;
    v.reserve(h_.size());
    for (std::size_t i = 0; i < h_.size(); ++i) {
      if (h_[i][f]) {
        v.emplace_back(*h_[i][f], same_[i]);
      } else {
        ++r.missing;
      }
    }
    r.pairs = v.size();
    for (const auto& p : v) r.same_pairs += p.second ? 1 : 0;
    if (r.same_pairs == 0) continue;  // F = 0: the feature never recognised a "same" pair
    // 2 p / (1 + p) written as the F of tp = same, fp = different, fn = 0,
    // so that a feature no better than chance compares equal to it.
    r.chance_fscore = 2.0 * r.same_pairs / (2.0 * r.same_pairs + (r.pairs - r.same_pairs));
    std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    std::size_t tp = 0, fp = 0;
    double best_f = -1.0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      (v[i].second ? tp : fp) += 1;
      // Only between distinct values: the threshold includes all ties.
      if (i + 1 < v.size() && v[i + 1].first == v[i].first) continue;
      const double fscore = 2.0 * tp / (2.0 * tp + fp + (r.same_pairs - tp));
      if (fscore > best_f) {
        best_f = fscore;
        r.threshold = v[i].first;
        r.precision = static_cast<double>(tp) / (tp + fp);
        r.recall = static_cast<double>(tp) / r.same_pairs;
        r.fscore = fscore;
      }
    }
  }
  return s;
}

std::array<double, kNumLmaFeatures> DensityLearner::Summary::Densities() const {
  std::array<double, kNumLmaFeatures> d{};
  for (int f = 0; f < kNumLmaFeatures; ++f) d[f] = features[f].fscore;
  return d;
}

std::array<double, kNumLmaFeatures> DensityLearner::Summary::ChanceCorrectedDensities() const {
  std::array<double, kNumLmaFeatures> d{};
  for (int f = 0; f < kNumLmaFeatures; ++f) {
    const FeatureReport& r = features[f];
    d[f] =
        r.fscore > r.chance_fscore ? (r.fscore - r.chance_fscore) / (1.0 - r.chance_fscore) : 0.0;
  }
  return d;
}

std::array<double, kNumLmaFeatures> DensityLearner::Summary::Thresholds() const {
  std::array<double, kNumLmaFeatures> d{};
  for (int f = 0; f < kNumLmaFeatures; ++f) d[f] = features[f].threshold;
  return d;
}

std::string DensityLearner::Summary::BriefReport() const {
  std::ostringstream out;
  out << "density learning: " << pairs << " pairs (" << same_pairs << " same)\n";
  out << std::fixed << std::setprecision(3);
  for (int f = 0; f < kNumLmaFeatures; ++f) {
    const FeatureReport& r = features[f];
    out << std::left << std::setw(30) << ToString(static_cast<LmaFeature>(f)) << " threshold "
        << r.threshold << " precision " << r.precision << " recall " << r.recall << " F "
        << r.fscore << " pairs " << r.pairs << " missing " << r.missing << "\n";
  }
  return out.str();
}

namespace {

// The present series of feature f as rows of a matrix (all must have one
// length and finite values), with the index of each row's interval.
struct FeatureRows {
  Eigen::MatrixXd rows;  // present intervals x samples
  std::vector<std::size_t> interval;
};

FeatureRows PresentRows(const std::vector<LmaInterval>& intervals,
                        int f,
                        const std::string& where) {
  FeatureRows out;
  Eigen::Index length = -1;
  for (std::size_t i = 0; i < intervals.size(); ++i) {
    const auto& v = intervals[i].values[f];
    if (!v) continue;
    if (length < 0) length = v->size();
    if (v->size() != length || !v->allFinite()) {
      std::ostringstream out_msg;
      out_msg << where << ": feature " << ToString(static_cast<LmaFeature>(f)) << " of interval "
              << i << " has " << v->size() << " samples"
              << (v->allFinite() ? "" : " with a non-finite value")
              << " (the first present one has " << length << "; all must match and be finite)";
      throw InputError(out_msg.str());
    }
    out.interval.push_back(i);
  }
  out.rows.resize(static_cast<Eigen::Index>(out.interval.size()),
                  std::max<Eigen::Index>(length, 0));
  for (std::size_t r = 0; r < out.interval.size(); ++r) {
    out.rows.row(static_cast<Eigen::Index>(r)) = intervals[out.interval[r]].values[f]->transpose();
  }
  return out;
}

void RequireSameSizes(std::size_t n,
                      std::size_t labels,
                      std::size_t other,
                      const char* other_name,
                      const std::string& where) {
  if (labels != n || other != n) {
    std::ostringstream out;
    out << where << ": " << n << " intervals, " << labels << " labels and " << other << " "
        << other_name << " (must be equal)";
    throw InputError(out.str());
  }
}

}  // namespace

WithinClassScales LearnWithinClassScales(const std::vector<LmaInterval>& intervals,
                                         const std::vector<int>& labels,
                                         const std::vector<int>& sequences,
                                         double multiplier,
                                         double offset) {
  const std::string where = "LearnWithinClassScales";
  RequireSameSizes(intervals.size(), labels.size(), sequences.size(), "sequences", where);
  if (!std::isfinite(multiplier) || !(multiplier > 0.0)) {
    std::ostringstream out;
    out << where << ": multiplier = " << multiplier << " must be finite and > 0";
    throw InputError(out.str());
  }
  if (!std::isfinite(offset) || !(offset > 0.0)) {
    std::ostringstream out;
    out << where << ": offset = " << offset
        << " must be finite and > 0 (the similarity offset of (13))";
    throw InputError(out.str());
  }
  WithinClassScales result;
  std::vector<FeatureRows> rows;
  rows.reserve(kNumLmaFeatures);
  for (int f = 0; f < kNumLmaFeatures; ++f) rows.push_back(PresentRows(intervals, f, where));
  std::vector<double> d;
  for (int f = 0; f < kNumLmaFeatures; ++f) {
    const FeatureRows& fr = rows[f];
    d.clear();
    for (std::size_t a = 0; a < fr.interval.size(); ++a) {
      const std::size_t i = fr.interval[a];
      for (std::size_t b = a + 1; b < fr.interval.size(); ++b) {
        const std::size_t j = fr.interval[b];
        if (labels[i] != labels[j] || sequences[i] == sequences[j]) continue;
        d.push_back(
            (fr.rows.row(static_cast<Eigen::Index>(a)) - fr.rows.row(static_cast<Eigen::Index>(b)))
                .norm());
      }
    }
    result.pairs[f] = d.size();
    if (d.empty()) {
      result.kept_at_one.push_back(static_cast<LmaFeature>(f));
      continue;
    }
    // The lower median for an even count (a value that occurs).
    const std::size_t k = (d.size() - 1) / 2;
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
    if (!(d[k] > 0.0)) {
      result.kept_at_one.push_back(static_cast<LmaFeature>(f));
      continue;
    }
    result.scales[f] = multiplier * d[k] / offset;
  }
  return result;
}

std::string WithinClassScales::BriefReport() const {
  std::ostringstream out;
  out << "within-class scales (" << kept_at_one.size() << " kept at 1):";
  out << std::setprecision(4);
  for (int f = 0; f < kNumLmaFeatures; ++f) {
    out << " " << ToString(static_cast<LmaFeature>(f)) << "=" << scales[f] << " (" << pairs[f]
        << " pairs)";
  }
  return out.str();
}

LosoDensities LearnLosoDensities(const std::vector<LmaInterval>& intervals,
                                 const std::vector<int>& labels,
                                 const std::vector<int>& groups) {
  const std::string where = "LearnLosoDensities";
  RequireSameSizes(intervals.size(), labels.size(), groups.size(), "groups", where);
  std::vector<int> distinct_labels(labels.begin(), labels.end());
  std::sort(distinct_labels.begin(), distinct_labels.end());
  distinct_labels.erase(std::unique(distinct_labels.begin(), distinct_labels.end()),
                        distinct_labels.end());
  std::vector<int> distinct_groups(groups.begin(), groups.end());
  std::sort(distinct_groups.begin(), distinct_groups.end());
  distinct_groups.erase(std::unique(distinct_groups.begin(), distinct_groups.end()),
                        distinct_groups.end());
  if (distinct_labels.size() < 2 || distinct_groups.size() < 2) {
    std::ostringstream out;
    out << where << ": " << distinct_labels.size() << " label(s) and " << distinct_groups.size()
        << " group(s); leave-one-group-out needs at least 2 of each";
    throw InputError(out.str());
  }
  LosoDensities result;
  result.labels = distinct_labels.size();
  result.groups = distinct_groups.size();
  result.chance = 1.0 / static_cast<double>(result.labels);
  for (int f = 0; f < kNumLmaFeatures; ++f) {
    const FeatureRows fr = PresentRows(intervals, f, where);
    const Eigen::Index n = static_cast<Eigen::Index>(fr.interval.size());
    std::size_t correct = 0, evaluated = 0;
    for (Eigen::Index a = 0; a < n; ++a) {
      const std::size_t i = fr.interval[static_cast<std::size_t>(a)];
      double best = std::numeric_limits<double>::infinity();
      std::size_t nearest = 0;
      bool found = false;
      for (Eigen::Index b = 0; b < n; ++b) {
        const std::size_t j = fr.interval[static_cast<std::size_t>(b)];
        if (groups[j] == groups[i]) continue;
        const double d2 = (fr.rows.row(a) - fr.rows.row(b)).squaredNorm();
        if (d2 < best) {  // ties: the first in order
          best = d2;
          nearest = j;
          found = true;
        }
      }
      if (!found) continue;
      ++evaluated;
      if (labels[nearest] == labels[i]) ++correct;
    }
    result.evaluated[f] = evaluated;
    if (evaluated == 0) continue;
    result.accuracy[f] = static_cast<double>(correct) / static_cast<double>(evaluated);
    result.density[f] = result.accuracy[f] > result.chance
                            ? (result.accuracy[f] - result.chance) / (1.0 - result.chance)
                            : 0.0;
  }
  return result;
}

std::string LosoDensities::BriefReport() const {
  std::ostringstream out;
  out << "leave-one-group-out densities: " << groups << " groups, " << labels << " labels (chance "
      << std::fixed << std::setprecision(3) << chance << ")\n";
  for (int f = 0; f < kNumLmaFeatures; ++f) {
    out << std::left << std::setw(30) << ToString(static_cast<LmaFeature>(f)) << " accuracy "
        << accuracy[f] << " density " << density[f] << " evaluated " << evaluated[f] << "\n";
  }
  return out.str();
}

}  // namespace bcm::perception
