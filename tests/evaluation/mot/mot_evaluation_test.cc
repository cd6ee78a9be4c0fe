// The MOT metrics on hand-made cases whose values are computed by hand in
// the comments (threshold 0.5 m unless said; points far apart are 3 m or
// more apart, so their HOTA similarity is 0 and they never match).
#include "bcm/evaluation/mot/mot_evaluation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

namespace bcm::evaluation {
namespace {

constexpr double kTol = 1e-9;

// Points of one id at x, y over frames t = first, ..., last (1 s apart).
void AddTrack(std::vector<TrackPoint>* points, int id, double x, double y, int first, int last) {
  for (int t = first; t <= last; ++t) points->push_back({static_cast<double>(t), id, {x, y}});
}

void ExpectAllAlphas(const std::array<double, kHotaAlphaCount>& v, double expected) {
  for (int a = 0; a < kHotaAlphaCount; ++a)
    EXPECT_NEAR(v[a], expected, kTol) << "alpha index " << a;
}

TEST(MotEvaluationOptions, DefaultsAreValidAndEachBadFieldIsRejected) {
  std::string why;
  EXPECT_TRUE(MotEvaluationOptions{}.IsValid(&why)) << why;
  MotEvaluationOptions o;
  o.threshold_m = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("threshold_m"), std::string::npos) << why;
  o.threshold_m = std::nan("");
  EXPECT_FALSE(o.IsValid(&why));
  o = {};
  o.time_tolerance_s = -1e-3;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("time_tolerance_s"), std::string::npos) << why;
  o.time_tolerance_s = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(o.IsValid(&why));
  o = {};
  o.unmatched_track_times = static_cast<UnmatchedTrackTimes>(7);
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("unmatched_track_times 7"), std::string::npos) << why;
  std::vector<TrackPoint> gt;
  AddTrack(&gt, 1, 0, 0, 0, 1);
  EXPECT_THROW(EvaluateMot(gt, gt, o), std::invalid_argument);
}

TEST(MotEvaluation, HotaAlphasAreFiveToNinetyFivePercent) {
  EXPECT_NEAR(HotaAlpha(0), 0.05, 1e-15);
  EXPECT_NEAR(HotaAlpha(9), 0.50, 1e-15);
  EXPECT_NEAR(HotaAlpha(kHotaAlphaCount - 1), 0.95, 1e-15);
}

// Two people, 4 frames, tracked exactly by ids 10 and 20: every score is 1.
// HOTA: each frame's similarity matrix is the identity, so the potential
// association of (1, 10) is 4 x 1 / (1 + 1 - 1) = 4 and A = 4 / (4 + 4 - 4)
// = 1; TP = 8 at every alpha, DetA = 8 / 8, AssA = (2 x 4^2 / 4) / 8 = 1.
TEST(MotEvaluation, PerfectTrackingScoresOneEverywhere) {
  std::vector<TrackPoint> gt, hyp;
  AddTrack(&gt, 1, 0, 0, 0, 3);
  AddTrack(&gt, 2, 5, 0, 0, 3);
  AddTrack(&hyp, 10, 0, 0, 0, 3);
  AddTrack(&hyp, 20, 5, 0, 0, 3);
  const MotMetrics m = EvaluateMot(gt, hyp);
  EXPECT_NEAR(m.mota, 1.0, kTol);
  EXPECT_NEAR(m.motp_m, 0.0, kTol);
  EXPECT_NEAR(m.idf1, 1.0, kTol);
  EXPECT_NEAR(m.idp, 1.0, kTol);
  EXPECT_NEAR(m.idr, 1.0, kTol);
  EXPECT_NEAR(m.hota, 1.0, kTol);
  EXPECT_NEAR(m.deta, 1.0, kTol);
  EXPECT_NEAR(m.assa, 1.0, kTol);
  EXPECT_NEAR(m.loca, 1.0, kTol);
  ExpectAllAlphas(m.hota_alpha, 1.0);
  EXPECT_EQ(m.frames, 4u);
  EXPECT_EQ(m.gt_points, 8u);
  EXPECT_EQ(m.gt_tracks, 2u);
  EXPECT_EQ(m.hyp_points, 8u);
  EXPECT_EQ(m.hyp_tracks, 2u);
  EXPECT_EQ(m.matches, 8u);
  EXPECT_EQ(m.idtp, 8u);
  EXPECT_EQ(m.false_positives + m.misses + m.id_switches + m.fragmentations, 0u);
  EXPECT_EQ(m.mostly_tracked, 2u);
  EXPECT_EQ(m.partially_tracked + m.mostly_lost, 0u);
  EXPECT_NE(m.BriefReport().find("MOTA 1.0000"), std::string::npos) << m.BriefReport();
}

// One person over frames 0..3, tracked by id 10 in frames 0, 1 and by id 11
// in frames 2, 3 (exactly on it).
// CLEAR: 4 matches, 1 switch: MOTA = 1 - 1/4 = 0.75, MOTP 0.
// IDF1: IDTP(1,10) = IDTP(1,11) = 2, one of them kept: IDTP = 2,
//   IDF1 = 2 x 2 / (4 + 4) = 0.5, IDP = IDR = 0.5.
// HOTA: potential(1,10) = 2, A(1,10) = 2 / (4 + 2 - 2) = 0.5 (same for 11);
//   TP = 4 at every alpha, DetA = 4 / 4 = 1;
//   AssA = (2^2 / (4 + 2 - 2) + 2^2 / 4) / 4 = 0.5, HOTA = sqrt(0.5).
TEST(MotEvaluation, OneIdSwitch) {
  std::vector<TrackPoint> gt, hyp;
  AddTrack(&gt, 1, 0, 0, 0, 3);
  AddTrack(&hyp, 10, 0, 0, 0, 1);
  AddTrack(&hyp, 11, 0, 0, 2, 3);
  const MotMetrics m = EvaluateMot(gt, hyp);
  EXPECT_EQ(m.id_switches, 1u);
  EXPECT_EQ(m.matches, 4u);
  EXPECT_EQ(m.fragmentations, 0u);
  EXPECT_NEAR(m.mota, 0.75, kTol);
  EXPECT_NEAR(m.motp_m, 0.0, kTol);
  EXPECT_EQ(m.idtp, 2u);
  EXPECT_NEAR(m.idf1, 0.5, kTol);
  EXPECT_NEAR(m.idp, 0.5, kTol);
  EXPECT_NEAR(m.idr, 0.5, kTol);
  EXPECT_NEAR(m.deta, 1.0, kTol);
  EXPECT_NEAR(m.assa, 0.5, kTol);
  EXPECT_NEAR(m.hota, std::sqrt(0.5), kTol);
  EXPECT_NEAR(m.loca, 1.0, kTol);
}

// One person tracked exactly by 10, plus a track 99 at 5 m from it in all
// 4 frames. CLEAR: FP = 4, MOTA = 1 - 4/4 = 0. IDF1: IDTP = 4,
// IDF1 = 8 / (4 + 8) = 2/3, IDP = 4/8, IDR = 1. HOTA: TP = 4, FP = 4,
// DetA = 4 / 8 = 0.5, AssA = (4^2 / 4) / 4 = 1, HOTA = sqrt(0.5).
TEST(MotEvaluation, OneFalsePositiveTrack) {
  std::vector<TrackPoint> gt, hyp;
  AddTrack(&gt, 1, 0, 0, 0, 3);
  AddTrack(&hyp, 10, 0, 0, 0, 3);
  AddTrack(&hyp, 99, 5, 0, 0, 3);
  const MotMetrics m = EvaluateMot(gt, hyp);
  EXPECT_EQ(m.false_positives, 4u);
  EXPECT_EQ(m.misses, 0u);
  EXPECT_NEAR(m.mota, 0.0, kTol);
  EXPECT_NEAR(m.idf1, 2.0 / 3.0, kTol);
  EXPECT_NEAR(m.idp, 0.5, kTol);
  EXPECT_NEAR(m.idr, 1.0, kTol);
  EXPECT_NEAR(m.deta, 0.5, kTol);
  EXPECT_NEAR(m.assa, 1.0, kTol);
  EXPECT_NEAR(m.hota, std::sqrt(0.5), kTol);
  EXPECT_EQ(m.hyp_tracks, 2u);
}

// Two people over 4 frames, only person 1 tracked. CLEAR: FN = 4,
// MOTA = 1 - 4/8 = 0.5; MT = 1 (person 1), ML = 1 (person 2).
// IDF1 = 2 x 4 / (8 + 4) = 2/3, IDP = 1, IDR = 0.5. HOTA: TP = 4, FN = 4,
// DetA = 4 / 8 = 0.5, AssA = 1, HOTA = sqrt(0.5).
TEST(MotEvaluation, OneMissedPerson) {
  std::vector<TrackPoint> gt, hyp;
  AddTrack(&gt, 1, 0, 0, 0, 3);
  AddTrack(&gt, 2, 5, 0, 0, 3);
  AddTrack(&hyp, 10, 0, 0, 0, 3);
  const MotMetrics m = EvaluateMot(gt, hyp);
  EXPECT_EQ(m.misses, 4u);
  EXPECT_EQ(m.false_positives, 0u);
  EXPECT_NEAR(m.mota, 0.5, kTol);
  EXPECT_EQ(m.mostly_tracked, 1u);
  EXPECT_EQ(m.mostly_lost, 1u);
  EXPECT_EQ(m.partially_tracked, 0u);
  EXPECT_NEAR(m.idf1, 2.0 / 3.0, kTol);
  EXPECT_NEAR(m.idp, 1.0, kTol);
  EXPECT_NEAR(m.idr, 0.5, kTol);
  EXPECT_NEAR(m.deta, 0.5, kTol);
  EXPECT_NEAR(m.assa, 1.0, kTol);
  EXPECT_NEAR(m.hota, std::sqrt(0.5), kTol);
}

// Two people 3 m apart over frames 0..5; the tracks swap people after
// frame 1: 10 follows 1 in frames 0, 1 and 2 in frames 2..5, 20 the other
// way round. Each track is on a person in every frame.
// CLEAR: every point matched; in frame 2 the kept correspondences are 3 m
// off, the new ones are 2 switches: MOTA = 1 - 2/12 = 5/6, high.
// IDF1: IDTP(1,10) = IDTP(2,20) = 2, IDTP(1,20) = IDTP(2,10) = 4; the best
// id matching is 1-20, 2-10: IDTP = 8, IDF1 = 16 / 24 = 2/3, low.
// HOTA: potential = IDTP here (one similarity 1 per row and column);
// TP = 12 at every alpha, DetA = 1; AssA = (2^2/10 + 2^2/10 + 4^2/8 +
// 4^2/8) / 12 = 4.8 / 12 = 0.4, HOTA = sqrt(0.4).
TEST(MotEvaluation, SwappedPeopleScoreHighOnMotaLowOnIdf1) {
  std::vector<TrackPoint> gt, hyp;
  AddTrack(&gt, 1, 0, 0, 0, 5);
  AddTrack(&gt, 2, 0, 3, 0, 5);
  AddTrack(&hyp, 10, 0, 0, 0, 1);
  AddTrack(&hyp, 10, 0, 3, 2, 5);
  AddTrack(&hyp, 20, 0, 3, 0, 1);
  AddTrack(&hyp, 20, 0, 0, 2, 5);
  const MotMetrics m = EvaluateMot(gt, hyp);
  EXPECT_EQ(m.matches, 12u);
  EXPECT_EQ(m.id_switches, 2u);
  EXPECT_NEAR(m.mota, 5.0 / 6.0, kTol);
  EXPECT_EQ(m.idtp, 8u);
  EXPECT_NEAR(m.idf1, 2.0 / 3.0, kTol);
  EXPECT_NEAR(m.deta, 1.0, kTol);
  EXPECT_NEAR(m.assa, 0.4, kTol);
  EXPECT_NEAR(m.hota, std::sqrt(0.4), kTol);
  EXPECT_GT(m.mota, m.idf1 + 0.15);
}

// The id matching maximises IDTP, not the number of matched ids. Person 1
// at the origin in frames 0..10, track 10 on it in frames 0..9; in frame
// 10 track 20 is on person 1 and track 10 on person 2 (at 10 m, frame 10
// only). IDTP(1,10) = 10, IDTP(1,20) = 1, IDTP(2,10) = 1: the best matching
// is 1-10 alone (IDTP 10), not 1-20 with 2-10 (2 pairs, IDTP 2).
// IDF1 = 2 x 10 / (12 + 12) = 5/6. CLEAR: in frame 10 person 1 takes track
// 20 (10 is 10 m away): 1 switch, MOTA = 1 - 1/12.
TEST(MotEvaluation, IdMatchingMaximisesIdtpNotTheNumberOfPairs) {
  std::vector<TrackPoint> gt, hyp;
  AddTrack(&gt, 1, 0, 0, 0, 10);
  AddTrack(&gt, 2, 10, 0, 10, 10);
  AddTrack(&hyp, 10, 0, 0, 0, 9);
  AddTrack(&hyp, 10, 10, 0, 10, 10);
  AddTrack(&hyp, 20, 0, 0, 10, 10);
  const MotMetrics m = EvaluateMot(gt, hyp);
  EXPECT_EQ(m.idtp, 10u);
  EXPECT_NEAR(m.idf1, 20.0 / 24.0, kTol);
  EXPECT_EQ(m.id_switches, 1u);
  EXPECT_NEAR(m.mota, 1.0 - 1.0 / 12.0, kTol);
}

// One frame: person 1 at 0, person 2 at 0.6 m; track 10 at 0.3 m (0.3 m
// from both), track 20 at -0.3 m (0.3 m from 1, 0.9 m from 2). Taking the
// nearest pair first (1-10) would leave 2 unmatched; the optimal assignment
// matches 1-20 and 2-10. MOTA = 1, MOTP = 0.3 m.
TEST(MotEvaluation, ClearMotAssignsOptimallyNotGreedily) {
  const std::vector<TrackPoint> gt = {{0.0, 1, {0.0, 0.0}}, {0.0, 2, {0.6, 0.0}}};
  const std::vector<TrackPoint> hyp = {{0.0, 10, {0.3, 0.0}}, {0.0, 20, {-0.3, 0.0}}};
  const MotMetrics m = EvaluateMot(gt, hyp);
  EXPECT_EQ(m.matches, 2u);
  EXPECT_NEAR(m.mota, 1.0, kTol);
  EXPECT_NEAR(m.motp_m, 0.3, kTol);
}

// Person 1 over frames 0..4, track 10 on it except in frame 2: 4 matches,
// 1 miss, 1 fragmentation, no switch; MOTA = 1 - 1/5 = 0.8; tracked in 4/5
// = 80 % of its frames: mostly tracked (the bound is inclusive).
TEST(MotEvaluation, GapInTrackIsOneFragmentationAndNoSwitch) {
  std::vector<TrackPoint> gt, hyp;
  AddTrack(&gt, 1, 0, 0, 0, 4);
  AddTrack(&hyp, 10, 0, 0, 0, 1);
  AddTrack(&hyp, 10, 0, 0, 3, 4);
  const MotMetrics m = EvaluateMot(gt, hyp);
  EXPECT_EQ(m.matches, 4u);
  EXPECT_EQ(m.misses, 1u);
  EXPECT_EQ(m.fragmentations, 1u);
  EXPECT_EQ(m.id_switches, 0u);
  EXPECT_NEAR(m.mota, 0.8, kTol);
  EXPECT_EQ(m.mostly_tracked, 1u);
}

// HOTA with localisation error. Person 1 at the origin, frames 0 and 1;
// track 10 at 0.12 m (S = 1 - 0.12/0.5 = 0.76) and at 0.32 m (S = 0.36).
// alpha 0.05..0.35 (7 values): TP 2, DetA = 2/2 = 1, AssA = 2^2/(2+2-2)/2 = 1,
//   HOTA_a = 1, LocA_a = (0.76 + 0.36) / 2 = 0.56;
// alpha 0.40..0.75 (8 values): TP 1 (frame 0), FN 1, FP 1: DetA = 1/3,
//   AssA = 1^2/(2+2-1)/1 = 1/3, HOTA_a = 1/3, LocA_a = 0.76;
// alpha 0.80..0.95 (4 values): TP 0: DetA = AssA = HOTA_a = 0, LocA_a = 1.
// HOTA = DetA = AssA = (7 + 8/3) / 19 = 0.508772;
// LocA = (7 x 0.56 + 8 x 0.76 + 4) / 19 = 14 / 19.
// CLEAR: both within 0.5 m: MOTA 1, MOTP (0.12 + 0.32) / 2 = 0.22 m.
TEST(MotEvaluation, HotaWithLocalisationErrorMatchesHandComputation) {
  const std::vector<TrackPoint> gt = {{0.0, 1, {0.0, 0.0}}, {1.0, 1, {0.0, 0.0}}};
  const std::vector<TrackPoint> hyp = {{0.0, 10, {0.12, 0.0}}, {1.0, 10, {0.0, -0.32}}};
  const MotMetrics m = EvaluateMot(gt, hyp);
  for (int a = 0; a < kHotaAlphaCount; ++a) {
    const double expected = a < 7 ? 1.0 : a < 15 ? 1.0 / 3.0 : 0.0;
    EXPECT_NEAR(m.hota_alpha[a], expected, kTol) << "alpha " << HotaAlpha(a);
    EXPECT_NEAR(m.deta_alpha[a], expected, kTol) << "alpha " << HotaAlpha(a);
    EXPECT_NEAR(m.assa_alpha[a], expected, kTol) << "alpha " << HotaAlpha(a);
    EXPECT_NEAR(m.loca_alpha[a],
                a < 7    ? 0.56
                : a < 15 ? 0.76
                         : 1.0,
                kTol)
        << "alpha " << HotaAlpha(a);
  }
  EXPECT_NEAR(m.hota, (7.0 + 8.0 / 3.0) / 19.0, kTol);
  EXPECT_NEAR(m.deta, (7.0 + 8.0 / 3.0) / 19.0, kTol);
  EXPECT_NEAR(m.assa, (7.0 + 8.0 / 3.0) / 19.0, kTol);
  EXPECT_NEAR(m.loca, 14.0 / 19.0, kTol);
  EXPECT_NEAR(m.mota, 1.0, kTol);
  EXPECT_NEAR(m.motp_m, 0.22, kTol);
}

// The HOTA matching prefers the consistent partner over the nearer one
// (association-aware, as TrackEval), and CLEAR-MOT keeps a correspondence
// within the threshold. Person 1 at the origin, frames 0..3; track 11 at
// 0.22 m in all 4 (S = 0.56); track 10 at 0.05 m in frame 3 only (S = 0.9).
// Potential association: frames 0..2 give 0.56 / 0.56 = 1 each for (1,11);
// frame 3: row sum 1.46, so 0.56 / 1.46 for (1,11), 0.9 / 1.46 for (1,10).
// A(1,11) = 3.383562 / (4 + 4 - 3.383562) = 0.732938,
// A(1,10) = 0.616438 / (4 + 1 - 0.616438) = 0.140625;
// frame 3 scores: 0.732938 x 0.56 = 0.4104 for 11 > 0.140625 x 0.9 = 0.1266
// for 10: 11 is matched (the nearest, 10, would be by distance alone).
// alpha 0.05..0.55 (11 values): TP 4, FP 1: DetA = 4/5, AssA = 4^2/(4+4-4)/4
//   = 1, HOTA_a = sqrt(0.8), LocA_a = 0.56;
// alpha 0.60..0.95 (8 values): TP 0 (the frame's assignment is fixed),
//   DetA = AssA = 0, LocA_a = 1.
// HOTA = 11 sqrt(0.8) / 19, DetA = 11 x 0.8 / 19, AssA = 11 / 19,
// LocA = (11 x 0.56 + 8) / 19.
// CLEAR: (1,11) is kept in frame 3: no switch, FP 1, MOTA = 1 - 1/4 = 0.75,
// MOTP 0.22 m.
TEST(MotEvaluation, HotaMatchesByAssociationAndClearKeepsCorrespondences) {
  std::vector<TrackPoint> gt, hyp;
  AddTrack(&gt, 1, 0, 0, 0, 3);
  AddTrack(&hyp, 11, 0.22, 0, 0, 3);
  AddTrack(&hyp, 10, 0.05, 0, 3, 3);
  const MotMetrics m = EvaluateMot(gt, hyp);
  EXPECT_NEAR(m.hota, 11.0 * std::sqrt(0.8) / 19.0, kTol);
  EXPECT_NEAR(m.deta, 11.0 * 0.8 / 19.0, kTol);
  EXPECT_NEAR(m.assa, 11.0 / 19.0, kTol);
  EXPECT_NEAR(m.loca, (11.0 * 0.56 + 8.0) / 19.0, kTol);
  EXPECT_EQ(m.id_switches, 0u);
  EXPECT_EQ(m.false_positives, 1u);
  EXPECT_NEAR(m.mota, 0.75, kTol);
  EXPECT_NEAR(m.motp_m, 0.22, kTol);
}

// The threshold: a track 0.45 m off matches at 0.5 m, not at 0.4 m.
TEST(MotEvaluation, ThresholdIsConfigurable) {
  std::vector<TrackPoint> gt, hyp;
  AddTrack(&gt, 1, 0, 0, 0, 3);
  AddTrack(&hyp, 10, 0.45, 0, 0, 3);
  EXPECT_NEAR(EvaluateMot(gt, hyp).mota, 1.0, kTol);
  MotEvaluationOptions o;
  o.threshold_m = 0.4;
  const MotMetrics m = EvaluateMot(gt, hyp, o);
  // 4 misses and 4 false positives: MOTA = 1 - 8/4 = -1; no match: MOTP is
  // the threshold by convention; HOTA 0.
  EXPECT_NEAR(m.mota, -1.0, kTol);
  EXPECT_NEAR(m.motp_m, 0.4, kTol);
  EXPECT_NEAR(m.idf1, 0.0, kTol);
  EXPECT_NEAR(m.hota, 0.0, kTol);
  EXPECT_EQ(m.mostly_lost, 1u);
}

// No track at all: every person missed; no NaN anywhere.
TEST(MotEvaluation, NoHypothesisGivesZerosNotNan) {
  std::vector<TrackPoint> gt;
  AddTrack(&gt, 1, 0, 0, 0, 3);
  const MotMetrics m = EvaluateMot(gt, {});
  EXPECT_NEAR(m.mota, 0.0, kTol);
  EXPECT_NEAR(m.motp_m, 0.5, kTol);
  EXPECT_NEAR(m.idf1, 0.0, kTol);
  EXPECT_NEAR(m.idp, 0.0, kTol);
  EXPECT_NEAR(m.hota, 0.0, kTol);
  EXPECT_NEAR(m.loca, 1.0, kTol);
  EXPECT_EQ(m.misses, 4u);
}

TEST(MotEvaluation, TrackTimesMatchWithinTheTolerance) {
  std::vector<TrackPoint> gt, hyp;
  AddTrack(&gt, 1, 0, 0, 0, 3);
  for (int t = 0; t <= 3; ++t) hyp.push_back({t + (t % 2 ? 4e-4 : -4e-4), 10, {0.0, 0.0}});
  const MotMetrics m = EvaluateMot(gt, hyp);
  EXPECT_EQ(m.matches, 4u);
  EXPECT_EQ(m.frames, 4u);
  // A ground-truth frame with no track row: all its people missed.
  hyp.pop_back();
  EXPECT_EQ(EvaluateMot(gt, hyp).misses, 1u);
}

TEST(MotEvaluation, TrackAtATimeWithoutGroundTruthIsRefusedUnlessIgnored) {
  std::vector<TrackPoint> gt, hyp;
  AddTrack(&gt, 1, 0, 0, 0, 3);
  AddTrack(&hyp, 10, 0, 0, 0, 3);
  hyp.push_back({1.5, 10, {0.0, 0.0}});
  try {
    EvaluateMot(gt, hyp);
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("hypothesis point 4"), std::string::npos) << what;
    EXPECT_NE(what.find("1.500000"), std::string::npos) << what;
  }
  MotEvaluationOptions o;
  o.unmatched_track_times = UnmatchedTrackTimes::kIgnore;
  const MotMetrics m = EvaluateMot(gt, hyp, o);
  EXPECT_EQ(m.ignored_hyp_points, 1u);
  EXPECT_EQ(m.hyp_points, 4u);
  EXPECT_NEAR(m.mota, 1.0, kTol);
  EXPECT_NE(m.BriefReport().find("1 hypothesis points near no GT frame ignored"),
            std::string::npos);
}

// Person 1 over frames 0..3 tracked exactly by 10, and 10 again at t 1.5
// s where the ground truth has no row; as a frame without ground truth that
// point is a false positive: MOTA = 1 - 1/4; IDTP = 4 of 5 hypothesis
// points, IDF1 = 8 / 9; HOTA: DetA = 4 / (4 + 5 - 4) = 0.8, AssA = 4^2 /
// (4 + 5 - 4) / 4 = 0.8 (track 10 has 5 points), HOTA = 0.8.
TEST(MotEvaluation, TrackTimesWithoutGroundTruthCanBeFalsePositives) {
  std::vector<TrackPoint> gt, hyp;
  AddTrack(&gt, 1, 0, 0, 0, 3);
  AddTrack(&hyp, 10, 0, 0, 0, 3);
  hyp.push_back({1.5, 10, {0.0, 0.0}});
  MotEvaluationOptions o;
  o.unmatched_track_times = UnmatchedTrackTimes::kFalsePositives;
  const MotMetrics m = EvaluateMot(gt, hyp, o);
  EXPECT_EQ(m.frames, 4u);
  EXPECT_EQ(m.hyp_only_frames, 1u);
  EXPECT_EQ(m.hyp_points, 5u);
  EXPECT_EQ(m.false_positives, 1u);
  EXPECT_EQ(m.id_switches, 0u);
  EXPECT_NEAR(m.mota, 0.75, kTol);
  EXPECT_NEAR(m.idf1, 8.0 / 9.0, kTol);
  EXPECT_NEAR(m.deta, 0.8, kTol);
  EXPECT_NEAR(m.assa, 0.8, kTol);
  EXPECT_NEAR(m.hota, 0.8, kTol);
}

TEST(UnmatchedTrackTimes, NamesRoundTripAndUnknownNamesAreRefused) {
  for (UnmatchedTrackTimes v : {UnmatchedTrackTimes::kRefuse,
                                UnmatchedTrackTimes::kIgnore,
                                UnmatchedTrackTimes::kFalsePositives}) {
    EXPECT_EQ(UnmatchedTrackTimesFromString(ToString(v)), v);
  }
  EXPECT_EQ(ToString(UnmatchedTrackTimes::kFalsePositives), "false-positives");
  EXPECT_THROW(UnmatchedTrackTimesFromString("drop"), InputError);
}

TEST(MotEvaluation, BadInputIsRefusedWithTheReason) {
  std::vector<TrackPoint> gt, hyp;
  AddTrack(&gt, 1, 0, 0, 0, 3);
  AddTrack(&hyp, 10, 0, 0, 0, 3);
  auto expect_error = [](const std::vector<TrackPoint>& g,
                         const std::vector<TrackPoint>& h,
                         const std::string& part) {
    try {
      EvaluateMot(g, h);
      ADD_FAILURE() << "no throw for " << part;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expect_error({}, hyp, "no point");
  auto bad = hyp;
  bad[2].p.x() = std::nan("");
  expect_error(gt, bad, "hypothesis point 2");
  bad = gt;
  bad[1].t = std::numeric_limits<double>::infinity();
  expect_error(bad, hyp, "ground-truth point 1");
  bad = hyp;
  bad.push_back({2.0, 10, {1.0, 1.0}});
  expect_error(gt, bad, "twice in the frame");
  bad = gt;
  bad.push_back({2.0, 1, {1.0, 1.0}});
  expect_error(bad, hyp, "twice in the frame");
  // Ground-truth times chained within 1 ms but spanning 1.6 ms.
  const std::vector<TrackPoint> chained = {
      {0.0, 1, {0, 0}}, {0.0008, 2, {3, 0}}, {0.0016, 3, {6, 0}}};
  expect_error(chained, {}, "span more than");
}

// The metrics do not depend on the order of the points.
TEST(MotEvaluation, OrderOfPointsDoesNotMatter) {
  std::vector<TrackPoint> gt, hyp;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.15);
  for (int id = 0; id < 6; ++id) {
    for (int t = 0; t < 30; ++t) {
      const Eigen::Vector2d p(0.1 * t + id * 0.7, 0.5 * id);
      gt.push_back({0.1 * t, id, p});
      if ((t + id) % 7 == 0) continue;                           // gaps
      const int track = t < 15 || id % 2 ? 100 + id : 200 + id;  // switches
      hyp.push_back({0.1 * t, track, p + Eigen::Vector2d(noise(rng), noise(rng))});
    }
  }
  const MotMetrics a = EvaluateMot(gt, hyp);
  std::shuffle(gt.begin(), gt.end(), rng);
  std::shuffle(hyp.begin(), hyp.end(), rng);
  const MotMetrics b = EvaluateMot(gt, hyp);
  EXPECT_NEAR(a.mota, b.mota, 1e-12);
  EXPECT_NEAR(a.motp_m, b.motp_m, 1e-12);
  EXPECT_NEAR(a.idf1, b.idf1, 1e-12);
  EXPECT_NEAR(a.hota, b.hota, 1e-12);
  EXPECT_EQ(a.id_switches, b.id_switches);
  EXPECT_EQ(a.fragmentations, b.fragmentations);
  // Ranges that hold for any input.
  EXPECT_LE(a.mota, 1.0);
  for (double v : {a.idf1, a.idp, a.idr, a.hota, a.deta, a.assa, a.loca}) {
    EXPECT_GE(v, 0.0);
    EXPECT_LE(v, 1.0);
  }
  EXPECT_EQ(a.matches + a.misses, a.gt_points);
  EXPECT_EQ(a.matches + a.false_positives, a.hyp_points);
  EXPECT_EQ(a.mostly_tracked + a.partially_tracked + a.mostly_lost, a.gt_tracks);
}

}  // namespace
}  // namespace bcm::evaluation
