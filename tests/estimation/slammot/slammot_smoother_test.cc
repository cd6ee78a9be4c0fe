// SlammotSmoother: the fixed-lag smoother against the batch solution on a
// linear-Gaussian problem (mean and marginal covariance, 1e-6), accuracy on
// a nonlinear simulated run, bounded window, motion modes, prediction,
// options and every bad-input path (InputError, state unchanged).
#include "bcm/estimation/slammot/slammot_smoother.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <gtest/gtest.h>

#include "bcm/core/error.h"

namespace bcm::estimation {
namespace {

using Options = SlammotSmoother::Options;

struct Obs {
  int id = 0;
  Eigen::Vector2d z_base;
};

struct SimStep {
  double t = 0.0;
  Pose2 truth;
  Pose2 odometry;  // noisy T_prev_curr (unused at step 0)
  bool has_pose_obs = false;
  Pose2 pose_obs;
  std::vector<Obs> obs;
  std::vector<int> coast;                       // alive, not observed
  std::vector<int> end;                         // ended after this step
  std::map<int, Eigen::Vector2d> people_truth;  // every person with a state here
};

struct SimConfig {
  int steps = 60;
  int people = 3;
  double dt = 0.1;
  double odo_sd_xy = 0.02, odo_sd_theta = 0.01;
  double obs_sd = 0.05;
  double accel_sd = 0.5;
  double turn_rate = 0.2;  // rad/s
  int pose_obs_every = 10;
  unsigned seed = 1;
};

const Eigen::Matrix3d OdometryCovariance(const SimConfig& c) {
  return Eigen::Vector3d(
             c.odo_sd_xy * c.odo_sd_xy, c.odo_sd_xy * c.odo_sd_xy, c.odo_sd_theta * c.odo_sd_theta)
      .asDiagonal();
}

// A robot driving an arc through a crowd: person k appears at step 4k (near
// the robot) and walks with white-noise acceleration; observed with
// probability 0.8 per step, otherwise coasting; person 0 ends at half time
// and person 100 appears after it.
std::vector<SimStep> Simulate(const SimConfig& c) {
  std::mt19937 rng(c.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<SimStep> out;
  Pose2 truth(0.0, 0.0, 0.3);
  std::map<int, Eigen::Vector4d> people;  // truth (p, v)
  std::map<int, int> born;
  std::map<int, Eigen::Vector2d> offsets;  // place in the robot frame
  std::vector<int> ids;
  for (int k = 0; k < c.people; ++k) ids.push_back(k);
  ids.push_back(100);
  for (int i = 0; i < c.steps; ++i) {
    SimStep s;
    s.t = 10.0 + i * c.dt;
    if (i > 0) {
      const Pose2 motion(0.5 * c.dt, 0.0, c.turn_rate * c.dt);
      truth = truth * motion;
      s.odometry = Pose2(motion.x() + c.odo_sd_xy * n01(rng),
                         motion.y() + c.odo_sd_xy * n01(rng),
                         motion.theta() + c.odo_sd_theta * n01(rng));
    }
    s.truth = truth;
    if (c.pose_obs_every > 0 && i > 0 && i % c.pose_obs_every == 0) {
      s.has_pose_obs = true;
      s.pose_obs = Pose2(truth.x() + 0.05 * n01(rng),
                         truth.y() + 0.05 * n01(rng),
                         truth.theta() + 0.02 * n01(rng));
    }
    for (int id : ids) {
      const int birth = id == 100 ? c.steps / 2 + 2 : 4 * id;
      const bool ended_before = id == 0 && i > c.steps / 2;
      if (i < birth || ended_before) continue;
      auto it = people.find(id);
      if (it == people.end()) {
        const Eigen::Vector2d offset(2.0 + 0.5 * (id % 3), -2.0 + 1.3 * (id % 4));
        offsets[id] = offset;
        const Eigen::Vector2d p = truth * offset;
        it =
            people.emplace(id, Eigen::Vector4d(p.x(), p.y(), 0.3 * n01(rng), 0.3 * n01(rng))).first;
        born[id] = i;
      } else {
        // A tour group: each person is pulled towards their place beside the
        // robot (spring and damping, so that speeds stay human) and pushed
        // by white acceleration noise, not the smoother's motion model.
        const Eigen::Vector2d place = truth * offsets.at(id);
        Eigen::Vector4d& x = it->second;
        const Eigen::Vector2d accel =
            -0.3 * (x.head<2>() - place) - 0.8 * x.tail<2>() +
            c.accel_sd / std::sqrt(c.dt) * Eigen::Vector2d(n01(rng), n01(rng));
        x.head<2>() += c.dt * x.tail<2>() + 0.5 * c.dt * c.dt * accel;
        x.tail<2>() += c.dt * accel;
      }
      const Eigen::Vector2d p_map = it->second.head<2>();
      s.people_truth[id] = p_map;
      const bool first = born[id] == i;
      if (first || u01(rng) < 0.8) {
        const Eigen::Vector2d z =
            truth.inverse() * p_map + Eigen::Vector2d(c.obs_sd * n01(rng), c.obs_sd * n01(rng));
        s.obs.push_back({id, z});
      } else {
        s.coast.push_back(id);
      }
      if (id == 0 && i == c.steps / 2) s.end.push_back(id);
    }
    out.push_back(s);
  }
  return out;
}

void Feed(SlammotSmoother* s, const SimConfig& c, const SimStep& step, bool first) {
  if (first) {
    s->Initialize(step.t, step.truth, Eigen::Vector3d(1e-4, 1e-4, 1e-4).asDiagonal());
  } else {
    s->AddRobotStep(step.t, step.odometry, OdometryCovariance(c));
  }
  if (step.has_pose_obs) {
    s->AddRobotPoseObservation(step.pose_obs, Eigen::Vector3d(0.0025, 0.0025, 0.0004).asDiagonal());
  }
  const Eigen::Matrix2d C = c.obs_sd * c.obs_sd * Eigen::Matrix2d::Identity();
  for (const Obs& o : step.obs) s->AddPersonObservation(o.id, o.z_base, C);
  for (int id : step.coast) s->ContinuePerson(id);
  for (int id : step.end) s->EndPerson(id);
}

Options LinearOptions(double window_s) {
  Options o;
  o.window_s = window_s;
  o.fix_robot_heading = true;  // headings held: every factor is linear
  o.person_obs_huber_m = std::numeric_limits<double>::infinity();
  o.max_iterations = 50;
  o.function_tolerance = 1e-15;
  return o;
}

// THE key test: on a linear-Gaussian problem the marginalisation is exact,
// so the fixed-lag estimate of the current step (robot and people) and its
// marginal covariance equal the batch solution's, at every step.
TEST(SlammotSmoother, FixedLagEqualsBatchOnLinearGaussianProblem) {
  SimConfig c;
  c.steps = 50;
  c.people = 3;
  const std::vector<SimStep> sim = Simulate(c);
  SlammotSmoother fixed_lag(LinearOptions(0.5));
  SlammotSmoother batch(LinearOptions(std::numeric_limits<double>::infinity()));
  double max_mean_diff = 0.0, max_cov_diff = 0.0;
  int compared_cov = 0;
  for (std::size_t i = 0; i < sim.size(); ++i) {
    Feed(&fixed_lag, c, sim[i], i == 0);
    Feed(&batch, c, sim[i], i == 0);
    fixed_lag.Update();
    batch.Update();
    const Pose2 a = fixed_lag.RobotPose(), b = batch.RobotPose();
    max_mean_diff = std::max(max_mean_diff, (a.translation() - b.translation()).norm());
    const bool with_cov = i % 7 == 6;
    for (int id : fixed_lag.Tracks()) {
      const auto pa = fixed_lag.Person(id, with_cov), pb = batch.Person(id, with_cov);
      ASSERT_TRUE(pa && pb) << "track " << id;
      ASSERT_EQ(pa->t, pb->t);
      max_mean_diff = std::max(max_mean_diff, (pa->p_map - pb->p_map).norm());
      max_mean_diff = std::max(max_mean_diff, (pa->v_map - pb->v_map).norm());
      if (with_cov) {
        ASSERT_TRUE(pa->has_covariance && pb->has_covariance);
        max_cov_diff =
            std::max(max_cov_diff, (pa->covariance_map - pb->covariance_map).cwiseAbs().maxCoeff());
        ++compared_cov;
      }
    }
    if (with_cov) {
      const Eigen::Matrix3d ca = fixed_lag.RobotCovariance(), cb = batch.RobotCovariance();
      max_cov_diff = std::max(max_cov_diff, (ca - cb).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LT(max_mean_diff, 1e-6);
  EXPECT_LT(max_cov_diff, 1e-6);
  EXPECT_GT(compared_cov, 10);
  // The fixed lag really marginalised (people and robot), the batch did not.
  EXPECT_GT(fixed_lag.summary().marginalized_steps, 40u);
  EXPECT_GT(fixed_lag.summary().tracks_removed, 0u);  // person 0 ended
  EXPECT_EQ(batch.summary().marginalized_steps, 0u);
  EXPECT_LE(fixed_lag.Window().size(), 7u);
  EXPECT_EQ(batch.Window().size(), sim.size());
}

// Guards the test above against comparing one solution with itself: on the
// same linear problem the finalized (past) estimates of the fixed-lag
// smoother differ from the batch's, which also used the data after them;
// TakeFinalized drains.
TEST(SlammotSmoother, FixedLagDiffersFromBatchInThePast) {
  SimConfig c;
  c.steps = 40;
  const std::vector<SimStep> sim = Simulate(c);
  SlammotSmoother fixed_lag(LinearOptions(0.5));
  SlammotSmoother batch(LinearOptions(std::numeric_limits<double>::infinity()));
  for (std::size_t i = 0; i < sim.size(); ++i) {
    Feed(&fixed_lag, c, sim[i], i == 0);
    Feed(&batch, c, sim[i], i == 0);
    fixed_lag.Update();
  }
  batch.Update();
  const auto finalized = fixed_lag.TakeFinalized();
  const auto all = batch.Window();
  ASSERT_FALSE(finalized.empty());
  double diff = 0.0;
  for (const auto& f : finalized) {
    diff =
        std::max(diff, (f.T_map_base.translation() - all[f.index].T_map_base.translation()).norm());
  }
  EXPECT_GT(diff, 1e-4);                           // the batch also used the later data
  EXPECT_TRUE(fixed_lag.TakeFinalized().empty());  // drained
}

double PositionRmse(const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& pairs) {
  double sum = 0.0;
  for (const auto& [a, b] : pairs) sum += (a - b).squaredNorm();
  return std::sqrt(sum / std::max<std::size_t>(1, pairs.size()));
}

// A nonlinear run (the robot turns, headings estimated, Huber loss): the
// online estimates are accurate and the batch smoother is at least as good.
TEST(SlammotSmoother, NonlinearRunOnlineAccurateAndBatchBetter) {
  SimConfig c;
  c.steps = 200;
  c.people = 5;
  c.turn_rate = 0.3;
  c.seed = 3;
  const std::vector<SimStep> sim = Simulate(c);
  Options online_options;  // defaults: 3 s window
  SlammotSmoother online(online_options);
  Options batch_options;
  batch_options.window_s = std::numeric_limits<double>::infinity();
  batch_options.max_iterations = 100;
  SlammotSmoother batch(batch_options);
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> filtered, lagged, smoothed, robot_online,
      robot_batch;
  for (std::size_t i = 0; i < sim.size(); ++i) {
    Feed(&online, c, sim[i], i == 0);
    Feed(&batch, c, sim[i], i == 0);
    online.Update();
    for (int id : online.Tracks()) {
      const auto p = online.Person(id);
      if (p && p->t == sim[i].t) filtered.emplace_back(p->p_map, sim[i].people_truth.at(id));
    }
    robot_online.emplace_back(online.RobotPose().translation(), sim[i].truth.translation());
    for (const auto& f : online.TakeFinalized()) {
      for (const auto& p : f.people)
        lagged.emplace_back(p.p_map, sim[f.index].people_truth.at(p.id));
    }
  }
  batch.Update();
  for (const auto& s : batch.Window()) {
    robot_batch.emplace_back(s.T_map_base.translation(), sim[s.index].truth.translation());
    for (const auto& p : s.people)
      smoothed.emplace_back(p.p_map, sim[s.index].people_truth.at(p.id));
  }
  const double rmse_filtered = PositionRmse(filtered), rmse_lagged = PositionRmse(lagged),
               rmse_batch = PositionRmse(smoothed);
  EXPECT_GT(filtered.size(), 600u);
  EXPECT_LT(rmse_filtered, 0.2) << "filtered";
  EXPECT_LE(rmse_lagged, rmse_filtered) << "fixed-lag (finalized) vs filtered";
  EXPECT_LE(rmse_batch, rmse_filtered) << "batch vs filtered";
  // A 3 s lag is nearly the batch: equal within 5 %, not reliably below.
  EXPECT_LE(rmse_batch, 1.05 * rmse_lagged) << "batch vs fixed-lag";
  EXPECT_LT(PositionRmse(robot_online), 0.15);
  EXPECT_LE(PositionRmse(robot_batch), PositionRmse(robot_online));
  std::cout << "person RMSE filtered " << rmse_filtered << " m, fixed-lag " << rmse_lagged
            << " m, batch " << rmse_batch << " m; robot online " << PositionRmse(robot_online)
            << " m, batch " << PositionRmse(robot_batch) << " m\n"
            << online.summary().BriefReport() << "\n";
}

// The built-in solver (Levenberg-Marquardt on the window's normal
// equations, gating covariances from its final factorisation) against
// ceres::Solve and an exact covariance on the same nonlinear run: converged
// tightly both reach the same estimates and covariances; with the default
// stopping rule they stop within millimetres of each other (Ceres discards
// the last step that meets the function tolerance, the built-in solver takes
// it), far below the 5 cm observation noise, and the covariances from the
// solve's last factorisation (one small step before the end) are within
// 1e-3 (relative) of the exact ones.
TEST(SlammotSmoother, BuiltinSolverMatchesCeres) {
  SimConfig c;
  c.steps = 120;
  c.people = 5;
  c.turn_rate = 0.3;
  c.seed = 5;
  const std::vector<SimStep> sim = Simulate(c);
  for (const bool tight : {true, false}) {
    SCOPED_TRACE(tight ? "tight tolerance" : "default tolerance");
    Options builtin_options;
    if (tight) {
      builtin_options.function_tolerance = 1e-14;
      builtin_options.max_iterations = 50;
    }
    Options ceres_options = builtin_options;
    ceres_options.solver = Options::Solver::kCeres;
    SlammotSmoother builtin(builtin_options), reference(ceres_options);
    double max_pose_diff = 0.0, max_person_diff = 0.0, max_cov_rel = 0.0;
    for (std::size_t i = 0; i < sim.size(); ++i) {
      Feed(&builtin, c, sim[i], i == 0);
      Feed(&reference, c, sim[i], i == 0);
      builtin.Update();
      reference.Update();
      const Pose2 a = builtin.RobotPose(), b = reference.RobotPose();
      max_pose_diff = std::max(max_pose_diff, (a.translation() - b.translation()).norm());
      max_pose_diff = std::max(max_pose_diff, std::abs(a.theta() - b.theta()));
      ASSERT_EQ(builtin.Tracks(), reference.Tracks());
      for (const int id : builtin.Tracks()) {
        const auto p = builtin.Person(id), q = reference.Person(id);
        ASSERT_TRUE(p && q);
        max_person_diff = std::max(max_person_diff, (p->p_map - q->p_map).norm());
        const auto pp = builtin.PredictPerson(id, p->t + 0.1),
                   pq = reference.PredictPerson(id, q->t + 0.1);
        ASSERT_TRUE(pp && pq);
        max_cov_rel = std::max(
            max_cov_rel,
            (pp->second - pq->second).cwiseAbs().maxCoeff() / pq->second.cwiseAbs().maxCoeff());
      }
      const Eigen::Matrix3d ra = builtin.RobotCovariance(), rb = reference.RobotCovariance();
      max_cov_rel =
          std::max(max_cov_rel, (ra - rb).cwiseAbs().maxCoeff() / rb.cwiseAbs().maxCoeff());
    }
    EXPECT_EQ(builtin.summary().failed_solves, 0u);
    EXPECT_LT(max_pose_diff, tight ? 1e-6 : 5e-3);
    EXPECT_LT(max_person_diff, tight ? 1e-6 : 5e-3);
    EXPECT_LT(max_cov_rel, tight ? 1e-5 : 1e-3);
    std::cout << (tight ? "tight" : "default") << ": max robot difference " << max_pose_diff
              << ", person " << max_person_diff << " m, covariance (relative) " << max_cov_rel
              << "; iterations per Update built-in "
              << double(builtin.summary().iterations) / builtin.summary().solves << ", Ceres "
              << double(reference.summary().iterations) / reference.summary().solves << "\n";
  }
}

// People constrain the robot: with poor odometry and no pose observations,
// observing standing people keeps the robot close to the truth.
TEST(SlammotSmoother, PeopleConstrainTheRobot) {
  auto run = [](bool with_people) {
    std::mt19937 rng(5);
    std::normal_distribution<double> n01(0.0, 1.0);
    Options o;
    o.stationary_accel_sd = 0.01;  // standing still: good landmarks
    SlammotSmoother s(o);
    Pose2 truth(0, 0, 0);
    s.Initialize(0.0, truth, Eigen::Matrix3d::Identity() * 1e-6);
    const std::vector<Eigen::Vector2d> people = {{3, 1}, {2, -2}, {-1, 3}, {5, 0}};
    const Eigen::Matrix3d odo_cov =
        Eigen::Vector3d(0.05 * 0.05, 0.05 * 0.05, 0.03 * 0.03).asDiagonal();
    double err = 0.0;
    for (int i = 1; i <= 100; ++i) {
      const Pose2 motion(0.02, 0.0, 0.02);
      truth = truth * motion;
      s.AddRobotStep(0.1 * i,
                     Pose2(motion.x() + 0.05 * n01(rng),
                           motion.y() + 0.05 * n01(rng),
                           motion.theta() + 0.03 * n01(rng)),
                     odo_cov);
      for (std::size_t k = 0; k < people.size(); ++k) {
        const Eigen::Vector2d z =
            truth.inverse() * people[k] + Eigen::Vector2d(0.02 * n01(rng), 0.02 * n01(rng));
        if (with_people) {
          s.AddPersonObservation(static_cast<int>(k), z, 0.0004 * Eigen::Matrix2d::Identity());
          s.SetPersonMode(static_cast<int>(k), PersonMotionMode::kStationary);
        }
      }
      s.Update();
      err = (s.RobotPose().translation() - truth.translation()).norm();
    }
    return err;
  };
  const double with = run(true), without = run(false);
  EXPECT_LT(with, 0.5 * without) << "with people " << with << " m, without " << without << " m";
}

// A wrong association (an observation 3 m off) pulls the robot only
// linearly through the Huber loss: much less than without the loss.
TEST(SlammotSmoother, HuberLossLimitsAWrongAssociation) {
  auto run = [](double huber_m) {
    Options o;
    o.person_obs_huber_m = huber_m;
    SlammotSmoother s(o);
    s.Initialize(0.0, Pose2(), Eigen::Matrix3d::Identity() * 1e-4);
    const Eigen::Matrix3d odo_cov = Eigen::Vector3d(1e-2, 1e-2, 1e-3).asDiagonal();
    const std::vector<Eigen::Vector2d> people = {{3, 1}, {2, -2}, {4, 0}};
    for (int i = 1; i <= 30; ++i) {
      s.AddRobotStep(0.1 * i, Pose2(), odo_cov);
      for (std::size_t k = 0; k < people.size(); ++k) {
        Eigen::Vector2d z = people[k];
        if (i == 30 && k == 0) z += Eigen::Vector2d(3.0, 0.0);  // wrong association
        s.AddPersonObservation(static_cast<int>(k), z, 0.0025 * Eigen::Matrix2d::Identity());
        s.SetPersonMode(static_cast<int>(k), PersonMotionMode::kStationary);
      }
      s.Update();
    }
    return s.RobotPose().translation().norm();  // the robot never moved
  };
  const double robust = run(0.5);
  const double plain = run(std::numeric_limits<double>::infinity());
  EXPECT_LT(robust, 0.5 * plain) << "robust " << robust << " m, plain " << plain << " m";
}

// The problem stays bounded over 1000 steps while people come and go.
TEST(SlammotSmoother, WindowStaysBoundedOver1000Steps) {
  Options o;
  o.window_s = 1.0;
  SlammotSmoother s(o);
  std::mt19937 rng(11);
  std::normal_distribution<double> n01(0.0, 1.0);
  s.Initialize(0.0, Pose2(), Eigen::Matrix3d::Identity() * 1e-4);
  const Eigen::Matrix3d odo_cov = Eigen::Matrix3d::Identity() * 1e-4;
  std::size_t max_blocks_early = 0, max_blocks_late = 0, max_residuals_late = 0,
              max_residuals_early = 0;
  int next_id = 0;
  std::vector<int> alive;
  for (int i = 1; i <= 1000; ++i) {
    s.AddRobotStep(0.1 * i, Pose2(0.05, 0.0, 0.01), odo_cov);
    // Five people at a time, each living 30 steps, replaced by a new id.
    if (i % 6 == 1) {
      if (alive.size() == 5) {
        s.EndPerson(alive.front());
        alive.erase(alive.begin());
      }
      alive.push_back(next_id++);
    }
    for (int id : alive) {
      if ((i + id) % 5 == 0 && s.Person(id)) {
        s.ContinuePerson(id);
      } else {
        s.AddPersonObservation(id,
                               Eigen::Vector2d(2.0 + 0.01 * n01(rng), 0.5 * (id % 3)),
                               0.01 * Eigen::Matrix2d::Identity());
      }
    }
    s.Update();
    auto& early = i <= 200 ? max_blocks_early : max_blocks_late;
    early = std::max(early, s.summary().state_blocks);
    auto& early_r = i <= 200 ? max_residuals_early : max_residuals_late;
    early_r = std::max(early_r, s.summary().residual_blocks);
    s.TakeFinalized();
  }
  EXPECT_LE(max_blocks_late, max_blocks_early);
  EXPECT_LE(max_residuals_late, max_residuals_early);
  // 11 steps in 1 s at 10 Hz (+1 being added), each a pose and <= 5 people.
  EXPECT_LE(s.summary().max_state_blocks_in_window, 12u * 6u);
  EXPECT_GT(s.summary().tracks_removed, 150u);
  EXPECT_EQ(s.summary().marginalized_steps, 1001u - s.Window().size());
}

// Stationary mode: a standing person observed with noise is estimated
// better with the stationary process noise; SetPersonMode replaces the
// motion factor into the current step (residual count unchanged).
TEST(SlammotSmoother, StationaryModeSmoothsAStandingPerson) {
  auto run = [](PersonMotionMode mode) {
    std::mt19937 rng(13);
    std::normal_distribution<double> n01(0.0, 1.0);
    SlammotSmoother s;
    s.Initialize(0.0, Pose2(), Eigen::Matrix3d::Identity() * 1e-8);
    double sum = 0.0;
    int n = 0;
    for (int i = 1; i <= 80; ++i) {
      s.AddRobotStep(0.1 * i, Pose2(), Eigen::Matrix3d::Identity() * 1e-8);
      s.AddPersonObservation(1,
                             Eigen::Vector2d(3.0 + 0.1 * n01(rng), 1.0 + 0.1 * n01(rng)),
                             0.01 * Eigen::Matrix2d::Identity());
      const std::size_t residuals = s.summary().residual_blocks;
      s.SetPersonMode(1, mode);
      // The motion factor is replaced; stationary adds the zero-velocity
      // factor once per state (the first state has no motion factor).
      const bool adds = mode == PersonMotionMode::kStationary;
      EXPECT_EQ(s.summary().residual_blocks, residuals + (adds && i == 1 ? 1 : 0)) << i;
      s.Update();
      if (i > 20) {
        sum += (s.Person(1)->p_map - Eigen::Vector2d(3.0, 1.0)).squaredNorm();
        ++n;
      }
    }
    return std::sqrt(sum / n);
  };
  const double stationary = run(PersonMotionMode::kStationary);
  const double walking = run(PersonMotionMode::kWalking);
  EXPECT_LT(stationary, 0.7 * walking) << stationary << " vs " << walking;
}

// Steps further apart than the window (a CARMEN log's scans, seconds
// apart): the motion factor into the current state leaves with the
// previous step, into the marginal prior; a change of the track's mode
// then keeps it there instead of removing a factor that is gone.
TEST(SlammotSmoother, AModeChangeAfterTheMotionFactorWasMarginalisedKeepsThePrior) {
  SlammotSmoother::Options o;
  o.window_s = 0.5;
  SlammotSmoother s(o);
  s.Initialize(0.0, Pose2(), Eigen::Matrix3d::Identity() * 1e-8);
  PersonMotionMode mode = PersonMotionMode::kWalking;
  for (int i = 1; i <= 6; ++i) {
    s.AddRobotStep(1.0 * i, Pose2(), Eigen::Matrix3d::Identity() * 1e-8);
    s.AddPersonObservation(1, Eigen::Vector2d(3.0, 1.0), 0.01 * Eigen::Matrix2d::Identity());
    // Slammot's order: solve (the previous step leaves), then the mode.
    s.Update();
    mode = mode == PersonMotionMode::kWalking ? PersonMotionMode::kStationary
                                              : PersonMotionMode::kWalking;
    ASSERT_NO_THROW(s.SetPersonMode(1, mode)) << i;
    ASSERT_TRUE(s.Person(1)) << i;
    EXPECT_NEAR(s.Person(1)->p_map.x(), 3.0, 0.05) << i;
  }
  EXPECT_GT(s.summary().marginalized_steps, 3u);
}

TEST(SlammotSmoother, PredictPersonExtrapolatesMeanAndGrowsCovariance) {
  SlammotSmoother s;
  s.Initialize(0.0, Pose2(1.0, 0.0, M_PI / 2), Eigen::Matrix3d::Identity() * 1e-6);
  for (int i = 1; i <= 20; ++i) {
    s.AddRobotStep(0.1 * i, Pose2(), Eigen::Matrix3d::Identity() * 1e-6);
    // Person walking at 1 m/s along the map x axis from (1, 2): in the base
    // frame (heading +90 deg, at (1, 0)) it is (2, -(x - 1)).
    const double x = 1.0 + 0.1 * i;
    s.AddPersonObservation(4, Eigen::Vector2d(2.0, -(x - 1.0)), 1e-4 * Eigen::Matrix2d::Identity());
    s.Update();
  }
  const auto p = s.Person(4, true);
  ASSERT_TRUE(p && p->has_covariance);
  EXPECT_NEAR(p->p_map.x(), 3.0, 0.02);
  EXPECT_NEAR(p->p_map.y(), 2.0, 0.02);
  EXPECT_NEAR(p->v_map.x(), 1.0, 0.1);
  const auto now = s.PredictPerson(4, p->t);
  const auto later = s.PredictPerson(4, p->t + 1.0);
  ASSERT_TRUE(now && later);
  EXPECT_LT((now->first - p->p_map).norm(), 1e-12);
  EXPECT_LT((now->second - p->covariance_map).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((later->first - (p->p_map + p->v_map)).norm(), 1e-9);
  EXPECT_GT(later->second.trace(), 2.0 * now->second.trace());
  EXPECT_FALSE(s.PredictPerson(99, 5.0).has_value());
  EXPECT_THROW(s.PredictPerson(4, p->t - 1.0), InputError);
  // Robot covariance: tiny (tight prior and odometry), SPD.
  const Eigen::Matrix3d rc = s.RobotCovariance();
  EXPECT_GT(rc(0, 0), 0.0);
  EXPECT_LT(rc(0, 0), 1e-4);
}

// The window covariance leaves ended tracks out unless one is asked for:
// an ended track still in the window has its covariance on request, and
// asking for it changes nobody else's (the order of the computation does
// not matter beyond rounding).
TEST(SlammotSmoother, EndedTrackCovarianceOnRequestLeavesOthersUnchanged) {
  // With Ceres every covariance is computed at the final estimate; the
  // built-in solver's first ones come from its last factorisation, one
  // small step before the end (BuiltinSolverMatchesCeres).
  for (const auto solver : {Options::Solver::kCeres, Options::Solver::kBuiltin}) {
    SCOPED_TRACE(solver == Options::Solver::kCeres ? "Ceres" : "built-in");
    const double tolerance = solver == Options::Solver::kCeres ? 1e-9 : 1e-3;
    Options o;
    o.solver = solver;
    SlammotSmoother s(o);
    s.Initialize(0.0, Pose2(), Eigen::Matrix3d::Identity() * 1e-4);
    const Eigen::Matrix2d C = 0.0025 * Eigen::Matrix2d::Identity();
    for (int i = 1; i <= 10; ++i) {
      s.AddRobotStep(0.1 * i, Pose2(0.05, 0.0, 0.01), Eigen::Matrix3d::Identity() * 1e-4);
      for (int id = 0; id < 3; ++id) {
        if (id == 1 && i > 5) continue;  // track 1 seen until step 5, then ended
        s.AddPersonObservation(id, Eigen::Vector2d(2.0 + id, 0.1 * i - id), C);
      }
      if (i == 6) s.EndPerson(1);
      s.Update();
    }
    ASSERT_EQ(s.Tracks(), (std::vector<int>{0, 2}));
    const auto p0 = s.Person(0, true), p2 = s.Person(2, true);
    const Eigen::Matrix3d robot = s.RobotCovariance();
    ASSERT_TRUE(p0 && p0->has_covariance && p2 && p2->has_covariance);
    const auto p1 = s.Person(1, true);  // ended, its latest state at step 5
    ASSERT_TRUE(p1 && p1->has_covariance);
    EXPECT_NEAR(p1->t, 0.5, 1e-12);
    EXPECT_GT(p1->covariance_map.trace(), 0.0);
    const auto q0 = s.Person(0, true), q2 = s.Person(2, true);
    const double scale = p0->covariance_map.cwiseAbs().maxCoeff();
    EXPECT_LT((q0->covariance_map - p0->covariance_map).cwiseAbs().maxCoeff(), tolerance * scale);
    EXPECT_LT((q2->covariance_map - p2->covariance_map).cwiseAbs().maxCoeff(), tolerance * scale);
    EXPECT_LT((s.RobotCovariance() - robot).cwiseAbs().maxCoeff(),
              tolerance * robot.cwiseAbs().maxCoeff());
  }
}

TEST(SlammotSmoother, BodyObservationsTravelWithTheirStep) {
  Options o;
  o.window_s = 0.25;
  SlammotSmoother s(o);
  s.Initialize(0.0, Pose2(), Eigen::Matrix3d::Identity() * 1e-4);
  const perception::BodyProbabilities sit = {0.1, 0.8, 0.1};
  for (int i = 1; i <= 10; ++i) {
    s.AddRobotStep(0.1 * i, Pose2(), Eigen::Matrix3d::Identity() * 1e-4);
    s.AddPersonObservation(2, Eigen::Vector2d(1.0, 1.0), 0.01 * Eigen::Matrix2d::Identity());
    if (i == 3) s.AttachBodyObservation(2, sit);
    s.Update();
  }
  const auto done = s.TakeFinalized();
  ASSERT_GE(done.size(), 5u);
  int found = 0;
  for (const auto& step : done) {
    for (const auto& [id, p] : step.body) {
      EXPECT_EQ(step.index, 3);
      EXPECT_EQ(id, 2);
      EXPECT_EQ(p, sit);
      ++found;
    }
    // Consecutive indices, in order.
    EXPECT_EQ(step.index, done.front().index + (&step - &done.front()));
  }
  EXPECT_EQ(found, 1);
}

TEST(SlammotSmootherOptions, DefaultsAreValidAndEachBadFieldIsRejected) {
  std::string why;
  EXPECT_TRUE(Options().IsValid(&why)) << why;
  Options batch;
  batch.window_s = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(batch.IsValid(&why)) << why;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::pair<std::string, Options>> bad;
  auto add = [&](const std::string& field, auto mutate) {
    Options o;
    mutate(o);
    bad.emplace_back(field, o);
  };
  add("window_s", [&](Options& o) { o.window_s = 0.0; });
  add("window_s", [&](Options& o) { o.window_s = nan; });
  add("walking_accel_sd", [&](Options& o) { o.walking_accel_sd = -1.0; });
  add("stationary_accel_sd", [&](Options& o) { o.stationary_accel_sd = 0.0; });
  add("stationary_speed_sd", [&](Options& o) { o.stationary_speed_sd = -0.1; });
  add("person_obs_huber_m", [&](Options& o) { o.person_obs_huber_m = 0.0; });
  add("max_iterations", [&](Options& o) { o.max_iterations = 0; });
  add("function_tolerance", [&](Options& o) { o.function_tolerance = nan; });
  add("solver", [&](Options& o) { o.solver = static_cast<Options::Solver>(7); });
  add("num_threads", [&](Options& o) { o.num_threads = 0; });
  add("prior_p_sd_m", [&](Options& o) { o.prior_p_sd_m = 0.0; });
  add("prior_v_sd", [&](Options& o) { o.prior_v_sd = std::numeric_limits<double>::infinity(); });
  add("marginal_eigen_tolerance", [&](Options& o) { o.marginal_eigen_tolerance = 0.1; });
  for (const auto& [field, o] : bad) {
    EXPECT_FALSE(o.IsValid(&why)) << field;
    EXPECT_NE(why.find(field), std::string::npos) << why;
    EXPECT_THROW(SlammotSmoother{o}, std::invalid_argument) << field;
  }
}

TEST(SlammotSmootherOptions, MotionModeNamesRoundTrip) {
  for (PersonMotionMode m : {PersonMotionMode::kWalking, PersonMotionMode::kStationary}) {
    EXPECT_EQ(PersonMotionModeFromString(ToString(m)), m);
  }
  EXPECT_THROW(PersonMotionModeFromString("running"), InputError);
}

// A fingerprint of the observable state.
std::string Fingerprint(const SlammotSmoother& s) {
  std::ostringstream out;
  out.precision(17);
  out << s.summary().BriefReport() << " | " << s.summary().robot_pose_observations;
  for (const auto& step : s.Window()) {
    out << " [" << step.index << " " << step.t << " " << step.T_map_base.vector().transpose();
    for (const auto& p : step.people) out << " " << p.id << ":" << p.p_map.transpose();
    out << " body " << step.body.size() << "]";
  }
  for (int id : s.Tracks()) out << " track " << id;
  return out.str();
}

TEST(SlammotSmoother, BadInputThrowsInputErrorAndChangesNothing) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Matrix3d good3 = Eigen::Matrix3d::Identity() * 1e-3;
  const Eigen::Matrix2d good2 = Eigen::Matrix2d::Identity() * 1e-2;
  SlammotSmoother s;
  // Before Initialize.
  EXPECT_THROW(s.AddRobotStep(1.0, Pose2(), good3), InputError);
  EXPECT_THROW(s.AddPersonObservation(1, Eigen::Vector2d(1, 0), good2), InputError);
  EXPECT_THROW(s.Update(), InputError);
  EXPECT_THROW(s.Initialize(nan, Pose2(), good3), InputError);
  EXPECT_THROW(s.Initialize(0.0, Pose2(), -good3), InputError);
  EXPECT_EQ(s.summary().steps, 0u);
  s.Initialize(0.0, Pose2(), good3);
  s.AddRobotStep(0.1, Pose2(0.1, 0, 0), good3);
  s.AddPersonObservation(1, Eigen::Vector2d(2, 0), good2);
  s.AddPersonObservation(2, Eigen::Vector2d(2, 1), good2);
  s.Update();
  s.AddRobotStep(0.2, Pose2(0.1, 0, 0), good3);
  s.AddPersonObservation(1, Eigen::Vector2d(2, 0), good2);
  s.EndPerson(2);
  const std::string before = Fingerprint(s);

  Eigen::Matrix3d asymmetric = good3;
  asymmetric(0, 1) = 1e-4;
  Eigen::Matrix3d indefinite = good3;
  indefinite(2, 2) = -1e-3;
  Eigen::Matrix2d nan2 = good2;
  nan2(0, 0) = nan;
  const perception::BodyProbabilities not_summing = {0.5, 0.5, 0.5};
  const perception::BodyProbabilities negative = {-0.1, 0.6, 0.5};
  struct Case {
    std::string what;
    std::function<void()> call;
    std::string expected;  // part of the message
  };
  const std::vector<Case> cases = {
      {"initialize twice", [&] { s.Initialize(1.0, Pose2(), good3); }, "already"},
      {"t equal", [&] { s.AddRobotStep(0.2, Pose2(), good3); }, "greater than"},
      {"t backwards", [&] { s.AddRobotStep(0.1, Pose2(), good3); }, "0.1"},
      {"t nan", [&] { s.AddRobotStep(nan, Pose2(), good3); }, "not finite"},
      {"pose nan", [&] { s.AddRobotStep(0.3, Pose2(nan, 0, 0), good3); }, "T_prev_curr"},
      {"cov asymmetric", [&] { s.AddRobotStep(0.3, Pose2(), asymmetric); }, "symmetric"},
      {"cov indefinite", [&] { s.AddRobotStep(0.3, Pose2(), indefinite); }, "positive definite"},
      {"pose obs nan", [&] { s.AddRobotPoseObservation(Pose2(0, nan, 0), good3); }, "T_map_base"},
      {"pose obs cov", [&] { s.AddRobotPoseObservation(Pose2(), indefinite); }, "covariance"},
      {"person nan", [&] { s.AddPersonObservation(3, Eigen::Vector2d(nan, 1), good2); }, "p_base"},
      {"person cov nan",
       [&] { s.AddPersonObservation(3, Eigen::Vector2d(1, 1), nan2); },
       "covariance_base"},
      {"person cov zero",
       [&] { s.AddPersonObservation(3, Eigen::Vector2d(1, 1), Eigen::Matrix2d::Zero()); },
       "covariance_base"},
      {"ended track observed",
       [&] { s.AddPersonObservation(2, Eigen::Vector2d(1, 1), good2); },
       "ended"},
      {"continue unknown", [&] { s.ContinuePerson(7); }, "unknown track id 7"},
      {"continue ended", [&] { s.ContinuePerson(2); }, "ended"},
      {"continue twice at a step", [&] { s.ContinuePerson(1); }, "already has a state"},
      {"mode unknown", [&] { s.SetPersonMode(7, PersonMotionMode::kStationary); }, "unknown track"},
      {"end unknown", [&] { s.EndPerson(7); }, "unknown track"},
      {"end twice", [&] { s.EndPerson(2); }, "ended"},
      {"body unknown",
       [&] {
         s.AttachBodyObservation(7, {1.0, 0.0, 0.0});
       },
       "unknown track"},
      {"body no state",
       [&] {
         s.AttachBodyObservation(2, {1.0, 0.0, 0.0});
       },
       "no state"},
      {"body not summing", [&] { s.AttachBodyObservation(1, not_summing); }, "sum to"},
      {"body negative", [&] { s.AttachBodyObservation(1, negative); }, "body[0]"},
  };
  for (const Case& c : cases) {
    try {
      c.call();
      ADD_FAILURE() << c.what << ": no exception";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(c.expected), std::string::npos)
          << c.what << ": " << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << c.what << ": wrong exception type: " << e.what();
    }
    EXPECT_EQ(Fingerprint(s), before) << c.what;
  }
  // Still usable afterwards.
  s.Update();
  EXPECT_TRUE(s.Person(1).has_value());
}

}  // namespace
}  // namespace bcm::estimation
