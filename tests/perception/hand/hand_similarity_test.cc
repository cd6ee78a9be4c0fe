#include "bcm/perception/hand/hand_similarity.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

namespace bcm::perception {
namespace {

LmaInterval Constant(double value, int n = 5) {
  LmaInterval in;
  for (auto& v : in.values) v = Eigen::VectorXd::Constant(n, value);
  return in;
}

TEST(HandSimilarity, FollowsEquation13WithThePapersConstants) {
  HandSimilarity s;
  EXPECT_EQ(s.options().slope, 13.0);
  EXPECT_EQ(s.options().offset, 0.3);
  EXPECT_NEAR(s.FromDistance(0.3), 0.5, 1e-15);
  EXPECT_NEAR(s.FromDistance(0.0), 1.0 / (1.0 + std::exp(-13.0 * 0.3)), 1e-15);
  EXPECT_NEAR(s.FromDistance(0.5), 1.0 / (1.0 + std::exp(13.0 * 0.2)), 1e-15);
  // Huge distances give 0, never NaN.
  EXPECT_EQ(s.FromDistance(1e300), 0.0);
  EXPECT_FALSE(std::isnan(s.FromDistance(std::numeric_limits<double>::infinity())));
  EXPECT_GT(s.FromDistance(0.1), s.FromDistance(0.2));
  EXPECT_THROW(s.FromDistance(-0.1), InputError);
  EXPECT_THROW(s.FromDistance(std::nan("")), InputError);
}

TEST(HandSimilarity, ComparesEachFeatureByTheDistanceOfItsSeries) {
  HandSimilarity s;
  LmaInterval a = Constant(1.0), b = Constant(1.0);
  b.values[4] = Eigen::VectorXd::Constant(5, 1.2);  // distance 0.2 sqrt(5)
  b.values[7].reset();
  const FeatureSimilarities h = s.Compare(a, b);
  EXPECT_NEAR(*h[0], s.FromDistance(0.0), 1e-15);
  EXPECT_NEAR(*h[4], s.FromDistance(0.2 * std::sqrt(5.0)), 1e-12);
  EXPECT_FALSE(h[7].has_value());
  EXPECT_TRUE(h[8].has_value());
}

TEST(HandSimilarity, FeatureScalesDivideTheDistances) {
  HandSimilarity s;
  LmaInterval a = Constant(1.0), b = Constant(3.0);
  b.values[2].reset();
  const FeatureDistances d = HandSimilarity::Distances(a, b);
  EXPECT_NEAR(*d[0], 2.0 * std::sqrt(5.0), 1e-12);
  EXPECT_FALSE(d[2].has_value());
  FeatureScales scales = UnitFeatureScales();
  scales[0] = 10.0;
  const FeatureSimilarities h = s.Compare(a, b, scales);
  EXPECT_NEAR(*h[0], s.FromDistance(0.2 * std::sqrt(5.0)), 1e-12);
  EXPECT_NEAR(*h[1], s.FromDistance(2.0 * std::sqrt(5.0)), 1e-12);
  EXPECT_EQ(s.Compare(a, b, UnitFeatureScales()), s.Compare(a, b));
  scales[5] = 0.0;
  try {
    (void)s.Compare(a, b, scales);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("r_hand_head_distance = 0"), std::string::npos)
        << e.what();
  }
  scales[5] = std::nan("");
  EXPECT_THROW(ValidateFeatureScales(scales, "here"), InputError);
}

TEST(HandSimilarity, RejectsMismatchedSeries) {
  HandSimilarity s;
  LmaInterval a = Constant(1.0), b = Constant(1.0, 4);
  try {
    (void)s.Compare(a, b);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("r_hand_r_shoulder_distance"), std::string::npos)
        << e.what();
  }
  b = Constant(1.0);
  (*b.values[2])[1] = std::nan("");
  EXPECT_THROW((void)s.Compare(a, b), InputError);
}

TEST(HandSimilarity, OptionsDefaultsValidAndBadRejected) {
  std::string why;
  EXPECT_TRUE(HandSimilarity::Options{}.IsValid(&why));
  HandSimilarity::Options o;
  o.slope = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("slope"), std::string::npos);
  EXPECT_THROW(HandSimilarity{o}, std::invalid_argument);
  o = {};
  o.offset = -1.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("offset"), std::string::npos);
}

FeatureSimilarities Pair(double h0, double h1) {
  FeatureSimilarities h{};
  h[0] = h0;
  h[1] = h1;
  return h;
}

TEST(DensityLearner, ChoosesTheThresholdThatMaximisesF1) {
  DensityLearner learner;
  // Feature 0 separates perfectly; feature 1 is reversed (high for different).
  // same:      h0 = .9, .8, .7        h1 = .1, .2, .3
  // different: h0 = .3, .2            h1 = .8, .9
  learner.AddPair(Pair(0.9, 0.1), true);
  learner.AddPair(Pair(0.8, 0.2), true);
  learner.AddPair(Pair(0.7, 0.3), true);
  learner.AddPair(Pair(0.3, 0.8), false);
  learner.AddPair(Pair(0.2, 0.9), false);
  const DensityLearner::Summary s = learner.Learn();
  EXPECT_EQ(s.pairs, 5u);
  EXPECT_EQ(s.same_pairs, 3u);
  const auto& f0 = s.features[0];
  EXPECT_DOUBLE_EQ(f0.threshold, 0.7);
  EXPECT_DOUBLE_EQ(f0.precision, 1.0);
  EXPECT_DOUBLE_EQ(f0.recall, 1.0);
  EXPECT_DOUBLE_EQ(f0.fscore, 1.0);
  // Feature 1: the best is to call everything "same": P = 3/5, R = 1,
  // F = 2 * .6 / 1.6 = .75 (any higher threshold loses recall faster).
  const auto& f1 = s.features[1];
  EXPECT_DOUBLE_EQ(f1.threshold, 0.1);
  EXPECT_DOUBLE_EQ(f1.precision, 0.6);
  EXPECT_DOUBLE_EQ(f1.recall, 1.0);
  EXPECT_DOUBLE_EQ(f1.fscore, 0.75);
  // Calling every pair "same" already gives F = 2 (3/5) / (1 + 3/5) = 0.75:
  // feature 1 is no better than chance, feature 0 is perfect.
  EXPECT_DOUBLE_EQ(f1.chance_fscore, 0.75);
  EXPECT_DOUBLE_EQ(s.ChanceCorrectedDensities()[1], 0.0);
  EXPECT_DOUBLE_EQ(s.ChanceCorrectedDensities()[0], 1.0);
  // Features never present: density 0, counted as missing.
  EXPECT_EQ(s.features[5].fscore, 0.0);
  EXPECT_EQ(s.features[5].missing, 5u);
  EXPECT_EQ(s.Densities()[0], 1.0);
  EXPECT_EQ(s.Thresholds()[1], 0.1);
  EXPECT_NE(s.BriefReport().find("r_hand_r_shoulder_distance"), std::string::npos);
}

TEST(DensityLearner, TiesShareOneThreshold) {
  DensityLearner learner;
  learner.AddPair(Pair(0.5, 0.5), true);
  learner.AddPair(Pair(0.5, 0.5), false);
  learner.AddPair(Pair(0.4, 0.5), false);
  const auto s = learner.Learn();
  // Threshold .5 takes both tied pairs: P = 1/2, R = 1, F = 2/3.
  EXPECT_DOUBLE_EQ(s.features[0].threshold, 0.5);
  EXPECT_NEAR(s.features[0].fscore, 2.0 / 3.0, 1e-15);
  EXPECT_NEAR(s.features[1].fscore, 2.0 / 4.0, 1e-15);  // all tied: P = 1/3, R = 1
}

TEST(DensityLearner, RejectsBadPairsAndOneSidedData) {
  DensityLearner learner;
  learner.AddPair(Pair(0.5, 0.5), true);
  EXPECT_THROW(learner.AddPair(Pair(1.5, 0.5), false), InputError);
  EXPECT_EQ(learner.num_pairs(), 1u);
  try {
    (void)learner.Learn();
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("0 'different'"), std::string::npos) << e.what();
  }
}

// An interval with only feature `f` present, all samples `value`.
LmaInterval OnlyFeature(int f, double value) {
  LmaInterval in;
  in.values[f] = Eigen::VectorXd::Constant(5, value);
  return in;
}

TEST(LearnWithinClassScales, ScaleIsTheMedianWithinClassDistanceOverTheOffset) {
  // Feature 4 only. Label 0 at 0.0, 0.1, 0.4 (sequences 0, 1, 2): pair
  // distances 0.1, 0.4, 0.3 times sqrt(5); label 1 at 5.0 and 5.2 (sequences
  // 3, 4): 0.2 sqrt(5). A sixth interval of label 1 shares sequence 3 and is
  // far away: pairs within one sequence do not count, but its pair with
  // sequence 4 does (distance 9.8 sqrt(5)). Same-label pairs from different
  // sequences: {0.1, 0.2, 0.3, 0.4, 9.8} sqrt(5), median 0.3 sqrt(5).
  std::vector<LmaInterval> in;
  for (double v : {0.0, 0.1, 0.4, 5.0, 5.2, 15.0}) in.push_back(OnlyFeature(4, v));
  const std::vector<int> labels = {0, 0, 0, 1, 1, 1};
  const std::vector<int> sequences = {0, 1, 2, 3, 4, 3};
  const WithinClassScales w = LearnWithinClassScales(in, labels, sequences, 1.5, 0.3);
  EXPECT_EQ(w.pairs[4], 5u);
  EXPECT_NEAR(w.scales[4], 1.5 * 0.3 * std::sqrt(5.0) / 0.3, 1e-12);
  // The other 21 features were never present: kept at 1, listed.
  EXPECT_EQ(w.kept_at_one.size(), 21u);
  EXPECT_EQ(w.scales[0], 1.0);
  EXPECT_EQ(w.pairs[0], 0u);
  EXPECT_NE(w.BriefReport().find("21 kept at 1"), std::string::npos);
  // Different-label distances do not enter: moving label 1 far away changes nothing.
  std::vector<LmaInterval> shifted = in;
  for (int i = 3; i < 6; ++i) *shifted[i].values[4] = shifted[i].values[4]->array() + 100.0;
  EXPECT_EQ(LearnWithinClassScales(shifted, labels, sequences, 1.5, 0.3).scales[4], w.scales[4]);
}

TEST(LearnWithinClassScales, ConstantFeatureKeepsScaleOne) {
  std::vector<LmaInterval> in = {OnlyFeature(2, 1.0), OnlyFeature(2, 1.0)};
  const WithinClassScales w = LearnWithinClassScales(in, {0, 0}, {0, 1}, 1.0, 0.3);
  EXPECT_EQ(w.pairs[2], 1u);
  EXPECT_EQ(w.scales[2], 1.0);
  EXPECT_EQ(w.kept_at_one.size(), 22u);
}

TEST(LearnWithinClassScales, RejectsBadInput) {
  std::vector<LmaInterval> in = {OnlyFeature(0, 1.0), OnlyFeature(0, 2.0)};
  EXPECT_THROW((void)LearnWithinClassScales(in, {0}, {0, 1}, 1.0, 0.3), InputError);
  EXPECT_THROW((void)LearnWithinClassScales(in, {0, 0}, {0, 1}, 0.0, 0.3), InputError);
  EXPECT_THROW((void)LearnWithinClassScales(in, {0, 0}, {0, 1}, 1.0, std::nan("")), InputError);
  try {
    (void)LearnWithinClassScales(in, {0, 0}, {0, 1}, -2.0, 0.3);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("multiplier = -2"), std::string::npos) << e.what();
  }
  in[1].values[0] = Eigen::VectorXd::Constant(4, 1.0);  // 4 samples against 5
  EXPECT_THROW((void)LearnWithinClassScales(in, {0, 0}, {0, 1}, 1.0, 0.3), InputError);
}

TEST(LearnLosoDensities, RanksADiscriminativeFeatureAboveANoiseFeature) {
  // 3 subjects x 2 labels x 6 intervals. Feature 0 = the label plus small
  // noise (the nearest interval of another subject always has the right
  // label); feature 1 = noise of the same size independent of the label.
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::vector<LmaInterval> in;
  std::vector<int> labels, groups;
  for (int g = 0; g < 3; ++g) {
    for (int label = 0; label < 2; ++label) {
      for (int k = 0; k < 6; ++k) {
        LmaInterval x;
        Eigen::VectorXd a(5), b(5);
        for (int i = 0; i < 5; ++i) {
          a[i] = label + noise(rng);
          b[i] = noise(rng);
        }
        x.values[0] = a;
        x.values[1] = b;
        in.push_back(x);
        labels.push_back(10 + label);  // any ints
        groups.push_back(7 * g);
      }
    }
  }
  const LosoDensities d = LearnLosoDensities(in, labels, groups);
  EXPECT_EQ(d.groups, 3u);
  EXPECT_EQ(d.labels, 2u);
  EXPECT_EQ(d.chance, 0.5);
  EXPECT_EQ(d.evaluated[0], 36u);
  EXPECT_EQ(d.accuracy[0], 1.0);
  EXPECT_EQ(d.density[0], 1.0);
  EXPECT_GT(d.density[0], d.density[1] + 0.5) << d.BriefReport();
  EXPECT_GE(d.density[1], 0.0);
  EXPECT_NEAR(d.density[1], std::max(0.0, (d.accuracy[1] - 0.5) / 0.5), 1e-15);
  // Never present: not evaluated, density 0.
  EXPECT_EQ(d.evaluated[5], 0u);
  EXPECT_EQ(d.density[5], 0.0);
}

TEST(LearnLosoDensities, LeavesTheWholeGroupOut) {
  // Two groups; each label's only close neighbour is in the same group, so
  // leaving the group out the nearest one has the other label: accuracy 0.
  std::vector<LmaInterval> in = {
      OnlyFeature(3, 0.0), OnlyFeature(3, 0.01), OnlyFeature(3, 1.0), OnlyFeature(3, 1.01)};
  const std::vector<int> labels = {0, 1, 1, 0};
  const LosoDensities d = LearnLosoDensities(in, labels, {0, 0, 1, 1});
  // Interval 0 (group 0, label 0): nearest in group 1 is 1.0 (label 1): wrong;
  // interval 1 (label 1): nearest 1.0 (label 1): right; 2 (label 1): nearest
  // 0.01 (label 1): right; 3 (label 0): nearest 0.01 (label 1): wrong.
  EXPECT_EQ(d.evaluated[3], 4u);
  EXPECT_EQ(d.accuracy[3], 0.5);
  EXPECT_EQ(d.density[3], 0.0);  // no better than chance
}

TEST(LearnLosoDensities, RejectsBadInput) {
  std::vector<LmaInterval> in = {OnlyFeature(0, 1.0), OnlyFeature(0, 2.0)};
  EXPECT_THROW((void)LearnLosoDensities(in, {0, 1}, {0}), InputError);
  try {
    (void)LearnLosoDensities(in, {0, 1}, {4, 4});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("1 group(s)"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)LearnLosoDensities(in, {2, 2}, {0, 1}), InputError);
  in[0].values[0] = Eigen::VectorXd::Constant(5, std::nan(""));
  EXPECT_THROW((void)LearnLosoDensities(in, {0, 1}, {0, 1}), InputError);
}

}  // namespace
}  // namespace bcm::perception
