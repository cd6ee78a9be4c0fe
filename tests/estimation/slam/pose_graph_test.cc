#include "bcm/estimation/slam/pose_graph.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "bcm/core/error.h"

namespace bcm::estimation {
namespace {

// A 4 m x 4 m square driven in 1 m steps: 17 poses, pose 16 back at pose 0.
std::vector<Pose2> SquareTruth() {
  std::vector<Pose2> truth = {Pose2()};
  for (int side = 0; side < 4; ++side) {
    for (int step = 0; step < 4; ++step) {
      const double turn = step == 3 ? M_PI / 2 : 0.0;
      truth.push_back(truth.back() * Pose2(1.0, 0.0, turn));
    }
  }
  return truth;
}

Eigen::Matrix3d Information(double sigma_xy_m, double sigma_theta_rad) {
  return Eigen::Vector3d(1 / (sigma_xy_m * sigma_xy_m),
                         1 / (sigma_xy_m * sigma_xy_m),
                         1 / (sigma_theta_rad * sigma_theta_rad))
      .asDiagonal();
}

// Odometry with noise and a heading bias (0.02 rad per step), so that dead
// reckoning ends ~0.9 m off while the loop closure is exact.
struct SquareProblem {
  std::vector<Pose2> truth = SquareTruth();
  std::vector<Pose2> odometry;  // T_i_i+1 measured
  std::vector<Pose2> dead_reckoning;
};

SquareProblem MakeSquareProblem(unsigned seed) {
  SquareProblem p;
  std::mt19937 rng(seed);
  std::normal_distribution<double> n_xy(0.0, 0.02), n_th(0.0, 0.005);
  p.dead_reckoning.push_back(Pose2());
  for (std::size_t i = 0; i + 1 < p.truth.size(); ++i) {
    const Pose2 true_step = p.truth[i].between(p.truth[i + 1]);
    const Pose2 z = true_step * Pose2(n_xy(rng), n_xy(rng), 0.02 + n_th(rng));
    p.odometry.push_back(z);
    p.dead_reckoning.push_back(p.dead_reckoning.back() * z);
  }
  return p;
}

void BuildSquareGraph(const SquareProblem& p, PoseGraph* graph, bool with_prior) {
  for (std::size_t i = 0; i < p.truth.size(); ++i) graph->AddPose(i, p.dead_reckoning[i]);
  if (with_prior) graph->AddPrior(0, Pose2(), Information(1e-3, 1e-3));
  for (std::size_t i = 0; i < p.odometry.size(); ++i) {
    graph->AddBetween(i, i + 1, p.odometry[i], Information(0.05, 0.03), ConstraintKind::kOdometry);
  }
}

double MaxPositionError(const std::map<std::int64_t, Pose2>& poses,
                        const std::vector<Pose2>& truth) {
  double worst = 0.0;
  for (const auto& [id, pose] : poses) {
    worst = std::max(worst, (pose.translation() - truth[id].translation()).norm());
  }
  return worst;
}

TEST(PoseGraph, SquareLoopIsCorrectedByOneLoopClosure) {
  const SquareProblem p = MakeSquareProblem(42);
  PoseGraph graph;
  BuildSquareGraph(p, &graph, /*with_prior=*/true);
  const double before = MaxPositionError(graph.poses(), p.truth);
  // The loop closure: pose 16 is pose 0 (measured exactly, as a scan match would).
  graph.AddBetween(0, 16, Pose2(), Information(0.01, 0.005), ConstraintKind::kLoopClosure);
  const PoseGraph::Summary s = graph.Solve();
  ASSERT_TRUE(s.usable()) << s.BriefReport() << "\n" << s.ceres_report;
  EXPECT_EQ(s.termination, SolveTermination::kConverged) << s.message;
  EXPECT_LT(s.final_cost, s.initial_cost);
  EXPECT_EQ(s.poses, 17u);
  EXPECT_EQ(s.constraints, 18u);  // 16 odometry + 1 loop + 1 prior
  const double after = MaxPositionError(graph.poses(), p.truth);
  std::cout << "max position error: dead reckoning " << before << " m, optimised " << after
            << " m; " << s.BriefReport() << "\n";
  EXPECT_GT(before, 0.5);
  EXPECT_LT(after, 0.1);
  // The gauge: the prior holds pose 0 at the origin.
  EXPECT_LT(graph.pose(0).translation().norm(), 1e-3);
  EXPECT_LT(std::abs(graph.pose(0).theta()), 1e-3);
  for (std::size_t i = 0; i < p.truth.size(); ++i) {
    EXPECT_LT(std::abs(WrapAngle(graph.pose(i).theta() - p.truth[i].theta())), 0.03) << i;
  }
}

TEST(PoseGraph, SolveWithinABudgetStopsEarlyAndRejectsABadBudget) {
  const SquareProblem p = MakeSquareProblem(42);
  PoseGraph graph;
  BuildSquareGraph(p, &graph, /*with_prior=*/true);
  graph.AddBetween(0, 16, Pose2(), Information(0.01, 0.005), ConstraintKind::kLoopClosure);
  const std::map<std::int64_t, Pose2> before = graph.poses();
  PoseGraph::SolveBudget bad;
  bad.max_iterations = 0;
  try {
    (void)graph.Solve(bad);
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_iterations 0"), std::string::npos) << e.what();
  }
  bad = PoseGraph::SolveBudget();
  bad.max_solver_time_s = 0.0;
  EXPECT_THROW((void)graph.Solve(bad), std::invalid_argument);
  bad = PoseGraph::SolveBudget();
  bad.function_tolerance = NAN;
  EXPECT_THROW((void)graph.Solve(bad), std::invalid_argument);
  EXPECT_EQ(graph.poses(), before);  // a rejected budget changes nothing

  PoseGraph::SolveBudget one;
  one.max_iterations = 1;
  const PoseGraph::Summary s1 = graph.Solve(one);
  EXPECT_EQ(s1.termination, SolveTermination::kNoConvergence) << s1.BriefReport();
  EXPECT_LE(s1.iterations, 1);
  EXPECT_LT(s1.final_cost, s1.initial_cost);
  // Warm-started from there, the full solve converges to the same optimum
  // as a solve from scratch.
  const PoseGraph::Summary s2 = graph.Solve();
  EXPECT_EQ(s2.termination, SolveTermination::kConverged) << s2.BriefReport();
  PoseGraph fresh;
  BuildSquareGraph(p, &fresh, /*with_prior=*/true);
  fresh.AddBetween(0, 16, Pose2(), Information(0.01, 0.005), ConstraintKind::kLoopClosure);
  (void)fresh.Solve();
  for (std::size_t i = 0; i < p.truth.size(); ++i) {
    EXPECT_NEAR((graph.pose(i).translation() - fresh.pose(i).translation()).norm(), 0.0, 1e-4);
  }
}

TEST(PoseGraph, CovarianceIsRankDeficientWithoutPriorAndGrowsAlongTheChain) {
  const SquareProblem p = MakeSquareProblem(1);
  PoseGraph free_graph;
  BuildSquareGraph(p, &free_graph, /*with_prior=*/false);
  ASSERT_TRUE(free_graph.Solve().usable());
  const PoseCovariance free_cov = free_graph.Covariance(5);
  EXPECT_FALSE(free_cov.ok);
  EXPECT_NE(free_cov.message.find("rank-deficient"), std::string::npos) << free_cov.message;
  EXPECT_TRUE(free_cov.covariance.isZero());

  PoseGraph graph;
  BuildSquareGraph(p, &graph, /*with_prior=*/true);
  ASSERT_TRUE(graph.Solve().usable());
  const PoseCovariance c1 = graph.Covariance(1);
  const PoseCovariance c8 = graph.Covariance(8);
  ASSERT_TRUE(c1.ok) << c1.message;
  ASSERT_TRUE(c8.ok) << c8.message;
  // One odometry step from a tight prior: theta variance ~ 0.03^2.
  EXPECT_NEAR(c1.covariance(2, 2), 0.03 * 0.03 + 1e-6, 1e-6);
  EXPECT_GT(c8.covariance.trace(), 5 * c1.covariance.trace());
  EXPECT_LT((c8.covariance - c8.covariance.transpose()).norm(), 1e-12);
  EXPECT_GT(c8.covariance.eigenvalues().real().minCoeff(), 0.0);
}

TEST(PoseGraph, RobustLossLimitsAWrongLoopClosure) {
  // A false loop closure claims pose 8 (the far corner) is at pose 0.
  auto solve = [](RobustLoss loss) {
    const SquareProblem p = MakeSquareProblem(3);
    PoseGraph::Options o;
    o.loop_closure_loss = loss;
    PoseGraph graph(o);
    BuildSquareGraph(p, &graph, true);
    graph.AddBetween(0, 16, Pose2(), Information(0.01, 0.005), ConstraintKind::kLoopClosure);
    graph.AddBetween(0, 8, Pose2(), Information(0.05, 0.03), ConstraintKind::kLoopClosure);
    EXPECT_TRUE(graph.Solve().usable());
    return MaxPositionError(graph.poses(), p.truth);
  };
  const double plain = solve(RobustLoss::kNone);
  const double cauchy = solve(RobustLoss::kCauchy);
  std::cout << "max error with a false loop: none " << plain << " m, cauchy " << cauchy << " m\n";
  EXPECT_GT(plain, 1.0);
  EXPECT_LT(cauchy, 0.5 * plain);
}

TEST(PoseGraph, ConstantPoseStaysAndEmptyGraphSaysSo) {
  PoseGraph empty;
  EXPECT_EQ(empty.Solve().termination, SolveTermination::kEmpty);
  PoseGraph graph;
  graph.AddPose(0, Pose2(1.0, 2.0, 0.5));
  graph.AddPose(1, Pose2());
  graph.SetPoseConstant(0, true);
  graph.AddBetween(0, 1, Pose2(1.0, 0.0, 0.0), Information(0.1, 0.1), ConstraintKind::kOdometry);
  const PoseGraph::Summary s = graph.Solve();
  ASSERT_TRUE(s.usable()) << s.BriefReport();
  EXPECT_EQ(graph.pose(0), Pose2(1.0, 2.0, 0.5));
  const Pose2 expected = Pose2(1.0, 2.0, 0.5) * Pose2(1.0, 0.0, 0.0);
  EXPECT_NEAR(graph.pose(1).x(), expected.x(), 1e-6);
  EXPECT_NEAR(graph.pose(1).y(), expected.y(), 1e-6);
  EXPECT_EQ(graph.num_constraints(ConstraintKind::kOdometry), 1u);
  EXPECT_EQ(graph.num_constraints(ConstraintKind::kLoopClosure), 0u);
  const PoseCovariance c = graph.Covariance(1);
  ASSERT_TRUE(c.ok) << c.message;
  EXPECT_NEAR(c.covariance(2, 2), 0.01, 1e-9);
}

TEST(PoseGraph, BadInputThrowsAndLeavesTheGraphUnchanged) {
  PoseGraph graph;
  graph.AddPose(0, Pose2());
  graph.AddPose(1, Pose2(1.0, 0.0, 0.0));
  const Eigen::Matrix3d good = Information(0.1, 0.1);
  Eigen::Matrix3d asym = good;
  asym(0, 1) = 3.0;
  const Eigen::Matrix3d indefinite = Eigen::Vector3d(1.0, -1.0, 1.0).asDiagonal();
  auto expect_throw = [&](const std::function<void()>& f, const std::string& part) {
    try {
      f();
      ADD_FAILURE() << "no throw, expected '" << part << "'";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
    EXPECT_EQ(graph.num_poses(), 2u);
    EXPECT_EQ(graph.num_constraints(ConstraintKind::kOdometry), 0u);
    EXPECT_EQ(graph.num_priors(), 0u);
  };
  expect_throw([&] { graph.AddPose(1, Pose2()); }, "already exists");
  expect_throw([&] { graph.AddPose(2, Pose2(NAN, 0.0, 0.0)); }, "not finite");
  expect_throw([&] { graph.AddBetween(0, 7, Pose2(), good, ConstraintKind::kOdometry); },
               "unknown pose id 7");
  expect_throw([&] { graph.AddBetween(1, 1, Pose2(), good, ConstraintKind::kOdometry); },
               "two different poses");
  expect_throw([&] { graph.AddBetween(0, 1, Pose2(), asym, ConstraintKind::kOdometry); },
               "symmetric and positive definite");
  expect_throw([&] { graph.AddBetween(0, 1, Pose2(), indefinite, ConstraintKind::kOdometry); },
               "positive definite");
  expect_throw(
      [&] { graph.AddBetween(0, 1, Pose2(0.0, INFINITY, 0.0), good, ConstraintKind::kOdometry); },
      "not finite");
  expect_throw([&] { graph.AddPrior(3, Pose2(), good); }, "unknown pose id 3");
  expect_throw([&] { graph.AddPrior(0, Pose2(), Eigen::Matrix3d::Zero()); }, "positive definite");
  expect_throw([&] { graph.SetPoseConstant(9, true); }, "unknown pose id 9");
  expect_throw([&] { (void)graph.Covariance(9); }, "unknown pose id 9");
  expect_throw([&] { (void)graph.pose(9); }, "unknown pose id 9");
  EXPECT_EQ(graph.pose(1), Pose2(1.0, 0.0, 0.0));
}

TEST(PoseGraphOptions, DefaultsAreValidAndEachBadFieldIsRejected) {
  std::string why;
  EXPECT_TRUE(PoseGraph::Options().IsValid(&why)) << why;
  struct Case {
    std::function<void(PoseGraph::Options*)> change;
    const char* field;
  };
  const std::vector<Case> cases = {
      {[](PoseGraph::Options* o) { o->loop_closure_loss_scale = 0.0; }, "loop_closure_loss_scale"},
      {[](PoseGraph::Options* o) { o->loop_closure_loss_scale = NAN; }, "loop_closure_loss_scale"},
      {[](PoseGraph::Options* o) { o->max_iterations = 0; }, "max_iterations"},
      {[](PoseGraph::Options* o) { o->max_solver_time_s = -1.0; }, "max_solver_time_s"},
      {[](PoseGraph::Options* o) { o->function_tolerance = 0.0; }, "function_tolerance"},
      {[](PoseGraph::Options* o) { o->num_threads = 0; }, "num_threads"},
  };
  for (const Case& c : cases) {
    PoseGraph::Options o;
    c.change(&o);
    EXPECT_FALSE(o.IsValid(&why)) << c.field;
    EXPECT_NE(why.find(c.field), std::string::npos) << why;
    EXPECT_THROW(PoseGraph{o}, std::invalid_argument);
  }
}

TEST(PoseGraphEnums, ToStringAndFromStringRoundTrip) {
  for (ConstraintKind k :
       {ConstraintKind::kOdometry, ConstraintKind::kScanMatch, ConstraintKind::kLoopClosure}) {
    EXPECT_EQ(ConstraintKindFromString(ToString(k)), k);
  }
  for (RobustLoss l : {RobustLoss::kNone, RobustLoss::kHuber, RobustLoss::kCauchy}) {
    EXPECT_EQ(RobustLossFromString(ToString(l)), l);
  }
  EXPECT_THROW(ConstraintKindFromString("loop"), InputError);
  EXPECT_THROW(RobustLossFromString("tukey"), InputError);
}

}  // namespace
}  // namespace bcm::estimation
