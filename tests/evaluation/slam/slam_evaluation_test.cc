#include "bcm/evaluation/slam/slam_evaluation.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

namespace bcm::evaluation {
namespace {

TEST(ScoreRelations, MatchesAHandComputedExample) {
  // Three scans. Truth: scan 1 is 1 m ahead of scan 0; scan 2 is scan 0
  // turned by 90 degrees.
  std::vector<Relation> relations(2);
  relations[0].T_1_2 = estimation::Pose2(1.0, 0.0, 0.0);
  relations[1].T_1_2 = estimation::Pose2(0.0, 0.0, M_PI / 2);
  // Estimate: scan 0 at (2, 3, 90 deg); scan 1 placed 1.3 m ahead and 0.4 m
  // left of it, turned 0.1 rad; scan 2 turned by 90 deg + 0.05 rad.
  const estimation::Pose2 T0(2.0, 3.0, M_PI / 2);
  const std::vector<estimation::Pose2> T_world_scan = {
      T0, T0 * estimation::Pose2(1.3, 0.4, 0.1), T0 * estimation::Pose2(0.0, 0.0, M_PI / 2 + 0.05)};
  const std::vector<RelationMatch> matches = {{0, 0, 1}, {1, 0, 2}};
  const RelationsScore s = ScoreRelations(relations, matches, T_world_scan);
  ASSERT_EQ(s.n, 2u);
  // Relation 0: E = (1,0,0)^-1 (1.3, 0.4, 0.1) = (0.3, 0.4, 0.1): 0.5 m, 0.1 rad.
  // Relation 1: E = (0,0,90deg)^-1 (0,0,90deg+0.05) = (0, 0, 0.05): 0 m, 0.05 rad.
  EXPECT_NEAR(s.trans_error_m[0], 0.5, 1e-12);
  EXPECT_NEAR(s.trans_error_m[1], 0.0, 1e-12);
  EXPECT_NEAR(s.rot_error_deg[0], 0.1 * 180 / M_PI, 1e-9);
  EXPECT_NEAR(s.rot_error_deg[1], 0.05 * 180 / M_PI, 1e-9);
  EXPECT_NEAR(s.trans_mean_m, 0.25, 1e-12);
  EXPECT_NEAR(s.trans_std_m, 0.25, 1e-12);  // population sd of {0.5, 0}
  EXPECT_NEAR(s.rot_mean_deg, 0.075 * 180 / M_PI, 1e-9);
  EXPECT_NEAR(s.rot_std_deg, 0.025 * 180 / M_PI, 1e-9);
  EXPECT_NE(s.BriefReport().find("2 relations: trans 0.2500 +- 0.2500 m"), std::string::npos)
      << s.BriefReport();
}

TEST(ScoreRelations, ErrorIsInTheFrameOfTheTruthNotTheWorld) {
  // The same relative error seen from a rotated start scores the same.
  std::vector<Relation> relations(1);
  relations[0].T_1_2 = estimation::Pose2(2.0, 0.0, 0.3);
  for (double heading : {0.0, 1.0, -2.5, M_PI}) {
    const estimation::Pose2 T0(5.0, -1.0, heading);
    const std::vector<estimation::Pose2> est = {
        T0, T0 * relations[0].T_1_2 * estimation::Pose2(0.0, 0.2, -0.01)};
    const RelationsScore s = ScoreRelations(relations, {{0, 0, 1}}, est);
    EXPECT_NEAR(s.trans_mean_m, 0.2, 1e-12) << heading;
    EXPECT_NEAR(s.rot_mean_deg, 0.01 * 180 / M_PI, 1e-9) << heading;
  }
}

TEST(ScoreRelations, NoMatchIsZeroAndBadIndicesThrow) {
  const std::vector<Relation> relations(1);
  const std::vector<estimation::Pose2> poses(2);
  EXPECT_EQ(ScoreRelations(relations, {}, poses).n, 0u);
  try {
    (void)ScoreRelations(relations, {{0, 0, 5}}, poses);
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("trajectory has 2 poses"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)ScoreRelations(relations, {{3, 0, 1}}, poses), InputError);
  const std::vector<estimation::Pose2> bad = {estimation::Pose2(),
                                              estimation::Pose2(NAN, 0.0, 0.0)};
  EXPECT_THROW((void)ScoreRelations(relations, {{0, 0, 1}}, bad), InputError);
}

TEST(SampleRelations, PairsPosesAFixedPathLengthApart) {
  // A straight line, 0.3 m steps, then a turn in place (no path length).
  std::vector<estimation::Pose2> ref;
  std::vector<double> t;
  for (int i = 0; i < 10; ++i) {
    ref.emplace_back(0.3 * i, 0.0, 0.0);
    t.push_back(i);
  }
  ref.emplace_back(2.7, 0.0, 1.0);
  t.push_back(10);
  const SampledRelations s = SampleRelations(t, ref, {0.5, 2.0});
  // d = 0.5: i -> i + 2 (0.6 m) for i <= 7; i = 8 -> 10 (0.3 m only: the
  // turn adds none, so no relation); d = 2: i -> i + 7 (2.1 m) for i <= 2.
  ASSERT_EQ(s.per_distance, (std::vector<std::size_t>{8, 3}));
  ASSERT_EQ(s.relations.size(), 11u);
  EXPECT_EQ(s.matches[0].scan1, 0u);
  EXPECT_EQ(s.matches[0].scan2, 2u);
  EXPECT_EQ(s.matches[8].scan1, 0u);
  EXPECT_EQ(s.matches[8].scan2, 7u);
  EXPECT_EQ(s.relations[8].t2_s, 7.0);
  EXPECT_NEAR(s.relations[8].T_1_2.x(), 2.1, 1e-12);
  for (std::size_t k = 0; k < s.matches.size(); ++k) EXPECT_EQ(s.matches[k].relation, k);
  // The reference scores zero on its own relations.
  const RelationsScore score = ScoreRelations(s.relations, s.matches, ref);
  EXPECT_EQ(score.n, 11u);
  EXPECT_NEAR(score.trans_mean_m, 0.0, 1e-12);
  EXPECT_THROW(SampleRelations(t, ref, {0.0}), InputError);
  EXPECT_THROW(SampleRelations({1.0}, ref, {1.0}), InputError);
}

}  // namespace
}  // namespace bcm::evaluation
