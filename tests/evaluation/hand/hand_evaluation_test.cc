#include "bcm/evaluation/hand/hand_evaluation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/evaluation/hand/hand_reference_classifiers.h"
#include "bcm/perception/hand/fuzzy_measure.h"

namespace bcm::evaluation {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A facing person at 5 fps performing `label` ("wave": right hand above the
// head swinging sideways; "punch": right hand thrust out sideways at
// shoulder height; "clap": both hands meeting in front of the chest), with
// a per-sequence scale, position, tempo and phase and 1.5 px of noise.
LabelledSkeletonSequence Synthetic(const std::string& label, int frames, std::mt19937* rng) {
  std::uniform_real_distribution<double> scale_d(0.8, 1.2), shift_d(-60, 60), tempo_d(0.85, 1.15),
      phase_d(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1.5);
  const double s = scale_d(*rng), dx = shift_d(*rng), dy = shift_d(*rng) / 3.0;
  const double tempo = tempo_d(*rng), phase = phase_d(*rng);
  LabelledSkeletonSequence seq;
  seq.label = label;
  seq.name = label + "_" + std::to_string(static_cast<int>(1000 * phase));
  for (int k = 0; k < frames; ++k) {
    const double t = 0.2 * k;
    const double u = tempo * t + phase;  // cycles
    auto at = [&](double x, double y) {
      return Eigen::Vector2d(320 + dx + s * x + noise(*rng), 200 + dy + s * y + noise(*rng));
    };
    perception::Skeleton2D sk;
    sk.Set(perception::Coco18::kNose, at(0, -40), 1.0);
    sk.Set(perception::Coco18::kNeck, at(0, 0), 1.0);
    sk.Set(perception::Coco18::kRShoulder, at(-25, 0), 1.0);
    sk.Set(perception::Coco18::kLShoulder, at(25, 0), 1.0);
    sk.Set(perception::Coco18::kRHip, at(-15, 100), 1.0);
    sk.Set(perception::Coco18::kLHip, at(15, 100), 1.0);
    Eigen::Vector2d rw, lw;  // body-frame wrist positions
    if (label == "wave") {
      rw = {-35 + 30 * std::sin(2 * kPi * u), -80};
      lw = {30, 90};
    } else if (label == "punch") {
      rw = {-30 - 45 * std::abs(std::sin(kPi * u)), 5};
      lw = {30, 90};
    } else {
      const double half = 6 + 22 * std::abs(std::sin(kPi * u));
      rw = {-half, 45};
      lw = {half, 45};
    }
    sk.Set(perception::Coco18::kRWrist, at(rw.x(), rw.y()), 1.0);
    sk.Set(perception::Coco18::kLWrist, at(lw.x(), lw.y()), 1.0);
    sk.Set(perception::Coco18::kRElbow, at(0.5 * (rw.x() - 25), 0.5 * rw.y() + 20), 1.0);
    sk.Set(perception::Coco18::kLElbow, at(0.5 * (lw.x() + 25), 0.5 * lw.y() + 20), 1.0);
    seq.frames.push_back(StampedSkeleton2D{t, sk});
  }
  return seq;
}

std::vector<LabelledSkeletonSequence> Set(int per_label, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<LabelledSkeletonSequence> out;
  for (const char* l : {"wave", "punch", "clap"}) {
    for (int i = 0; i < per_label; ++i) out.push_back(Synthetic(l, 20, &rng));
  }
  return out;
}

// The leave-one-subject-out design of docs/hand-behavior.md (opt-in; the
// defaults are design D).
HandEvaluationOptions LosoDesign() { return HandEvaluationOptions::LosoDesign(); }

TEST(EvaluateHandBehaviors, SeparatesDistinctSyntheticBehaviors) {
  const auto train = Set(4, 1), test = Set(2, 2);
  const HandEvaluation e = EvaluateHandBehaviors(train, test);
  EXPECT_EQ(e.labels, (std::vector<std::string>{"clap", "punch", "wave"}));
  // 20 frames give 16 intervals (the first 4 frames cannot end one).
  EXPECT_EQ(e.intervals, 6u * 16u);
  EXPECT_EQ(e.test_intervals_not_recorded, 6u * 4u);
  EXPECT_EQ(e.train_intervals, 12u * 16u);
  // The defaults (design D): every training interval, no time-scaled
  // copies, the F-scores scaled to sum 3, no leave-one-subject-out run.
  EXPECT_EQ(e.recordings, 12u * 16u);
  EXPECT_EQ(e.recordings_time_scaled, 0u);
  EXPECT_EQ(e.loso_densities.groups, 0u);
  double sum = 0.0;
  for (double g : e.densities_used) sum += g;
  EXPECT_NEAR(sum, 3.0, 1e-9);
  EXPECT_EQ(e.densities_used, ScaleDensitiesToSum(e.feature_fscore, 3.0));
  EXPECT_EQ(e.sequences, 6u);
  EXPECT_GE(e.accuracy, 0.9) << e.BriefReport();
  EXPECT_EQ(e.sequence_accuracy, 1.0) << e.BriefReport();
  std::size_t total = 0, diagonal = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = 0; j < 3; ++j) total += e.confusion[i][j];
    diagonal += e.confusion[i][i];
    total += e.unidentified[i];
  }
  EXPECT_EQ(total, e.intervals);
  EXPECT_EQ(diagonal, e.correct);
  // Hand-hand distance separates clapping from the others: an informative
  // feature; every density is an F-score in [0, 1].
  for (double g : e.feature_fscore) {
    EXPECT_GE(g, 0.0);
    EXPECT_LE(g, 1.0);
  }
  EXPECT_GT(e.feature_fscore[static_cast<int>(perception::LmaFeature::kRHandHeight)], 0.6)
      << e.BriefReport();
  EXPECT_NE(e.BriefReport().find("confusion"), std::string::npos);
}

TEST(EvaluateHandBehaviors, LosoDesignSeparatesDistinctSyntheticBehaviors) {
  const auto train = Set(4, 1), test = Set(2, 2);
  const HandEvaluation e = EvaluateHandBehaviors(train, test, LosoDesign());
  EXPECT_EQ(e.intervals, 6u * 16u);
  EXPECT_EQ(e.train_intervals, 12u * 16u);
  // The training intervals and those of the time-scaled copies (speeds 0.8, 1.25).
  EXPECT_GT(e.recordings_time_scaled, 12u * 16u);
  EXPECT_EQ(e.recordings, 12u * 16u + e.recordings_time_scaled);
  // No groups given: each sequence is a group for the leave-one-out densities.
  EXPECT_EQ(e.loso_densities.groups, 12u);
  EXPECT_EQ(e.loso_densities.labels, 3u);
  EXPECT_EQ(e.densities_used, ScaleDensitiesToSum(e.loso_densities.density, 2.0));
  EXPECT_GE(e.accuracy, 0.9) << e.BriefReport();
  EXPECT_EQ(e.sequence_accuracy, 1.0) << e.BriefReport();
}

TEST(EvaluateHandBehaviors, SampledPairsAndStrideGiveTheSameProtocol) {
  const auto train = Set(3, 3), test = Set(1, 4);
  HandEvaluationOptions o;
  o.max_pairs = 2000;  // fewer than the 9 * 8 / 2 * 16 * 16 cross pairs: drawn
  o.library_stride = 2;
  const HandEvaluation e = EvaluateHandBehaviors(train, test, o);
  EXPECT_EQ(e.densities.pairs, 2000u);
  EXPECT_EQ(e.recordings, 9u * 16u / 2u);
  EXPECT_EQ(e.recordings_time_scaled, 0u);
  EXPECT_GE(e.accuracy, 0.85) << e.BriefReport();
  // With tempo copies the stride applies to each copy's intervals too.
  o.library_speeds = {0.8, 1.25};
  const HandEvaluation e2 = EvaluateHandBehaviors(train, test, o);
  EXPECT_GT(e2.recordings_time_scaled, 0u);
  EXPECT_EQ(e2.recordings, 9u * 16u / 2u + e2.recordings_time_scaled);
  EXPECT_GE(e2.accuracy, 0.85) << e2.BriefReport();
}

TEST(EvaluateHandBehaviors, ScalesAndDensityVariants) {
  const auto train = Set(3, 7), test = Set(1, 8);
  HandEvaluationOptions o;
  o.scale_method = HandScaleMethod::kPairQuantile;
  o.scale_quantile = 0.0;  // the paper's unscaled form
  const HandEvaluation unit = EvaluateHandBehaviors(train, test, o);
  EXPECT_EQ(unit.feature_scales, perception::UnitFeatureScales());
  o.scale_quantile = 1.0;
  const HandEvaluation scaled = EvaluateHandBehaviors(train, test, o);
  // The hand jerk (w/s^3) varies far more than a distance (w): its scale is larger.
  EXPECT_GT(
      scaled.feature_scales[static_cast<int>(perception::LmaFeature::kRHandJerk)],
      10.0 *
          scaled.feature_scales[static_cast<int>(perception::LmaFeature::kRHandRShoulderDistance)]);
  o.density_method = HandDensityMethod::kFScore;
  o.chance_corrected_densities = true;
  const HandEvaluation corrected = EvaluateHandBehaviors(train, test, o);
  // The F-scores reported are the same; only the library's densities differ.
  EXPECT_EQ(corrected.feature_fscore, scaled.feature_fscore);
  EXPECT_GE(corrected.accuracy, 0.8) << corrected.BriefReport();
}

TEST(EvaluateHandBehaviors, RejectsBadInput) {
  const auto train = Set(2, 5);
  auto test = Set(1, 6);
  test[0].label = "throw";
  try {
    (void)EvaluateHandBehaviors(train, test);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'throw'"), std::string::npos) << e.what();
  }
  test = Set(1, 6);
  test[1].frames[7].t_s = test[1].frames[6].t_s;
  try {
    (void)EvaluateHandBehaviors(train, test);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(test[1].name), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("frame 7"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)EvaluateHandBehaviors({}, Set(1, 6)), InputError);
  {
    // One subject: no leave-one-subject-out densities; the F-scores still work.
    auto one_subject = Set(2, 5);
    for (auto& s : one_subject) s.group = "s01";
    HandEvaluationOptions loso;
    loso.density_method = HandDensityMethod::kLoso;
    try {
      (void)EvaluateHandBehaviors(one_subject, Set(1, 6), loso);
      FAIL();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("density_method fscore"), std::string::npos) << e.what();
    }
    HandEvaluationOptions fscore;
    fscore.density_method = HandDensityMethod::kFScore;
    EXPECT_GT(EvaluateHandBehaviors(one_subject, Set(1, 6), fscore).accuracy, 0.5);
  }
  auto bad_label = Set(1, 6);
  bad_label[0].label = "Wave";
  EXPECT_THROW((void)EvaluateHandBehaviors(bad_label, Set(1, 6)), InputError);
  // One training label only: no "different" pair.
  std::vector<LabelledSkeletonSequence> one(train.begin(), train.begin() + 2);
  std::vector<LabelledSkeletonSequence> one_test(one.begin(), one.begin() + 1);
  EXPECT_THROW((void)EvaluateHandBehaviors(one, one_test), InputError);
}

TEST(ScaleDensitiesToSum, ScalesByOneFactorToTheSum) {
  std::array<double, perception::kNumLmaFeatures> g{};
  for (int f = 0; f < perception::kNumLmaFeatures; ++f) g[f] = 0.2 + 0.03 * f;  // sum 10.78
  std::size_t capped = 99;
  const auto s = ScaleDensitiesToSum(g, 3.0, &capped);
  double sum = 0.0;
  for (double x : s) sum += x;
  EXPECT_NEAR(sum, 3.0, 1e-12);
  EXPECT_EQ(capped, 0u);
  for (int f = 1; f < perception::kNumLmaFeatures; ++f)
    EXPECT_NEAR(s[f] / s[0], g[f] / g[0], 1e-12);
  // The scaled measure is still a lambda measure, now with lambda nearer 0.
  const double lambda_raw = perception::SolveLambda(std::vector<double>(g.begin(), g.end()));
  const double lambda_scaled = perception::SolveLambda(std::vector<double>(s.begin(), s.end()));
  EXPECT_LT(lambda_raw, lambda_scaled);
  EXPECT_LT(lambda_scaled, 0.0);
}

TEST(ScaleDensitiesToSum, HoldsAtOneAndKeepsTheSum) {
  std::array<double, perception::kNumLmaFeatures> g{};
  g.fill(0.01);
  g[0] = 0.9;  // scaled by ~9.8 it would be ~8.8
  std::size_t capped = 0;
  const auto s = ScaleDensitiesToSum(g, 2.0, &capped);
  EXPECT_EQ(capped, 1u);
  EXPECT_EQ(s[0], 1.0);
  double sum = 0.0;
  for (double x : s) sum += x;
  EXPECT_NEAR(sum, 2.0, 1e-12);
  EXPECT_NEAR(s[1], 1.0 / 21.0, 1e-12);  // the remaining 1 shared by the 21 others
}

TEST(ScaleDensitiesToSum, RejectsBadInput) {
  std::array<double, perception::kNumLmaFeatures> g{};
  g.fill(0.5);
  EXPECT_THROW((void)ScaleDensitiesToSum(g, 0.0), InputError);
  EXPECT_THROW((void)ScaleDensitiesToSum(g, std::nan("")), InputError);
  EXPECT_THROW((void)ScaleDensitiesToSum(g, 23.0), InputError);  // above 22 nonzero
  g[3] = 1.5;
  try {
    (void)ScaleDensitiesToSum(g, 3.0);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("l_elbow_l_shoulder_distance"), std::string::npos)
        << e.what();
  }
  g.fill(0.0);
  g[0] = 0.5;
  EXPECT_THROW((void)ScaleDensitiesToSum(g, 2.0), InputError);  // one nonzero density
}

TEST(EvaluateHandBehaviors, DensitySumScalesTheLibraryDensities) {
  const auto train = Set(3, 11), test = Set(1, 12);
  HandEvaluationOptions o;
  o.density_method = HandDensityMethod::kFScore;
  o.density_sum = 0.0;  // the paper's raw F-scores
  const HandEvaluation raw = EvaluateHandBehaviors(train, test, o);
  EXPECT_EQ(raw.densities_used, raw.feature_fscore);
  o.density_sum = 2.5;
  const HandEvaluation scaled = EvaluateHandBehaviors(train, test, o);
  double sum = 0.0;
  for (double x : scaled.densities_used) sum += x;
  EXPECT_NEAR(sum, 2.5, 1e-9);
  EXPECT_EQ(scaled.feature_fscore, raw.feature_fscore);
  EXPECT_GE(scaled.accuracy, 0.8) << scaled.BriefReport();
}

// A 5 fps sequence whose right wrist moves at 10 px/s along x (x = 100 + 10 t).
LabelledSkeletonSequence Linear(int frames) {
  LabelledSkeletonSequence s;
  s.label = "wave";
  s.name = "linear";
  s.group = "s01";
  for (int k = 0; k < frames; ++k) {
    perception::Skeleton2D sk;
    const double t = 0.2 * k;
    sk.Set(perception::Coco18::kRWrist, Eigen::Vector2d(100 + 10 * t, 50), 0.9);
    sk.Set(perception::Coco18::kNeck, Eigen::Vector2d(0, 0), 1.0);
    s.frames.push_back(StampedSkeleton2D{t, sk});
  }
  return s;
}

TEST(TimeScaledSequence, PlaysTheMotionFasterOrSlower) {
  const LabelledSkeletonSequence s = Linear(11);  // t = 0 .. 2 s
  const LabelledSkeletonSequence fast = TimeScaledSequence(s, 1.25);
  EXPECT_EQ(fast.label, "wave");
  EXPECT_EQ(fast.group, "s01");
  // Frames every 0.2 s showing t = 0, 0.25, ..., 2.0: 9 frames.
  ASSERT_EQ(fast.frames.size(), 9u);
  for (std::size_t k = 0; k < fast.frames.size(); ++k) {
    EXPECT_NEAR(fast.frames[k].t_s, 0.2 * k, 1e-12);
    EXPECT_NEAR(
        fast.frames[k].skeleton[perception::Coco18::kRWrist].p.x(), 100 + 10 * 0.25 * k, 1e-9);
    EXPECT_EQ(fast.frames[k].skeleton[perception::Coco18::kRWrist].confidence, 0.9);
  }
  const LabelledSkeletonSequence slow = TimeScaledSequence(s, 0.8);
  // t shown = 0.16 k up to 2.0: 13 frames; the wrist speed is 0.8 * 10 px / s.
  ASSERT_EQ(slow.frames.size(), 13u);
  EXPECT_NEAR(slow.frames[5].skeleton[perception::Coco18::kRWrist].p.x() -
                  slow.frames[4].skeleton[perception::Coco18::kRWrist].p.x(),
              0.8 * 10 * 0.2,
              1e-9);
  // Speed 1 gives the same frames.
  const LabelledSkeletonSequence same = TimeScaledSequence(s, 1.0);
  ASSERT_EQ(same.frames.size(), s.frames.size());
  EXPECT_EQ(same.frames[7].skeleton[perception::Coco18::kRWrist].p,
            s.frames[7].skeleton[perception::Coco18::kRWrist].p);
}

TEST(TimeScaledSequence, MissingKeypointsAndGapsStayMissing) {
  LabelledSkeletonSequence s = Linear(11);
  s.frames[3].skeleton[perception::Coco18::kRWrist].confidence = 0.0;  // missing at t = 0.6
  const LabelledSkeletonSequence fast = TimeScaledSequence(s, 1.25);
  // Frame 2 shows t = 0.5 (between 0.4 and 0.6): missing; frame 3 shows
  // t = 0.75 (between 0.6 and 0.8): missing; frame 4 shows t = 1.0: present.
  EXPECT_FALSE(fast.frames[2].skeleton.IsPresent(perception::Coco18::kRWrist));
  EXPECT_FALSE(fast.frames[3].skeleton.IsPresent(perception::Coco18::kRWrist));
  EXPECT_TRUE(fast.frames[4].skeleton.IsPresent(perception::Coco18::kRWrist));
  EXPECT_TRUE(fast.frames[2].skeleton.IsPresent(perception::Coco18::kNeck));
  // A gap longer than max_gap_s: nothing interpolated across it.
  LabelledSkeletonSequence gappy = Linear(3);
  gappy.frames[2].t_s = 2.0;  // 0, 0.2, 2.0: mean step 1.0
  const LabelledSkeletonSequence g = TimeScaledSequence(gappy, 0.5, 0.5);
  ASSERT_EQ(g.frames.size(), 5u);  // shows t = 0, 0.5, 1.0, 1.5, 2.0
  EXPECT_FALSE(g.frames[1].skeleton.IsPresent(perception::Coco18::kRWrist));
  EXPECT_TRUE(g.frames[4].skeleton.IsPresent(perception::Coco18::kRWrist));
}

TEST(TimeScaledSequence, RejectsBadInput) {
  const LabelledSkeletonSequence s = Linear(5);
  EXPECT_THROW((void)TimeScaledSequence(s, 0.0), InputError);
  EXPECT_THROW((void)TimeScaledSequence(s, std::nan("")), InputError);
  EXPECT_THROW((void)TimeScaledSequence(s, 1.2, -1.0), InputError);
  EXPECT_THROW((void)TimeScaledSequence(Linear(1), 1.2), InputError);
  LabelledSkeletonSequence bad = s;
  bad.frames[3].t_s = bad.frames[2].t_s;
  try {
    (void)TimeScaledSequence(bad, 1.2);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("linear"), std::string::npos) << e.what();
  }
}

TEST(EvaluateHandBehaviors, LearntScalesAndDensitiesAreThoseOfTheTrainingIntervals) {
  auto train = Set(2, 21), test = Set(1, 22);
  // Two "subjects": the first sequence of each label in s01, the second in s02.
  for (std::size_t i = 0; i < train.size(); ++i) train[i].group = i % 2 ? "s02" : "s01";
  HandEvaluationOptions o = LosoDesign();
  o.library_speeds.clear();
  const HandEvaluation e = EvaluateHandBehaviors(train, test, o);
  EXPECT_EQ(e.loso_densities.groups, 2u);
  // The same learning steps run directly on the training intervals.
  std::vector<perception::LmaInterval> in;
  std::vector<int> labels, sequences, groups;
  const std::vector<std::string> names = {"clap", "punch", "wave"};
  for (std::size_t i = 0; i < train.size(); ++i) {
    std::vector<double> t;
    std::vector<perception::Skeleton2D> sk;
    for (const auto& f : train[i].frames) {
      t.push_back(f.t_s);
      sk.push_back(f.skeleton);
    }
    for (auto& r : perception::IntervalRecorder().RecordSliding(ExtractLmaFeatures(t, sk))) {
      if (!r.interval) continue;
      in.push_back(*r.interval);
      labels.push_back(
          static_cast<int>(std::find(names.begin(), names.end(), train[i].label) - names.begin()));
      sequences.push_back(static_cast<int>(i));
      groups.push_back(static_cast<int>(i % 2));
    }
  }
  const perception::WithinClassScales w = LearnWithinClassScales(in, labels, sequences, 1.5, 0.3);
  EXPECT_EQ(e.feature_scales, w.scales);
  const perception::LosoDensities d = perception::LearnLosoDensities(in, labels, groups);
  EXPECT_EQ(e.loso_densities.density, d.density);
  EXPECT_EQ(e.densities_used, ScaleDensitiesToSum(d.density, 2.0));
  EXPECT_GE(e.accuracy, 0.8) << e.BriefReport();
}

TEST(HandEvaluationOptions, DefaultsValidAndBadRejected) {
  std::string why;
  EXPECT_TRUE(HandEvaluationOptions{}.IsValid(&why));
  EXPECT_TRUE(LosoDesign().IsValid(&why)) << why;
  HandEvaluationOptions o;
  o.library.num_samples = 6;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("num_samples"), std::string::npos);
  o = {};
  o.library_stride = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("library_stride"), std::string::npos);
  o = {};
  o.scale_quantile = 1.5;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("scale_quantile"), std::string::npos);
  o = {};
  o.density_sum = 30.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("density_sum"), std::string::npos);
  o.density_sum = -1.0;
  EXPECT_FALSE(o.IsValid(&why));
  o = {};
  o.scale_multiplier = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("scale_multiplier"), std::string::npos);
  o = {};
  o.scale_method = static_cast<HandScaleMethod>(7);
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("scale_method"), std::string::npos);
  o = {};
  o.density_method = static_cast<HandDensityMethod>(7);
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("density_method"), std::string::npos);
  o = {};
  o.library_speeds = {0.8, 1.0};
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("library_speeds"), std::string::npos);
  o.library_speeds = {-2.0};
  EXPECT_FALSE(o.IsValid(&why));
  o = {};
  o.library.similarity.offset = 0.0;  // pair-quantile scales: unit scales, valid
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.scale_method = HandScaleMethod::kWithinClass;  // maps the spread to the offset
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("offset"), std::string::npos);
  EXPECT_EQ(HandScaleMethodFromString(ToString(HandScaleMethod::kWithinClass)),
            HandScaleMethod::kWithinClass);
  EXPECT_EQ(HandDensityMethodFromString("fscore"), HandDensityMethod::kFScore);
  EXPECT_THROW((void)HandDensityMethodFromString("median"), InputError);
  EXPECT_THROW((void)HandScaleMethodFromString(""), InputError);
  o = {};
  o.intervals.interval_s = -1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("intervals.interval_s"), std::string::npos);
  EXPECT_THROW((void)EvaluateHandBehaviors(Set(1, 1), Set(1, 1), o), std::invalid_argument);
}

TEST(RecordSequenceIntervalsTest, OneIntervalPerFrameOnceFiveFramesAreThereAndBadFramesNamed) {
  std::mt19937 rng(11);
  const LabelledSkeletonSequence seq = Synthetic("wave", 12, &rng);
  std::size_t not_recorded = 0;
  const std::vector<perception::LmaInterval> in =
      RecordSequenceIntervals(seq, {}, {}, "test", &not_recorded);
  // 1 s of 5 samples at 5 fps: the intervals ending at frames 4..11.
  EXPECT_EQ(in.size(), 8u);
  EXPECT_EQ(not_recorded, 4u);
  EXPECT_DOUBLE_EQ(in.front().t_end_s, seq.frames[4].t_s);
  EXPECT_EQ(RecordSequenceIntervals(seq, {}, {}, "test", nullptr).size(), 8u);
  LabelledSkeletonSequence bad = seq;
  bad.frames[6].t_s = bad.frames[5].t_s;  // a repeated timestamp
  try {
    (void)RecordSequenceIntervals(bad, {}, {}, "EvaluateHandBehaviors: test", &not_recorded);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("EvaluateHandBehaviors: test sequence 'wave_"),
              std::string::npos)
        << e.what();
  }
}

TEST(EvaluateIntervalClassifierTest, SeparatesSyntheticBehaviorsAndRejectsBadInput) {
  const auto train = Set(3, 21), test = Set(2, 22);
  const IntervalClassifierEvaluation e = EvaluateIntervalClassifier(train, test, {}, {});
  EXPECT_EQ(e.labels, (std::vector<std::string>{"clap", "punch", "wave"}));
  EXPECT_EQ(e.scores.sequences, 6u);
  EXPECT_GT(e.scores.accuracy, 0.9);
  EXPECT_THROW((void)EvaluateIntervalClassifier({}, test, {}, {}), InputError);
  EXPECT_THROW((void)EvaluateIntervalClassifier(train, {}, {}, {}), InputError);
  std::vector<LabelledSkeletonSequence> one_label(train.begin(), train.begin() + 3);
  EXPECT_EQ(one_label.back().label, "wave");
  EXPECT_THROW((void)EvaluateIntervalClassifier(one_label, one_label, {}, {}), InputError);
  auto untrained = test;
  untrained[0].label = "jump";
  try {
    (void)EvaluateIntervalClassifier(train, untrained, {}, {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'jump'"), std::string::npos) << e.what();
  }
  IntervalClassifier::Options bad;
  bad.k = 0;
  EXPECT_THROW((void)EvaluateIntervalClassifier(train, test, {}, bad), std::invalid_argument);
  HandEvaluationOptions bad_features;
  bad_features.intervals.num_samples = 1;
  EXPECT_THROW((void)EvaluateIntervalClassifier(train, test, bad_features, {}),
               std::invalid_argument);
}

TEST(TallyPredictionsTest, CountsIntervalsVotesTiesAndUnidentified) {
  // Sequence 0 (true 1): 1, 1, 0 -> vote 1, right. Sequence 1 (true 0):
  // 1, 0 -> a tie, the first label (0) wins, right. Sequence 2 (true 2):
  // -1, -1 -> nothing identified, wrong. Sequence 3 (true 2): no interval.
  const PredictionTally t = TallyPredictions({{1, 1, 0}, {1, 0}, {-1, -1}, {}}, {1, 0, 2, 2}, 3);
  EXPECT_EQ(t.intervals, 7u);
  EXPECT_EQ(t.correct, 3u);
  EXPECT_DOUBLE_EQ(t.accuracy, 3.0 / 7.0);
  EXPECT_EQ(t.sequences, 4u);
  EXPECT_EQ(t.sequences_correct, 2u);
  EXPECT_DOUBLE_EQ(t.sequence_accuracy, 0.5);
  EXPECT_EQ(t.confusion[1][1], 2u);
  EXPECT_EQ(t.confusion[1][0], 1u);
  EXPECT_EQ(t.confusion[0][1], 1u);
  EXPECT_EQ(t.unidentified[2], 2u);
  // A tie won by a wrong first label.
  EXPECT_EQ(TallyPredictions({{0, 1}}, {1}, 2).sequences_correct, 0u);
  EXPECT_THROW((void)TallyPredictions({{0}}, {0, 1}, 2), InputError);
  EXPECT_THROW((void)TallyPredictions({{2}}, {0}, 2), InputError);
  EXPECT_THROW((void)TallyPredictions({{-2}}, {0}, 2), InputError);
  EXPECT_THROW((void)TallyPredictions({{0}}, {3}, 2), InputError);
  const PredictionTally empty = TallyPredictions({}, {}, 2);
  EXPECT_EQ(empty.accuracy, 0.0);
  EXPECT_EQ(empty.sequence_accuracy, 0.0);
}

}  // namespace
}  // namespace bcm::evaluation
