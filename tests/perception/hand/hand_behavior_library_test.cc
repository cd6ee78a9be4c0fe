#include "bcm/perception/hand/hand_behavior_library.h"

#include <algorithm>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

#include "testing/test_data.h"

namespace bcm::perception {
namespace {

// An interval whose feature f has the series base + f/10 + noise.
LmaInterval Make(double base, double noise, std::mt19937* rng) {
  std::normal_distribution<double> n(0.0, noise);
  LmaInterval in;
  in.t_end_s = 1.0;
  for (int f = 0; f < kNumLmaFeatures; ++f) {
    Eigen::VectorXd v(5);
    for (int i = 0; i < 5; ++i) v[i] = base + 0.1 * f + 0.05 * i + (noise > 0 ? n(*rng) : 0.0);
    in.values[f] = v;
  }
  return in;
}

std::array<double, kNumLmaFeatures> Densities(double g) {
  std::array<double, kNumLmaFeatures> d;
  d.fill(g);
  return d;
}

HandBehaviorLibrary TwoBehaviors() {
  std::mt19937 rng(3);
  HandBehaviorLibrary library;
  library.SetDensities(Densities(0.7));
  for (int k = 0; k < 3; ++k) {
    library.AddRecording("wave", Make(0.0, 0.02, &rng));
    library.AddRecording("punch", Make(1.0, 0.02, &rng));
  }
  return library;
}

TEST(HandBehaviorLibrary, IdentifiesTheNearestBehavior) {
  const HandBehaviorLibrary library = TwoBehaviors();
  std::mt19937 rng(9);
  EXPECT_EQ(library.behaviors(), (std::vector<std::string>{"punch", "wave"}));
  EXPECT_EQ(library.num_recordings(), 6u);
  EXPECT_EQ(library.num_recordings("wave"), 3u);
  const auto wave = library.Identify(Make(0.0, 0.02, &rng));
  ASSERT_TRUE(wave.computable);
  EXPECT_EQ(wave.behavior, "wave");
  EXPECT_TRUE(wave.same);
  EXPECT_GT(wave.score, 0.9);
  EXPECT_LT(*wave.scores.at("punch"), 0.1);
  EXPECT_EQ(wave.compared, 6u);
  const auto punch = library.Identify(Make(1.0, 0.02, &rng));
  EXPECT_EQ(punch.behavior, "punch");
  // Far from both: a best match exists but it is not "the same".
  const auto other = library.Identify(Make(5.0, 0.0, &rng));
  ASSERT_TRUE(other.computable);
  EXPECT_FALSE(other.same);
  EXPECT_LT(other.score, 0.5);
}

TEST(HandBehaviorLibrary, ScoreIsTheBestRecordingsFusedSimilarity) {
  std::mt19937 rng(1);
  HandBehaviorLibrary library;
  library.SetDensities(Densities(0.6));
  const LmaInterval near = Make(0.0, 0.0, &rng);
  LmaInterval far = near;
  for (auto& v : far.values) *v = v->array() + 0.2;
  library.AddRecording("wave", far);
  library.AddRecording("wave", near);
  LmaInterval observed = near;
  for (auto& v : observed.values) *v = v->array() + 0.05;
  const auto m = library.Identify(observed);
  HandSimilarity sim;
  const auto h = sim.Compare(observed, near);
  std::vector<std::optional<double>> hv(h.begin(), h.end());
  const auto expected = FuseWithMissing(hv, std::vector<double>(22, 0.6));
  ASSERT_TRUE(expected.has_value());
  EXPECT_NEAR(m.score, *expected, 1e-15);
}

TEST(HandBehaviorLibrary, MissingFeaturesAreFusedOverThePresentOnes) {
  std::mt19937 rng(2);
  HandBehaviorLibrary library;
  std::array<double, kNumLmaFeatures> g;
  for (int f = 0; f < kNumLmaFeatures; ++f) g[f] = 0.3 + 0.02 * f;
  library.SetDensities(g);
  const LmaInterval rec = Make(0.0, 0.0, &rng);
  library.AddRecording("clap", rec);
  LmaInterval observed = Make(0.0, 0.03, &rng);
  for (int f = 9; f < 17; ++f) observed.values[f].reset();  // no derivatives
  const auto m = library.Identify(observed);
  ASSERT_TRUE(m.computable);
  const auto h = HandSimilarity().Compare(observed, rec);
  std::vector<std::optional<double>> hv(h.begin(), h.end());
  EXPECT_NEAR(m.score, *FuseWithMissing(hv, std::vector<double>(g.begin(), g.end())), 1e-15);
  // Only one common feature with density < 1: not comparable, counted.
  LmaInterval single;
  single.values[0] = *rec.values[0];
  const auto none = library.Identify(single);
  EXPECT_FALSE(none.computable);
  EXPECT_EQ(none.not_comparable, 1u);
  EXPECT_FALSE(none.scores.at("clap").has_value());
}

TEST(HandBehaviorLibrary, FeatureScalesAreApplied) {
  std::mt19937 rng(8);
  HandBehaviorLibrary library;
  library.SetDensities(Densities(0.5));
  FeatureScales scales;
  for (int f = 0; f < kNumLmaFeatures; ++f) scales[f] = 0.5 + 0.1 * f;
  library.SetFeatureScales(scales);
  const LmaInterval rec = Make(0.0, 0.0, &rng);
  library.AddRecording("wave", rec);
  const LmaInterval observed = Make(0.0, 0.1, &rng);
  const auto h = HandSimilarity().Compare(observed, rec, scales);
  std::vector<std::optional<double>> hv(h.begin(), h.end());
  EXPECT_NEAR(
      library.Identify(observed).score, *FuseWithMissing(hv, std::vector<double>(22, 0.5)), 1e-15);
  scales[3] = -1.0;
  EXPECT_THROW(library.SetFeatureScales(scales), InputError);
  EXPECT_EQ(library.feature_scales()[3], 0.8);
}

TEST(HandBehaviorLibrary, BestRecordingsAveragesTheTopScores) {
  std::mt19937 rng(1);
  HandBehaviorLibrary::Options o;
  o.best_recordings = 2;
  HandBehaviorLibrary library(o);
  library.SetDensities(Densities(0.6));
  const LmaInterval base = Make(0.0, 0.0, &rng);
  std::vector<double> expected;
  for (double shift : {0.02, 0.3, 0.1}) {
    LmaInterval r = base;
    for (auto& v : r.values) *v = v->array() + shift;
    library.AddRecording("wave", r);
    const auto h = HandSimilarity().Compare(base, r);
    std::vector<std::optional<double>> hv(h.begin(), h.end());
    expected.push_back(*FuseWithMissing(hv, std::vector<double>(22, 0.6)));
  }
  // The two nearest (shifts 0.02 and 0.1), averaged.
  EXPECT_NEAR(library.Identify(base).score, 0.5 * (expected[0] + expected[2]), 1e-15);
  EXPECT_GT(expected[2], expected[1]);
}

TEST(HandBehaviorLibrary, ChoquetOption) {
  std::mt19937 rng(4);
  HandBehaviorLibrary::Options o;
  o.integral = FuzzyIntegral::kChoquet;
  HandBehaviorLibrary library(o);
  library.SetDensities(Densities(0.7));
  const LmaInterval rec = Make(0.0, 0.0, &rng);
  library.AddRecording("wave", rec);
  const LmaInterval observed = Make(0.0, 0.05, &rng);
  const auto h = HandSimilarity().Compare(observed, rec);
  std::vector<double> hv;
  for (const auto& x : h) hv.push_back(*x);
  EXPECT_NEAR(
      library.Identify(observed).score,
      LambdaFuzzyMeasure(std::vector<double>(22, 0.7)).Integrate(hv, FuzzyIntegral::kChoquet),
      1e-15);
}

TEST(HandBehaviorLibrary, RejectsBadInputWithoutChangingState) {
  HandBehaviorLibrary library;
  std::mt19937 rng(5);
  const LmaInterval ok = Make(0.0, 0.0, &rng);
  try {
    (void)library.Identify(ok);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos) << e.what();
  }
  library.AddRecording("wave", ok);
  EXPECT_THROW((void)library.Identify(ok), InputError);  // densities not set
  EXPECT_THROW(library.AddRecording("Wave!", ok), InputError);
  EXPECT_THROW(library.AddRecording("", ok), InputError);
  LmaInterval short_series = ok;
  short_series.values[3] = Eigen::VectorXd::Zero(4);
  EXPECT_THROW(library.AddRecording("wave", short_series), InputError);
  EXPECT_THROW(library.AddRecording("wave", LmaInterval{}), InputError);
  EXPECT_EQ(library.num_recordings(), 1u);
  auto bad = Densities(0.5);
  bad[4] = 1.5;
  try {
    library.SetDensities(bad);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("hand_hand_distance = 1.5"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(library.SetDensities(Densities(0.0)), InputError);
  EXPECT_FALSE(library.has_densities());
  library.SetDensities(Densities(0.5));
  EXPECT_THROW((void)library.Identify(short_series), InputError);
}

TEST(HandBehaviorLibrary, OptionsDefaultsValidAndBadRejected) {
  std::string why;
  EXPECT_TRUE(HandBehaviorLibrary::Options{}.IsValid(&why));
  HandBehaviorLibrary::Options o;
  o.same_threshold = 1.5;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("same_threshold"), std::string::npos);
  EXPECT_THROW(HandBehaviorLibrary{o}, std::invalid_argument);
  o = {};
  o.num_samples = 1;
  EXPECT_FALSE(o.IsValid(&why));
  o = {};
  o.similarity.slope = -1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("similarity.slope"), std::string::npos);
  o = {};
  o.best_recordings = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("best_recordings"), std::string::npos);
}

TEST(HandBehaviorLibrary, AdaptiveScalesAreTheMedianDistanceToTheLibrary) {
  std::mt19937 rng(4);
  HandBehaviorLibrary::Options o;
  o.adaptive_scale_multiplier = 2.0;
  HandBehaviorLibrary library(o);
  library.SetDensities(Densities(0.3));
  FeatureScales fixed;
  fixed.fill(7.0);
  library.SetFeatureScales(fixed);
  std::vector<LmaInterval> recs;
  for (double base : {0.0, 0.5, 2.0}) {
    recs.push_back(Make(base, 0.05, &rng));
    library.AddRecording(base < 1.0 ? "wave" : "punch", recs.back());
  }
  LmaInterval observed = Make(0.1, 0.05, &rng);
  observed.values[6].reset();  // missing: keeps the fixed scale
  const auto m = library.Identify(observed);
  ASSERT_TRUE(m.computable);
  FeatureScales expected = fixed;
  for (int f = 0; f < kNumLmaFeatures; ++f) {
    if (!observed.values[f]) continue;
    std::vector<double> d;
    for (const auto& r : recs) d.push_back((*observed.values[f] - *r.values[f]).norm());
    std::sort(d.begin(), d.end());
    expected[f] = 2.0 * d[1] / 0.3;  // the median of 3
    EXPECT_NEAR(m.feature_scales[f], expected[f], 1e-12) << f;
  }
  EXPECT_EQ(m.feature_scales[6], 7.0);
  // The score is the fusion of (13) with those scales against the best recording.
  double best_wave = 0.0;
  for (int i = 0; i < 2; ++i) {
    const auto h = HandSimilarity().Compare(observed, recs[i], m.feature_scales);
    std::vector<std::optional<double>> hv(h.begin(), h.end());
    best_wave = std::max(best_wave, *FuseWithMissing(hv, std::vector<double>(22, 0.3)));
  }
  EXPECT_NEAR(*m.scores.at("wave"), best_wave, 1e-15);
  EXPECT_EQ(m.behavior, "wave");
  // Fixed scales (multiplier 0): the scales used are the set ones.
  HandBehaviorLibrary plain;
  plain.SetDensities(Densities(0.3));
  plain.SetFeatureScales(fixed);
  plain.AddRecording("wave", recs[0]);
  EXPECT_EQ(plain.Identify(observed).feature_scales, fixed);
}

TEST(HandBehaviorLibrary, AdaptiveScalesOptionsAndFilesRoundTrip) {
  std::string why;
  HandBehaviorLibrary::Options o;
  o.adaptive_scale_multiplier = -1.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("adaptive_scale_multiplier = -1"), std::string::npos);
  EXPECT_THROW(HandBehaviorLibrary{o}, std::invalid_argument);
  o.adaptive_scale_multiplier = 2.0;
  o.similarity.offset = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("offset"), std::string::npos);
  o.similarity.offset = 0.3;
  HandBehaviorLibrary library(o);
  std::mt19937 rng(12);
  library.SetDensities(Densities(0.4));
  library.AddRecording("wave", Make(0.0, 0.02, &rng));
  library.AddRecording("clap", Make(1.0, 0.02, &rng));
  const std::string path = bcm::testing::TempDir() + "/adaptive.bcmlib";
  library.Save(path);
  const HandBehaviorLibrary loaded = HandBehaviorLibrary::Load(path);
  EXPECT_EQ(loaded.options().adaptive_scale_multiplier, 2.0);
  const LmaInterval probe = Make(0.2, 0.05, &rng);
  EXPECT_EQ(loaded.Identify(probe).score, library.Identify(probe).score);
  // A version 1 file (no adaptive_scale_multiplier line) reads with fixed scales.
  std::string v1 = library.ToText();
  v1.replace(v1.find("bcm_hand_behavior_library 2"), 27, "bcm_hand_behavior_library 1");
  v1.erase(v1.find("adaptive_scale_multiplier 2\n"), 28);
  const HandBehaviorLibrary old =
      HandBehaviorLibrary::Load(bcm::testing::WriteTempFile("v1.bcmlib", v1));
  EXPECT_EQ(old.options().adaptive_scale_multiplier, 0.0);
  EXPECT_EQ(old.num_recordings(), 2u);
}

TEST(HandBehaviorLibrary, FeaturesWithZeroDensityDoNotMakeAnIntervalComparable) {
  // Leave-one-subject-out densities are 0 for features no better than
  // chance: an interval whose common features all have density 0 has no
  // measure and is counted as not comparable, never fused.
  std::mt19937 rng(14);
  HandBehaviorLibrary::Options o;
  o.adaptive_scale_multiplier = 2.0;
  HandBehaviorLibrary library(o);
  std::array<double, kNumLmaFeatures> g{};
  g[0] = 0.6;
  g[1] = 0.5;
  library.SetDensities(g);
  const LmaInterval rec = Make(0.0, 0.01, &rng);
  library.AddRecording("wave", rec);
  LmaInterval observed = Make(0.0, 0.02, &rng);
  const auto full = library.Identify(observed);
  ASSERT_TRUE(full.computable);
  // The fusion only sees features 0 and 1 (the others weigh nothing).
  const auto h = HandSimilarity().Compare(observed, rec, full.feature_scales);
  EXPECT_NEAR(full.score, *FuseWithMissing({h[0], h[1]}, std::vector<double>{0.6, 0.5}), 1e-12);
  observed.values[0].reset();
  observed.values[1].reset();
  const auto none = library.Identify(observed);
  EXPECT_FALSE(none.computable);
  EXPECT_EQ(none.not_comparable, 1u);
  EXPECT_EQ(none.compared, 0u);
}

TEST(HandBehaviorLibrary, SaveLoadRoundTrip) {
  HandBehaviorLibrary library = TwoBehaviors();
  FeatureScales scales;
  for (int f = 0; f < kNumLmaFeatures; ++f) scales[f] = 0.1 + f / 3.0;
  library.SetFeatureScales(scales);
  std::mt19937 rng(6);
  LmaInterval partial = Make(0.5, 0.01, &rng);
  partial.values[12].reset();
  partial.t_end_s = 12.345678901234567;
  library.AddRecording("punch", partial);
  const std::string path = bcm::testing::TempDir() + "/hands.bcmlib";
  library.Save(path);
  const HandBehaviorLibrary loaded = HandBehaviorLibrary::Load(path);
  EXPECT_EQ(loaded.ToText(), library.ToText());
  EXPECT_EQ(loaded.num_recordings(), 7u);
  EXPECT_EQ(loaded.densities(), library.densities());
  EXPECT_EQ(loaded.feature_scales(), scales);
  const LmaInterval probe = Make(0.3, 0.05, &rng);
  const auto a = library.Identify(probe), b = loaded.Identify(probe);
  EXPECT_EQ(a.behavior, b.behavior);
  EXPECT_EQ(a.score, b.score);
  // A library without densities round-trips too.
  HandBehaviorLibrary bare;
  bare.AddRecording("wave", probe);
  bare.Save(path);
  EXPECT_FALSE(HandBehaviorLibrary::Load(path).has_densities());
}

// Replaces the first occurrence of `from` in the saved text and loads it.
void ExpectLoadError(const std::string& from,
                     const std::string& to,
                     std::size_t line,
                     const std::string& field,
                     const std::string& message_part) {
  const std::string text = TwoBehaviors().ToText();
  const std::size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  std::string changed = text;
  changed.replace(at, from.size(), to);
  const std::string path = bcm::testing::WriteTempFile("bad.bcmlib", changed);
  try {
    (void)HandBehaviorLibrary::Load(path);
    FAIL() << "no throw for " << to;
  } catch (const ParseError& e) {
    EXPECT_EQ(e.path(), path);
    if (line) {
      EXPECT_EQ(e.line(), line) << e.what();
    }
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(message_part), std::string::npos) << e.what();
  }
}

TEST(HandBehaviorLibrary, LoadRejectsMalformedFiles) {
  // Line 1 is the comment, 2 the magic, 3 num_samples, ..., 8
  // best_recordings, 9 adaptive_scale_multiplier, 10 densities, 11
  // feature_scales, 12 recordings, 13 the first recording, 14 its first
  // feature.
  ExpectLoadError("bcm_hand_behavior_library 2",
                  "bcm_hand_behavior_library 3",
                  2,
                  "version",
                  "unsupported version 3");
  ExpectLoadError("bcm_hand_behavior_library", "something_else", 2, "magic", "not a hand");
  ExpectLoadError("num_samples 5", "num_samples five", 3, "num_samples", "five");
  ExpectLoadError("integral sugeno", "integral mean", 6, "integral", "unknown fuzzy integral");
  ExpectLoadError("densities 0.69999999999999996", "densities 1.7", 10, "densities", "1.7");
  ExpectLoadError(
      "recordings 6", "recordings 7", 0, "recording", "expected 'recording', found 'end'");
  ExpectLoadError("recording wave", "recording Wave", 13, "behavior", "Wave");
  ExpectLoadError("r_hand_r_shoulder_distance",
                  "l_hand_l_shoulder_distance",
                  14,
                  "r_hand_r_shoulder_distance",
                  "expected 'r_hand_r_shoulder_distance'");
  ExpectLoadError("hand_hand_distance ",
                  "hand_hand_distance 1 ",
                  18,
                  "hand_hand_distance",
                  "expected 5 values");
  ExpectLoadError("end\n", "end\nrecording wave 1\n", 0, "end", "content after 'end'");
  ExpectLoadError("end\n", "", 0, "end", "unexpected end of file");
  ExpectLoadError("best_recordings 1", "best_recordings 0", 8, "best_recordings", "[1, 1000000]");
  ExpectLoadError("feature_scales 1 ", "feature_scales -1 ", 11, "feature_scales", "> 0");
  ExpectLoadError("adaptive_scale_multiplier 0",
                  "adaptive_scale_multiplier -1",
                  0,
                  "options",
                  "adaptive_scale_multiplier = -1");
  ExpectLoadError(
      "adaptive_scale_multiplier 0", "best_x 0", 9, "adaptive_scale_multiplier", "expected");
  EXPECT_THROW(HandBehaviorLibrary::Load(bcm::testing::TempDir() + "/absent.bcmlib"), InputError);
}

}  // namespace
}  // namespace bcm::perception
