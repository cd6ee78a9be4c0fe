// SLAMMOT end to end on simulated logs: the exhibition (people standing,
// sitting, walking round a robot on its tour) through the pipeline of
// slammot.h, against the simulator's truth.
#include "bcm/estimation/slammot/slammot.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/evaluation/mot/mot_evaluation.h"
#include "bcm/evaluation/slam/trajectory_io.h"
#include "bcm/simulation/scenario.h"
#include "bcm/simulation/simulator.h"

namespace bcm::estimation {
namespace {

struct SimulatedLog {
  LogHeader header;
  std::vector<LogRecord> records;
  std::vector<simulation::ObservedPerson> observed;
  std::map<double, Pose2> truth;
};

SimulatedLog Simulate(double duration_s) {
  simulation::Scenario scenario = simulation::BuiltinExhibitionScenario();
  scenario.duration_s = duration_s;
  simulation::Simulator sim({}, scenario, 3);
  SimulatedLog log;
  log.header = sim.Header("slammot_test");
  sim.Run([&](const LogRecord& r) {
    log.records.push_back(r);
    if (const auto* g = std::get_if<GroundTruthRecord>(&r)) log.truth[g->t] = g->T_map_base;
  });
  log.observed = sim.observations();
  return log;
}

const SimulatedLog& Exhibition() {
  static const SimulatedLog log = Simulate(60.0);
  return log;
}

struct SmoothRun {
  std::vector<TrackState> tracks;
  double ate_m = 0.0;
  evaluation::MotMetrics mot;
  std::size_t steps = 0;
};

SmoothRun Smooth(const SimulatedLog& log, Slammot::Options options) {
  options.initial_pose = log.truth.begin()->second;
  Slammot slammot(log.header, options);
  for (const LogRecord& r : log.records) slammot.Add(r);
  slammot.Finish();
  SmoothRun run;
  run.tracks = slammot.tracks();
  std::vector<Pose2> ref, est;
  for (std::size_t i = 0; i < slammot.robot_times().size(); ++i) {
    ref.push_back(log.truth.at(slammot.robot_times()[i]));
    est.push_back(slammot.robot_poses()[i]);
  }
  run.ate_m = evaluation::AbsoluteTrajectoryError(ref, est).rmse_m;
  run.steps = slammot.summary().step_ms.size();
  if (options.track_people) {
    std::vector<evaluation::TrackPoint> gt, hyp;
    for (const auto& o : log.observed) gt.push_back({o.t, o.id, o.p_map});
    for (const auto& s : run.tracks) hyp.push_back({s.t, s.id, s.p_map});
    evaluation::MotEvaluationOptions mo;
    mo.unmatched_track_times = evaluation::UnmatchedTrackTimes::kFalsePositives;
    run.mot = evaluation::EvaluateMot(gt, hyp, mo);
  }
  return run;
}

TEST(SlammotTest, TracksTheExhibitionVisitorsAndTheRobot) {
  const SmoothRun online = Smooth(Exhibition(), {});
  EXPECT_EQ(online.steps, 601u);
  EXPECT_LT(online.ate_m, 0.06);
  // Measured 0.575 / 0.744 before the free-space evidence and the range edge
  // (0.699 / 0.721 now, docs/slammot.md): floors below.
  EXPECT_GT(online.mot.mota, 0.5) << online.mot.BriefReport();
  EXPECT_GT(online.mot.idf1, 0.65) << online.mot.BriefReport();
  EXPECT_LT(online.mot.motp_m, 0.2) << online.mot.BriefReport();
  for (const TrackState& s : online.tracks) {
    ASSERT_TRUE(s.p_map.allFinite());
    EXPECT_GE(s.covariance_map(0, 0), 0.0);
  }
}

TEST(SlammotTest, BatchIsAsAccurateOnTheOnlineRowsAndStartsTracksEarlier) {
  Slammot::Options batch_options;
  batch_options.mode = Slammot::Options::Mode::kBatch;
  const SmoothRun online = Smooth(Exhibition(), {});
  const SmoothRun batch = Smooth(Exhibition(), batch_options);
  // On the rows both report, the smoothed positions match at least as many
  // people and are about as close to the truth (the batch's extra rows,
  // before a confirmation, are a track's first, least certain states). Not
  // closer on this scenario: over exhibition seeds 1-8 (60 s,
  // docs/slammot.md) the batch's MOTA on the common rows was 0 to 0.005
  // above the online MOTA, its MOTP on them -14 to +20 mm from the online
  // one (mean +6 mm): the MOTP bound is that spread. The batch's own extra
  // rows cost MOTA here (-0.017 to -0.071 over those seeds: they include the
  // first rows of ghost and duplicate tracks confirmed later); on the crowd
  // sequences the batch is better on MOTA, IDF1, HOTA and MOTP.
  std::set<std::pair<double, int>> online_rows;
  for (const TrackState& r : online.tracks) online_rows.insert({r.t, r.id});
  std::vector<evaluation::TrackPoint> gt, common;
  for (const auto& o : Exhibition().observed) gt.push_back({o.t, o.id, o.p_map});
  for (const TrackState& r : batch.tracks) {
    if (online_rows.count({r.t, r.id}) != 0) common.push_back({r.t, r.id, r.p_map});
  }
  evaluation::MotEvaluationOptions mo;
  mo.unmatched_track_times = evaluation::UnmatchedTrackTimes::kFalsePositives;
  const evaluation::MotMetrics batch_common = evaluation::EvaluateMot(gt, common, mo);
  EXPECT_GE(batch_common.mota, online.mot.mota - 0.01)
      << "batch, common rows: " << batch_common.BriefReport()
      << "\nonline: " << online.mot.BriefReport();
  EXPECT_LE(batch_common.motp_m, online.mot.motp_m + 0.025)
      << "batch, common rows: " << batch_common.BriefReport()
      << "\nonline: " << online.mot.BriefReport();
  EXPECT_GE(batch.mot.mota, online.mot.mota - 0.1);
  EXPECT_LT(batch.ate_m, 0.06);
  // Offline, a person's steps before the confirmation are reported too: some
  // track starts earlier in the batch output than online.
  std::map<int, double> first_online, first_batch;
  for (const TrackState& r : online.tracks) first_online.emplace(r.id, r.t);
  for (const TrackState& r : batch.tracks) first_batch.emplace(r.id, r.t);
  int earlier = 0;
  for (const auto& [id, t] : first_online) {
    const auto b = first_batch.find(id);
    if (b != first_batch.end() && b->second < t - 1e-9) ++earlier;
  }
  EXPECT_GT(earlier, 0);
  EXPECT_GT(batch.tracks.size(), online.tracks.size());
}

TEST(SlammotTest, FactorGraphBeatsTheKalmanBaselineOnTheSameFrontEnd) {
  Slammot::Options options;
  options.tracker = Slammot::Options::Tracker::kKalman;
  const SmoothRun kalman = Smooth(Exhibition(), options);
  const SmoothRun graph = Smooth(Exhibition(), {});
  EXPECT_GT(kalman.tracks.size(), 0u);
  EXPECT_GT(graph.mot.idf1, kalman.mot.idf1)
      << "graph: " << graph.mot.BriefReport() << "\nkalman: " << kalman.mot.BriefReport();
  EXPECT_GT(graph.mot.mota, kalman.mot.mota);
}

TEST(SlammotTest, PeopleStayOutOfTheStaticMap) {
  const SimulatedLog& log = Exhibition();
  Slammot::Options options;
  options.initial_pose = log.truth.begin()->second;
  Slammot slammot(log.header, options);
  // Where people stood still (speed below 0.1 m/s for the whole of the last
  // 3 s of ground truth before t), and were observed by the laser then.
  std::map<int, std::vector<std::pair<double, Eigen::Vector2d>>> standing;
  for (const LogRecord& r : log.records) {
    slammot.Add(r);
    if (const auto* g = std::get_if<GroundTruthRecord>(&r)) {
      for (const PersonTruth& p : g->people) {
        if (p.v_map.norm() < 0.05) standing[p.id].push_back({g->t, p.p_map});
      }
    }
  }
  slammot.Finish();
  std::size_t checked = 0;
  for (const auto& o : log.observed) {
    const auto it = standing.find(o.id);
    if (it == standing.end()) continue;
    for (const auto& [t, p] : it->second) {
      if (std::abs(t - o.t) < 1e-6 && t > 10.0) {
        ++checked;
        EXPECT_FALSE(std::isfinite(slammot.mapper().DistanceToStatic(p, 0.1)))
            << "person " << o.id << " standing at " << p.transpose() << " (t = " << t
            << ") is in the static map";
      }
    }
  }
  EXPECT_GT(checked, 20u);
}

TEST(SlammotTest, ArrivalsInSeenFreeSpaceStayTrackedAndObserverSeesEachStep) {
  // The exhibition's visitors stand and sit for tens of seconds; those who
  // stopped where the laser had seen through before are kept out of the map
  // and stay tracked: fewer misses than without the free-space evidence.
  Slammot::Options off;
  off.seen_free_min_scans = 0;
  const SmoothRun without = Smooth(Exhibition(), off);
  const SimulatedLog& log = Exhibition();
  Slammot::Options options;
  options.initial_pose = log.truth.begin()->second;
  Slammot slammot(log.header, options);
  std::size_t reports = 0;
  bool indices_valid = true;
  double last_t = -1.0;
  slammot.SetStepObserver([&](const Slammot::StepReport& r) {
    ++reports;
    indices_valid = indices_valid && r.t > last_t;
    last_t = r.t;
    const int n = static_cast<int>(r.detections.size());
    for (const auto& [id, j] : r.association.matches) {
      indices_valid = indices_valid && j >= 0 && j < n;
      // A matched track was live before the step: it had a prediction.
      indices_valid =
          indices_valid && std::any_of(r.predictions.begin(),
                                       r.predictions.end(),
                                       [id = id](const TrackPrediction& p) { return p.id == id; });
    }
    for (const auto& [id, j] : r.association.births)
      indices_valid = indices_valid && j >= 0 && j < n;
  });
  for (const LogRecord& r : log.records) slammot.Add(r);
  slammot.Finish();
  EXPECT_EQ(reports, slammot.summary().step_ms.size());
  EXPECT_TRUE(indices_valid);
  std::vector<evaluation::TrackPoint> gt, hyp;
  for (const auto& o : log.observed) gt.push_back({o.t, o.id, o.p_map});
  for (const auto& s : slammot.tracks()) hyp.push_back({s.t, s.id, s.p_map});
  evaluation::MotEvaluationOptions mo;
  mo.unmatched_track_times = evaluation::UnmatchedTrackTimes::kFalsePositives;
  const evaluation::MotMetrics with = evaluation::EvaluateMot(gt, hyp, mo);
  EXPECT_LT(with.misses, without.mot.misses)
      << "with: " << with.BriefReport() << "\nwithout: " << without.mot.BriefReport();
  EXPECT_GT(with.mota, without.mot.mota);
}

TEST(SlammotTest, DetectionsEnterTheMapFrameWithABoundedRobotCovariance) {
  // The association compares detections and tracks in the map frame, so a
  // detection's map covariance carries the robot pose's. Most map matches
  // of this log have a direction the matcher's Hessian does not constrain
  // (capped at 1e6 m^2): taken as the robot's covariance it made almost
  // every detection's standard deviation hundreds of metres, and every
  // track within max_gate_distance_m a match at d^2 ~ 0. The filtered robot
  // covariance (odometry steps and map matches) keeps them near the
  // detector's own.
  const SimulatedLog& log = Exhibition();
  Slammot::Options options;
  options.initial_pose = log.truth.begin()->second;
  Slammot slammot(log.header, options);
  double max_sd = 0.0;
  std::size_t detections = 0;
  slammot.SetStepObserver([&](const Slammot::StepReport& r) {
    for (const MapDetection& d : r.detections) {
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(d.covariance_map);
      max_sd = std::max(max_sd, std::sqrt(eig.eigenvalues().maxCoeff()));
      ++detections;
    }
  });
  for (const LogRecord& r : log.records) slammot.Add(r);
  slammot.Finish();
  EXPECT_GT(detections, 500u);
  EXPECT_LT(max_sd, 0.5) << detections << " detections";
}

TEST(SlammotTest, StepsWithFewReturnsOnThePersonAreNotReported) {
  // A person with one or two returns (mostly hidden) stays tracked but is
  // not reported at that step: fewer rows and fewer false positives than
  // reporting every observed step.
  Slammot::Options every;
  every.min_report_returns = 1;
  const SmoothRun all_steps = Smooth(Exhibition(), every);
  const SmoothRun default_run = Smooth(Exhibition(), {});
  EXPECT_LT(default_run.tracks.size(), all_steps.tracks.size());
  EXPECT_LE(default_run.mot.false_positives, all_steps.mot.false_positives)
      << "3 returns: " << default_run.mot.BriefReport()
      << "\n1 return: " << all_steps.mot.BriefReport();
}

TEST(SlammotTest, BadInputIsRefused) {
  LogHeader no_laser;
  EXPECT_THROW(Slammot(no_laser, {}), InputError);
  Slammot::Options bad;
  bad.stationary_speed_mps = -1.0;
  EXPECT_THROW(Slammot(Exhibition().header, bad), std::invalid_argument);
  Slammot::Options bad_returns;
  bad_returns.min_report_returns = 0;
  EXPECT_THROW(Slammot(Exhibition().header, bad_returns), std::invalid_argument);
  Slammot::Options bad_free;
  bad_free.seen_free_min_scans = -1;
  EXPECT_THROW(Slammot(Exhibition().header, bad_free), std::invalid_argument);
  Slammot::Options bad_coast;
  bad_coast.report_coasting_max_s = bad_coast.tracking.confirmed_max_coast_s + 1.0;
  try {
    Slammot s(Exhibition().header, bad_coast);
    ADD_FAILURE() << "report_coasting_max_s beyond confirmed_max_coast_s was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("report_coasting_max_s"), std::string::npos) << e.what();
  }

  Slammot slammot(Exhibition().header, {});
  OdometryRecord odo;
  slammot.Add(odo);
  ScanRecord scan;
  scan.scan.t = 1.0;
  scan.scan.angle_increment_rad = 0.01;
  scan.scan.range_min_m = 0.1;
  scan.scan.range_max_m = 8.0;
  scan.scan.ranges_m.assign(10, 8.0);
  slammot.Add(scan);
  EXPECT_THROW(slammot.Add(scan), InputError);  // not after the previous scan
  scan.scan.t = 2.0;
  scan.scan.ranges_m[3] = std::nan("");
  EXPECT_THROW(slammot.Add(scan), InputError);
  odo.T_odom_base = Pose2(std::nan(""), 0, 0);
  EXPECT_THROW(slammot.Add(odo), InputError);
  slammot.Finish();
  EXPECT_THROW(slammot.Add(scan), InputError);  // after Finish
  EXPECT_EQ(slammot.summary().scans, 1u);
}

}  // namespace
}  // namespace bcm::estimation
