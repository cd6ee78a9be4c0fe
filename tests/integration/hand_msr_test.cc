// Hand behavior identification (22 LMA features, per-feature similarity,
// Sugeno lambda-fuzzy integral) on the real MSR Action3D skeletons, the
// protocol of `bcm hand eval` and docs/hand-behavior.md: hand-5, train on
// s01, s03, s05, test on s07, s09, every 1 s interval; and the
// leave-one-subject-out over the training subjects; the defaults (design D)
// and the opt-in LOSO design.
#include <numeric>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/evaluation/datasets/msr_action3d_reader.h"
#include "bcm/evaluation/hand/hand_evaluation.h"
#include "bcm/evaluation/hand/hand_reference_classifiers.h"

#include "testing/test_data.h"

namespace bcm::perception {
namespace {

std::vector<evaluation::LabelledSkeletonSequence> Load(const std::vector<int>& subjects) {
  evaluation::MsrAction3dOptions o;
  o.actions = evaluation::MsrActionSetActions(evaluation::MsrActionSet::kHand5);
  o.subjects = subjects;
  return evaluation::LabelMsrAction3d(
      evaluation::LoadMsrAction3d(bcm::testing::SharedData("skeletons/msr_action3d"), o));
}

// The pooled leave-one-training-subject-out (LOSO) accuracy over s01, s03,
// s05 (train on two, test on the third; no test subject used).
double Loso(const evaluation::HandEvaluationOptions& options,
            std::size_t* correct,
            std::size_t* intervals) {
  *correct = 0;
  *intervals = 0;
  for (int held : {1, 3, 5}) {
    std::vector<int> rest;
    for (int s : {1, 3, 5}) {
      if (s != held) rest.push_back(s);
    }
    const evaluation::HandEvaluation e = EvaluateHandBehaviors(Load(rest), Load({held}), options);
    *correct += e.correct;
    *intervals += e.intervals;
  }
  return static_cast<double>(*correct) / static_cast<double>(*intervals);
}

// The LOSO design of docs/hand-behavior.md (opt-in; it won the LOSO but not
// the held-out split).
evaluation::HandEvaluationOptions LosoDesign() {
  return evaluation::HandEvaluationOptions::LosoDesign();
}

TEST(HandMsrAction3d, Hand5HeldOutSubjectsDefaultsAreDesignD) {
  const auto train = Load({1, 3, 5});
  const auto test = Load({7, 9});
  ASSERT_EQ(train.size(), 45u);
  ASSERT_EQ(test.size(), 30u);
  EXPECT_EQ(train.front().group, "s01");
  const evaluation::HandEvaluation e = EvaluateHandBehaviors(train, test);
  EXPECT_EQ(e.labels, (std::vector<std::string>{"a01", "a03", "a05", "a06", "a10"}));
  EXPECT_EQ(e.intervals, 249u);
  std::size_t counted = 0;
  for (std::size_t i = 0; i < e.labels.size(); ++i) {
    counted += std::accumulate(e.confusion[i].begin(), e.confusion[i].end(), std::size_t{0}) +
               e.unidentified[i];
  }
  EXPECT_EQ(counted, e.intervals);
  // The defaults (D): no LOSO densities, no tempo copies, F-scores to sum 3.
  EXPECT_EQ(e.loso_densities.groups, 0u);
  EXPECT_EQ(e.recordings_time_scaled, 0u);
  double sum = 0.0;
  for (double g : e.densities_used) sum += g;
  EXPECT_NEAR(sum, 3.0, 1e-9);
  // docs/hand-behavior.md: 0.695 (173/249) per interval, 0.800 (24/30) per sequence.
  EXPECT_EQ(e.correct, 173u) << e.BriefReport();
  EXPECT_EQ(e.sequences_correct, 24u) << e.BriefReport();
  EXPECT_EQ(e.sequences, 30u);

  // The landed form (scale quantile 0.5, raw F-scores) is far worse: 0.562.
  evaluation::HandEvaluationOptions paper;
  paper.scale_quantile = 0.5;
  paper.density_sum = 0.0;
  const evaluation::HandEvaluation p = EvaluateHandBehaviors(train, test, paper);
  EXPECT_GT(e.accuracy, p.accuracy + 0.08) << p.BriefReport();

  // The LOSO design through its options: 0.522 (130/249), 0.667 (20/30).
  const evaluation::HandEvaluation l = EvaluateHandBehaviors(train, test, LosoDesign());
  EXPECT_EQ(l.loso_densities.groups, 3u);
  EXPECT_GT(l.recordings_time_scaled, 0u);
  EXPECT_EQ(l.correct, 130u) << l.BriefReport();
  EXPECT_EQ(l.sequences_correct, 20u) << l.BriefReport();
}

TEST(HandMsrAction3d, LeaveOneTrainingSubjectOutMatchesTheDocs) {
  // docs/hand-behavior.md: the LOSO ranks the LOSO design above D (0.581
  // against 0.460), the held-out split the other way round (above).
  std::size_t correct = 0, intervals = 0;
  const double d = Loso(evaluation::HandEvaluationOptions{}, &correct, &intervals);
  EXPECT_EQ(intervals, 389u);
  EXPECT_EQ(correct, 179u) << d;
  const double loso = Loso(LosoDesign(), &correct, &intervals);
  EXPECT_EQ(intervals, 389u);
  EXPECT_EQ(correct, 226u) << loso;
  EXPECT_GT(loso, d + 0.08);
}

TEST(HandMsrAction3d, GenericClassifiersOnTheSameIntervalsDoNoBetterThanTheIdentifier) {
  // docs/hand-behavior.md, "What the 22 features of a 1 s interval allow":
  // learnt classifiers on exactly the identifier's intervals (22 features x
  // 5 samples) reach 0.60-0.69 on the held-out split, the fuzzy integral
  // (D) 0.695: the representation, not the fusion, holds it below 0.85.
  const auto train = Load({1, 3, 5});
  const auto test = Load({7, 9});
  const evaluation::HandEvaluation d = EvaluateHandBehaviors(train, test);
  evaluation::IntervalClassifier::Options knn;
  const evaluation::IntervalClassifierEvaluation n =
      EvaluateIntervalClassifier(train, test, {}, knn);
  EXPECT_EQ(n.scores.intervals, d.intervals);  // the same 249 intervals
  EXPECT_EQ(n.train_intervals, 389u);
  EXPECT_EQ(n.dimensions_used, 110u);
  EXPECT_EQ(n.scores.correct, 172u);
  EXPECT_EQ(n.scores.sequences_correct, 26u);
  evaluation::IntervalClassifier::Options lda;
  lda.method = evaluation::IntervalClassifierMethod::kShrinkageLda;
  lda.shrinkage = 0.1;
  const evaluation::IntervalClassifierEvaluation l =
      EvaluateIntervalClassifier(train, test, {}, lda);
  EXPECT_EQ(l.scores.correct, 168u);
  evaluation::IntervalClassifier::Options softmax;
  softmax.method = evaluation::IntervalClassifierMethod::kSoftmax;
  softmax.l2 = 0.01;
  const evaluation::IntervalClassifierEvaluation m =
      EvaluateIntervalClassifier(train, test, {}, softmax);
  EXPECT_EQ(m.scores.correct, 162u);
  for (const auto* e : {&n, &l, &m}) {
    EXPECT_LE(e->scores.accuracy, d.accuracy);
    std::size_t total = 0;
    for (const auto& row : e->scores.confusion)
      total += std::accumulate(row.begin(), row.end(), std::size_t{0});
    EXPECT_EQ(total, e->scores.intervals);
  }
}

}  // namespace
}  // namespace bcm::perception
