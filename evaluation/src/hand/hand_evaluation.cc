#include "bcm/evaluation/hand/hand_evaluation.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"

namespace bcm::evaluation {
namespace {

struct Recorded {
  perception::LmaInterval interval;
  int label = 0;
  std::size_t sequence = 0;
};

bool IsName(const std::string& n) {
  if (n.empty()) return false;
  return std::all_of(n.begin(), n.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
}

}  // namespace

std::vector<perception::LmaInterval> RecordSequenceIntervals(
    const LabelledSkeletonSequence& s,
    const perception::LmaFeatureExtractor::Options& features,
    const perception::IntervalRecorder::Options& intervals,
    const std::string& where,
    std::size_t* not_recorded) {
  std::vector<double> t;
  std::vector<perception::Skeleton2D> sk;
  for (const auto& f : s.frames) {
    t.push_back(f.t_s);
    sk.push_back(f.skeleton);
  }
  std::vector<perception::LmaFrame> frames;
  try {
    frames = ExtractLmaFeatures(t, sk, features);
  } catch (const InputError& e) {
    throw InputError(where + " sequence '" + s.name + "': " + e.what());
  }
  std::vector<perception::LmaInterval> out;
  for (auto& r : perception::IntervalRecorder(intervals).RecordSliding(frames)) {
    if (r.interval && r.interval->NumPresent() > 0) {
      out.push_back(std::move(*r.interval));
    } else if (not_recorded != nullptr) {
      ++*not_recorded;
    }
  }
  return out;
}

PredictionTally TallyPredictions(const std::vector<std::vector<int>>& predicted,
                                 const std::vector<int>& truth,
                                 std::size_t num_labels) {
  if (predicted.size() != truth.size()) {
    throw InputError("TallyPredictions: " + std::to_string(predicted.size()) +
                     " sequences of predictions but " + std::to_string(truth.size()) + " truths");
  }
  const auto in_range = [num_labels](int i) {
    return i >= 0 && static_cast<std::size_t>(i) < num_labels;
  };
  PredictionTally t;
  t.confusion.assign(num_labels, std::vector<std::size_t>(num_labels, 0));
  t.unidentified.assign(num_labels, 0);
  for (std::size_t s = 0; s < truth.size(); ++s) {
    if (!in_range(truth[s])) {
      throw InputError("TallyPredictions: sequence " + std::to_string(s) + ": true label " +
                       std::to_string(truth[s]) + " outside [0, " + std::to_string(num_labels) +
                       ")");
    }
    std::vector<std::size_t> votes(num_labels, 0);
    for (int p : predicted[s]) {
      ++t.intervals;
      if (p == -1) {
        ++t.unidentified[truth[s]];
        continue;
      }
      if (!in_range(p)) {
        throw InputError("TallyPredictions: sequence " + std::to_string(s) + ": prediction " +
                         std::to_string(p) + " outside [0, " + std::to_string(num_labels) +
                         ") and not -1");
      }
      ++t.confusion[truth[s]][p];
      ++votes[p];
      if (p == truth[s]) ++t.correct;
    }
    ++t.sequences;
    const auto best = std::max_element(votes.begin(), votes.end());
    if (best != votes.end() && *best > 0 && best - votes.begin() == truth[s]) ++t.sequences_correct;
  }
  t.accuracy = t.intervals ? static_cast<double>(t.correct) / t.intervals : 0.0;
  t.sequence_accuracy = t.sequences ? static_cast<double>(t.sequences_correct) / t.sequences : 0.0;
  return t;
}

HandEvaluationOptions HandEvaluationOptions::LosoDesign() {
  HandEvaluationOptions o;
  o.scale_method = HandScaleMethod::kWithinClass;
  o.scale_multiplier = 1.5;
  o.density_method = HandDensityMethod::kLoso;
  o.density_sum = 2.0;
  o.library.adaptive_scale_multiplier = 2.0;
  o.library_speeds = {0.8, 1.25};
  return o;
}

bool HandEvaluationOptions::IsValid(std::string* why) const {
  OptionCheck check(why, {"", " = "});
  check.Nested(features, "features.").Nested(intervals, "intervals.").Nested(library, "library.");
  check.Rule(library.num_samples == intervals.num_samples,
             "library.num_samples",
             library.num_samples,
             "must equal intervals.num_samples = " + FormatNumber(intervals.num_samples));
  check.AtLeast("max_pairs", max_pairs, std::size_t{2});
  check.Rule(scale_method == HandScaleMethod::kPairQuantile ||
                 scale_method == HandScaleMethod::kWithinClass,
             "scale_method",
             static_cast<int>(scale_method),
             "is not a HandScaleMethod");
  check.Positive("scale_multiplier", scale_multiplier);
  check.Rule(scale_method != HandScaleMethod::kWithinClass || library.similarity.offset > 0.0,
             "library.similarity.offset",
             library.similarity.offset,
             "must be > 0 with scale_method within-class (the scale maps the spread to it)");
  check.Rule(
      density_method == HandDensityMethod::kFScore || density_method == HandDensityMethod::kLoso,
      "density_method",
      static_cast<int>(density_method),
      "is not a HandDensityMethod");
  check.Rule(scale_quantile == 0.0 || (scale_quantile > 0.0 && scale_quantile <= 1.0),
             "scale_quantile",
             scale_quantile,
             "must be 0 or in (0, 1]");
  check.Rule(density_sum == 0.0 || (std::isfinite(density_sum) && density_sum > 0.0 &&
                                    density_sum <= perception::kNumLmaFeatures),
             "density_sum",
             density_sum,
             "must be 0 or in (0, " + FormatNumber(perception::kNumLmaFeatures) + "]");
  if (check.ok()) {
    std::string speeds = "library_speeds holds";
    for (double v : library_speeds) speeds += " " + FormatNumber(v);
    check.Require(
        std::none_of(library_speeds.begin(),
                     library_speeds.end(),
                     [](double v) { return !std::isfinite(v) || !(v > 0.0) || v == 1.0; }),
        speeds + "; each must be finite, > 0 and != 1");
  }
  check.AtLeast("library_stride", library_stride, 1);
  return check.ok();
}

std::string_view ToString(HandScaleMethod m) {
  switch (m) {
    case HandScaleMethod::kPairQuantile:
      return "pair-quantile";
    case HandScaleMethod::kWithinClass:
      return "within-class";
  }
  BCM_CHECK(false, "HandScaleMethod value " << static_cast<int>(m));
  return "";
}

HandScaleMethod HandScaleMethodFromString(std::string_view name) {
  for (HandScaleMethod m : {HandScaleMethod::kPairQuantile, HandScaleMethod::kWithinClass}) {
    if (ToString(m) == name) return m;
  }
  throw InputError("unknown scale method '" + std::string(name) +
                   "' (known: pair-quantile, within-class)");
}

std::string_view ToString(HandDensityMethod m) {
  switch (m) {
    case HandDensityMethod::kFScore:
      return "fscore";
    case HandDensityMethod::kLoso:
      return "loso";
  }
  BCM_CHECK(false, "HandDensityMethod value " << static_cast<int>(m));
  return "";
}

HandDensityMethod HandDensityMethodFromString(std::string_view name) {
  for (HandDensityMethod m : {HandDensityMethod::kFScore, HandDensityMethod::kLoso}) {
    if (ToString(m) == name) return m;
  }
  throw InputError("unknown density method '" + std::string(name) + "' (known: fscore, loso)");
}

std::vector<LabelledSkeletonSequence> LabelMsrAction3d(const MsrAction3dDataset& data,
                                                       const KinectProjector::Options& projection) {
  const KinectProjector projector(projection);
  std::vector<LabelledSkeletonSequence> out;
  out.reserve(data.sequences.size());
  for (const MsrAction3dSequence& s : data.sequences) {
    LabelledSkeletonSequence l;
    std::ostringstream label;
    label << "a" << std::setw(2) << std::setfill('0') << s.action;
    l.label = label.str();
    l.name = s.name();
    std::ostringstream group;
    group << "s" << std::setw(2) << std::setfill('0') << s.subject;
    l.group = group.str();
    try {
      l.frames = projector.ProjectSequence(s.skeletons);
    } catch (const InputError& e) {
      throw InputError("LabelMsrAction3d: sequence '" + l.name + "': " + e.what());
    }
    out.push_back(std::move(l));
  }
  return out;
}

LabelledSkeletonSequence TimeScaledSequence(const LabelledSkeletonSequence& sequence,
                                            double speed,
                                            double max_gap_s) {
  const std::string where = "TimeScaledSequence('" + sequence.name + "')";
  if (!std::isfinite(speed) || !(speed > 0.0)) {
    throw InputError(where + ": speed = " + std::to_string(speed) + " must be finite and > 0");
  }
  if (!std::isfinite(max_gap_s) || !(max_gap_s > 0.0)) {
    throw InputError(where + ": max_gap_s = " + std::to_string(max_gap_s) +
                     " must be finite and > 0");
  }
  const auto& in = sequence.frames;
  if (in.size() < 2) {
    throw InputError(where + ": " + std::to_string(in.size()) + " frame(s); need at least 2");
  }
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (!std::isfinite(in[i].t_s) || (i > 0 && !(in[i].t_s > in[i - 1].t_s))) {
      std::ostringstream out;
      out << where << ": frame " << i << " has time " << in[i].t_s
          << " s (times must be finite and strictly increasing)";
      throw InputError(out.str());
    }
  }
  constexpr double kSameTime = 1e-9;
  const double t0 = in.front().t_s;
  const double dt = (in.back().t_s - t0) / static_cast<double>(in.size() - 1);
  LabelledSkeletonSequence out = sequence;
  out.frames.clear();
  std::size_t a = 0;  // in[a].t_s <= tau < in[a + 1].t_s
  for (std::size_t k = 0;; ++k) {
    const double tau = t0 + speed * static_cast<double>(k) * dt;
    if (tau > in.back().t_s + kSameTime) break;
    while (a + 1 < in.size() && in[a + 1].t_s <= tau + kSameTime) ++a;
    StampedSkeleton2D frame;
    frame.t_s = t0 + static_cast<double>(k) * dt;
    const StampedSkeleton2D& lo = in[a];
    if (std::abs(tau - lo.t_s) <= kSameTime || a + 1 == in.size()) {
      frame.skeleton = lo.skeleton;
    } else {
      const StampedSkeleton2D& hi = in[a + 1];
      if (hi.t_s - lo.t_s <= max_gap_s) {
        const double w = (tau - lo.t_s) / (hi.t_s - lo.t_s);
        for (int j = 0; j < perception::kNumCoco18; ++j) {
          const perception::Keypoint2D& p = lo.skeleton.keypoints[j];
          const perception::Keypoint2D& q = hi.skeleton.keypoints[j];
          if (!p.IsPresent() || !q.IsPresent()) continue;
          frame.skeleton.keypoints[j].p = (1.0 - w) * p.p + w * q.p;
          frame.skeleton.keypoints[j].confidence = std::min(p.confidence, q.confidence);
        }
      }
    }
    out.frames.push_back(frame);
  }
  return out;
}

std::array<double, perception::kNumLmaFeatures> ScaleDensitiesToSum(
    const std::array<double, perception::kNumLmaFeatures>& densities,
    double sum,
    std::size_t* capped) {
  if (!std::isfinite(sum) || sum <= 0.0) {
    throw InputError("ScaleDensitiesToSum: sum = " + std::to_string(sum) +
                     " must be finite and > 0");
  }
  int nonzero = 0;
  for (int f = 0; f < perception::kNumLmaFeatures; ++f) {
    const double g = densities[f];
    if (!std::isfinite(g) || g < 0.0 || g > 1.0) {
      throw InputError("ScaleDensitiesToSum: density of " +
                       std::string(ToString(static_cast<perception::LmaFeature>(f))) + " = " +
                       std::to_string(g) + " must be in [0, 1]");
    }
    if (g > 0.0) ++nonzero;
  }
  if (sum > nonzero) {
    throw InputError("ScaleDensitiesToSum: sum = " + std::to_string(sum) + " exceeds the " +
                     std::to_string(nonzero) +
                     " nonzero densities (each scaled density is at most 1)");
  }
  // Water-filling: scale the free densities to the sum left by the ones at
  // 1; a density pushed above 1 joins those at 1. At most 22 rounds.
  std::array<bool, perception::kNumLmaFeatures> at_one{};
  std::array<double, perception::kNumLmaFeatures> out{};
  for (;;) {
    double free_sum = 0.0, ones = 0.0;
    for (int f = 0; f < perception::kNumLmaFeatures; ++f) {
      if (at_one[f]) {
        ones += 1.0;
      } else {
        free_sum += densities[f];
      }
    }
    const double factor = free_sum > 0.0 ? (sum - ones) / free_sum : 0.0;
    bool changed = false;
    for (int f = 0; f < perception::kNumLmaFeatures; ++f) {
      if (at_one[f]) {
        out[f] = 1.0;
      } else if (densities[f] * factor > 1.0) {
        at_one[f] = true;
        changed = true;
      } else {
        out[f] = densities[f] * factor;
      }
    }
    if (!changed) break;
  }
  if (capped) *capped = static_cast<std::size_t>(std::count(at_one.begin(), at_one.end(), true));
  return out;
}

namespace {

int LabelIndex(const std::vector<std::string>& labels, const std::string& l) {
  return static_cast<int>(std::lower_bound(labels.begin(), labels.end(), l) - labels.begin());
}

// The sorted distinct training labels; every label must be a name and
// every test label a training label.
std::vector<std::string> CheckedLabels(const std::vector<LabelledSkeletonSequence>& train,
                                       const std::vector<LabelledSkeletonSequence>& test) {
  for (const auto* set : {&train, &test}) {
    for (const auto& s : *set) {
      if (!IsName(s.label)) {
        throw InputError("EvaluateHandBehaviors: sequence '" + s.name + "' has label '" + s.label +
                         "' (must be non-empty and made of [a-z0-9_])");
      }
    }
  }
  std::vector<std::string> labels;
  for (const auto& s : train) labels.push_back(s.label);
  std::sort(labels.begin(), labels.end());
  labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
  for (const auto& s : test) {
    if (!std::binary_search(labels.begin(), labels.end(), s.label)) {
      throw InputError("EvaluateHandBehaviors: test sequence '" + s.name + "' has label '" +
                       s.label + "', which no training sequence has");
    }
  }
  return labels;
}

// The intervals of the training sequences, with their label indices; at
// least one.
std::vector<Recorded> RecordTrainingIntervals(const std::vector<LabelledSkeletonSequence>& train,
                                              const HandEvaluationOptions& options,
                                              HandEvaluation* e) {
  std::vector<Recorded> rec;
  for (std::size_t i = 0; i < train.size(); ++i) {
    for (auto& in : RecordSequenceIntervals(train[i],
                                            options.features,
                                            options.intervals,
                                            "EvaluateHandBehaviors: training",
                                            &e->train_intervals_not_recorded)) {
      rec.push_back(Recorded{std::move(in), LabelIndex(e->labels, train[i].label), i});
    }
  }
  e->train_intervals = rec.size();
  if (rec.empty()) {
    throw InputError("EvaluateHandBehaviors: no interval could be recorded from the " +
                     std::to_string(train.size()) + " training sequences (too short or gappy)");
  }
  return rec;
}

// Pairs of intervals from different training sequences: all of them when
// there are at most max_pairs, else max_pairs drawn at random (with
// replacement) from options.seed.
std::vector<std::pair<std::size_t, std::size_t>> CrossSequencePairs(
    const std::vector<Recorded>& rec,
    std::size_t num_sequences,
    const HandEvaluationOptions& options) {
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  std::size_t cross = 0;
  {
    std::vector<std::size_t> per_seq(num_sequences, 0);
    for (const auto& r : rec) ++per_seq[r.sequence];
    for (std::size_t c : per_seq) cross += c * (rec.size() - c);
    cross /= 2;
  }
  if (cross <= options.max_pairs) {
    for (std::size_t i = 0; i < rec.size(); ++i) {
      for (std::size_t j = i + 1; j < rec.size(); ++j) {
        if (rec[i].sequence != rec[j].sequence) pairs.emplace_back(i, j);
      }
    }
  } else {
    std::mt19937 rng(options.seed);
    std::uniform_int_distribution<std::size_t> pick(0, rec.size() - 1);
    while (pairs.size() < options.max_pairs) {
      const std::size_t i = pick(rng), j = pick(rng);
      if (rec[i].sequence != rec[j].sequence) pairs.emplace_back(i, j);
    }
  }
  return pairs;
}

// The training intervals as the parallel arrays the within-class scales
// and the leave-one-subject-out densities take; empty when neither is used.
struct TrainingColumns {
  std::vector<perception::LmaInterval> intervals;
  std::vector<int> labels, sequences, groups;
};

TrainingColumns ColumnsOf(const std::vector<Recorded>& rec,
                          const std::vector<LabelledSkeletonSequence>& train,
                          const HandEvaluationOptions& options) {
  TrainingColumns out;
  if (options.scale_method != HandScaleMethod::kWithinClass &&
      options.density_method != HandDensityMethod::kLoso) {
    return out;
  }
  std::map<std::string, int> group_index;
  for (const Recorded& r : rec) {
    out.intervals.push_back(r.interval);
    out.labels.push_back(r.label);
    out.sequences.push_back(static_cast<int>(r.sequence));
    // An empty group: the sequence is its own group.
    const std::string& g = train[r.sequence].group;
    const std::string key = g.empty() ? "sequence " + std::to_string(r.sequence) : "group " + g;
    out.groups.push_back(
        group_index.emplace(key, static_cast<int>(group_index.size())).first->second);
  }
  return out;
}

// Feature scales: the within-class spread, or the quantile pair, lands at
// the logistic's midpoint (e->feature_scales).
void LearnFeatureScales(const HandEvaluationOptions& options,
                        const TrainingColumns& columns,
                        const std::vector<perception::FeatureDistances>& distances,
                        HandEvaluation* e) {
  const double offset = options.library.similarity.offset;
  if (options.scale_method == HandScaleMethod::kWithinClass) {
    const perception::WithinClassScales w = LearnWithinClassScales(
        columns.intervals, columns.labels, columns.sequences, options.scale_multiplier, offset);
    e->feature_scales = w.scales;
    e->scales_kept_at_one = w.kept_at_one;
  } else if (options.scale_quantile > 0.0 && offset > 0.0) {
    for (int f = 0; f < perception::kNumLmaFeatures; ++f) {
      std::vector<double> d;
      for (const auto& x : distances) {
        if (x[f]) d.push_back(*x[f]);
      }
      if (d.empty()) continue;  // never comparable: scale 1, density 0
      const std::size_t k = std::min(
          d.size() - 1, static_cast<std::size_t>(options.scale_quantile * (d.size() - 1) + 0.5));
      std::nth_element(d.begin(), d.begin() + k, d.end());
      // A feature constant over the training data keeps scale 1.
      if (d[k] > 0.0) e->feature_scales[f] = d[k] / offset;
    }
  }
}

// The fuzzy densities (F-score of the pairs' similarities, or leave one
// subject out), scaled to density_sum when asked, into e->densities_used.
void LearnDensities(const HandEvaluationOptions& options,
                    const std::vector<Recorded>& rec,
                    const std::vector<std::pair<std::size_t, std::size_t>>& pairs,
                    const std::vector<perception::FeatureDistances>& distances,
                    const TrainingColumns& columns,
                    HandEvaluation* e) {
  perception::HandSimilarity similarity(options.library.similarity);
  perception::DensityLearner learner;
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    perception::FeatureSimilarities h{};
    for (int f = 0; f < perception::kNumLmaFeatures; ++f) {
      if (distances[p][f]) h[f] = similarity.FromDistance(*distances[p][f] / e->feature_scales[f]);
    }
    learner.AddPair(h, rec[pairs[p].first].label == rec[pairs[p].second].label);
  }
  e->densities = learner.Learn();
  e->feature_fscore = e->densities.Densities();
  std::array<double, perception::kNumLmaFeatures> densities{};
  if (options.density_method == HandDensityMethod::kLoso) {
    try {
      e->loso_densities =
          perception::LearnLosoDensities(columns.intervals, columns.labels, columns.groups);
    } catch (const InputError& err) {
      throw InputError(
          "EvaluateHandBehaviors: leave-one-subject-out densities (density_method loso) need "
          "training sequences of at least 2 groups (subjects) and 2 labels; use density_method "
          "fscore otherwise: " +
          std::string(err.what()));
    }
    densities = e->loso_densities.density;
  } else {
    densities = options.chance_corrected_densities ? e->densities.ChanceCorrectedDensities()
                                                   : e->feature_fscore;
  }
  if (options.density_sum > 0.0) {
    try {
      densities = ScaleDensitiesToSum(densities, options.density_sum, &e->densities_capped);
    } catch (const InputError& err) {
      throw InputError(
          "EvaluateHandBehaviors: the learnt densities cannot be scaled (density_sum): " +
          std::string(err.what()));
    }
  }
  e->densities_used = densities;
}

// The library: every library_stride-th training interval, and as many of
// the intervals of each training sequence played at each library speed.
perception::HandBehaviorLibrary BuildLibrary(const HandEvaluationOptions& options,
                                             const std::vector<LabelledSkeletonSequence>& train,
                                             const std::vector<Recorded>& rec,
                                             HandEvaluation* e) {
  perception::HandBehaviorLibrary library(options.library);
  library.SetDensities(e->densities_used);
  library.SetFeatureScales(e->feature_scales);
  for (std::size_t i = 0; i < rec.size(); i += options.library_stride) {
    library.AddRecording(e->labels[rec[i].label], rec[i].interval);
  }
  for (double speed : options.library_speeds) {
    for (const auto& s : train) {
      if (s.frames.size() < 2) continue;  // nothing to play faster or slower
      std::size_t not_recorded = 0;       // too early / gaps in a copy: not a training count
      const std::vector<perception::LmaInterval> copies =
          RecordSequenceIntervals(TimeScaledSequence(s, speed, options.intervals.max_gap_s),
                                  options.features,
                                  options.intervals,
                                  "EvaluateHandBehaviors: time-scaled training",
                                  &not_recorded);
      for (std::size_t i = 0; i < copies.size(); i += options.library_stride) {
        library.AddRecording(s.label, copies[i]);
        ++e->recordings_time_scaled;
      }
    }
  }
  e->recordings = library.num_recordings();
  return library;
}

// Identifies every test interval and tallies the predictions into e.
void ClassifyTestIntervals(const std::vector<LabelledSkeletonSequence>& test,
                           const std::vector<std::vector<perception::LmaInterval>>& test_intervals,
                           const perception::HandBehaviorLibrary& library,
                           HandEvaluation* e) {
  std::vector<std::vector<int>> predicted(test.size());
  std::vector<int> truth(test.size());
  for (std::size_t s = 0; s < test.size(); ++s) {
    truth[s] = LabelIndex(e->labels, test[s].label);
    for (const perception::LmaInterval& in : test_intervals[s]) {
      const perception::HandBehaviorLibrary::Match m = library.Identify(in);
      predicted[s].push_back(m.computable ? LabelIndex(e->labels, m.behavior) : -1);
    }
  }
  PredictionTally t = TallyPredictions(predicted, truth, e->labels.size());
  e->confusion = std::move(t.confusion);
  e->unidentified = std::move(t.unidentified);
  e->intervals = t.intervals;
  e->correct = t.correct;
  e->accuracy = t.accuracy;
  e->sequences = t.sequences;
  e->sequences_correct = t.sequences_correct;
  e->sequence_accuracy = t.sequence_accuracy;
}

}  // namespace

HandEvaluation EvaluateHandBehaviors(const std::vector<LabelledSkeletonSequence>& train,
                                     const std::vector<LabelledSkeletonSequence>& test,
                                     const HandEvaluationOptions& options) {
  ThrowIfInvalid<std::invalid_argument>(options, "HandEvaluationOptions: ");
  if (train.empty() || test.empty()) {
    throw InputError("EvaluateHandBehaviors: " + std::to_string(train.size()) + " training and " +
                     std::to_string(test.size()) + " test sequences (need at least one of each)");
  }
  HandEvaluation e;
  e.labels = CheckedLabels(train, test);
  const std::vector<Recorded> rec = RecordTrainingIntervals(train, options, &e);
  std::vector<std::vector<perception::LmaInterval>> test_intervals;
  for (const auto& s : test) {
    test_intervals.push_back(RecordSequenceIntervals(s,
                                                     options.features,
                                                     options.intervals,
                                                     "EvaluateHandBehaviors: test",
                                                     &e.test_intervals_not_recorded));
  }

  const std::vector<std::pair<std::size_t, std::size_t>> pairs =
      CrossSequencePairs(rec, train.size(), options);
  std::vector<perception::FeatureDistances> distances;
  distances.reserve(pairs.size());
  for (const auto& [i, j] : pairs) {
    distances.push_back(perception::HandSimilarity::Distances(rec[i].interval, rec[j].interval));
  }
  const TrainingColumns columns = ColumnsOf(rec, train, options);
  LearnFeatureScales(options, columns, distances, &e);
  LearnDensities(options, rec, pairs, distances, columns, &e);
  const perception::HandBehaviorLibrary library = BuildLibrary(options, train, rec, &e);
  ClassifyTestIntervals(test, test_intervals, library, &e);
  return e;
}

std::string HandEvaluation::BriefReport() const {
  std::ostringstream out;
  out << std::fixed << std::setprecision(4);
  out << "hand behavior evaluation: accuracy " << accuracy << " (" << correct << "/" << intervals
      << " intervals), sequence accuracy " << sequence_accuracy << " (" << sequences_correct << "/"
      << sequences << ")\n";
  out << "training: " << train_intervals << " intervals (" << train_intervals_not_recorded
      << " not recorded), " << recordings << " recordings (" << recordings_time_scaled
      << " from time-scaled copies); test intervals not recorded: " << test_intervals_not_recorded
      << "\n";
  out << "confusion (rows: true, columns: predicted";
  for (const auto& l : labels) out << " " << l;
  out << "; last: unidentified)\n";
  for (std::size_t i = 0; i < labels.size(); ++i) {
    out << std::setw(16) << labels[i];
    for (std::size_t j = 0; j < labels.size(); ++j) out << " " << std::setw(5) << confusion[i][j];
    out << " " << std::setw(5) << unidentified[i] << "\n";
  }
  out << "densities used (after scaling; " << densities_capped << " held at 1):";
  for (double g : densities_used) out << " " << std::setprecision(3) << g;
  out << std::setprecision(4) << "\n";
  if (loso_densities.groups > 0) out << loso_densities.BriefReport();
  out << densities.BriefReport();
  return out.str();
}

}  // namespace bcm::evaluation
