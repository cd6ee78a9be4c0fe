// The pipeline (pipeline/pipeline.h) on short simulated exhibition logs:
// the same estimate as SLAMMOT fed directly, sensors arriving out of order
// within the reorder latency, late records counted, bad input refused with
// the state unchanged, and the policy planning on the pipeline's own map.
#include "bcm/pipeline/pipeline.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

#include "pipeline_testing.h"
#include "testing/simulated_log.h"

namespace bcm::pipeline {
namespace {

namespace est = bcm::estimation;

using testing::SimulatedLog;

// The log's sensor records only (the pipeline refuses ground truth).
SimulatedLog Simulate(double duration_s, bool people, int seed) {
  SimulatedLog log = testing::SimulateExhibition(duration_s, people, seed, "pipeline_test", 6.0);
  log.records.erase(std::remove_if(log.records.begin(),
                                   log.records.end(),
                                   [](const est::LogRecord& r) {
                                     return std::holds_alternative<est::GroundTruthRecord>(r);
                                   }),
                    log.records.end());
  return log;
}

const SimulatedLog& Visited() {
  static const SimulatedLog log = Simulate(30.0, true, 4);
  return log;
}

perception::BodyModel Model() { return testing::RandomBodyModel(); }

Pipeline::Options OptionsFor(const SimulatedLog& log) {
  Pipeline::Options o = testing::OptionsForWorld(log, 10.0);
  o.slammot.initial_pose = log.start;
  return o;
}

struct Outcome {
  std::vector<Snapshot> snapshots;
  Pipeline::Summary summary;
};

// Feeds `records` in the given order; the snapshots of the whole run.
Outcome Feed(const SimulatedLog& log,
             const std::vector<est::LogRecord>& records,
             const Pipeline::Options& options) {
  Pipeline p(log.header, options, Model());
  Outcome out;
  for (const est::LogRecord& r : records) {
    (void)p.Add(r);
    for (Snapshot& s : p.TakeSnapshots()) out.snapshots.push_back(std::move(s));
  }
  p.Flush();
  for (Snapshot& s : p.TakeSnapshots()) out.snapshots.push_back(std::move(s));
  out.summary = p.summary();
  return out;
}

void ExpectSameSnapshots(const std::vector<Snapshot>& a, const std::vector<Snapshot>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].t_s, b[i].t_s) << i;
    EXPECT_EQ(a[i].T_map_robot.translation(), b[i].T_map_robot.translation()) << i;
    ASSERT_EQ(a[i].tracks.size(), b[i].tracks.size()) << i;
    for (std::size_t k = 0; k < a[i].tracks.size(); ++k) {
      EXPECT_EQ(a[i].tracks[k].id, b[i].tracks[k].id);
      EXPECT_EQ(a[i].tracks[k].p_map, b[i].tracks[k].p_map);
      EXPECT_EQ(a[i].tracks[k].body_belief, b[i].tracks[k].body_belief);
    }
  }
}

TEST(Pipeline, TheRobotIsSlammotsAndADecisionStepComesEverySecond) {
  const SimulatedLog& log = Visited();
  const Pipeline::Options o = OptionsFor(log);
  const Outcome run = Feed(log, log.records, o);
  est::Slammot direct(log.header, o.slammot);
  for (const est::LogRecord& r : log.records) direct.Add(r);
  ASSERT_FALSE(run.snapshots.empty());
  Pipeline p(log.header, o, Model());
  for (const est::LogRecord& r : log.records) (void)p.Add(r);
  p.Flush();
  EXPECT_EQ(p.CurrentRobotPose().translation(), direct.CurrentRobotPose().translation());
  // A step at each second after the first scan.
  double first = -1.0, last = 0.0;
  for (const est::LogRecord& r : log.records) {
    if (!std::holds_alternative<est::ScanRecord>(r)) continue;
    if (first < 0) first = est::RecordTime(r);
    last = est::RecordTime(r);
  }
  EXPECT_EQ(run.snapshots.size(), static_cast<std::size_t>(std::floor(last - first + 1e-9)));
  EXPECT_EQ(run.summary.decision_steps, run.snapshots.size());
  for (std::size_t i = 0; i < run.snapshots.size(); ++i) {
    EXPECT_EQ(run.snapshots[i].step, i + 1);
    EXPECT_EQ(run.snapshots[i].learning, run.snapshots[i].t_s <= o.learn_until_s);
  }
  EXPECT_EQ(run.summary.late, 0u);
  EXPECT_GT(run.summary.obstacle_updates, 0u);
  EXPECT_NE(run.summary.map_frame.find("given initial pose"), std::string::npos);
  // People were seen and judged once learning ended.
  std::size_t tracks = 0, judged = 0;
  for (const Snapshot& s : run.snapshots) {
    tracks += s.tracks.size();
    for (const TrackOutput& t : s.tracks) judged += t.judgement.has_value();
  }
  EXPECT_GT(tracks, 0u);
  EXPECT_GT(judged, 0u);
}

TEST(Pipeline, SensorsOutOfOrderWithinTheLatencyGiveTheSameEstimate) {
  const SimulatedLog& log = Visited();
  const Pipeline::Options o = OptionsFor(log);
  // Odometry and camera frames arrive 50 ms late, after the scans of their
  // time (a slow driver), within the default 100 ms latency.
  std::vector<std::pair<double, est::LogRecord>> arrivals;
  for (const est::LogRecord& r : log.records) {
    const double delay = std::holds_alternative<est::ScanRecord>(r) ? 0.0 : 0.05;
    arrivals.emplace_back(est::RecordTime(r) + delay, r);
  }
  std::stable_sort(arrivals.begin(), arrivals.end(), [](const auto& a, const auto& b) {
    return a.first < b.first;
  });
  std::vector<est::LogRecord> shuffled;
  for (const auto& [t, r] : arrivals) shuffled.push_back(r);
  ASSERT_NE(shuffled, log.records);
  const Outcome in_order = Feed(log, log.records, o);
  const Outcome reordered = Feed(log, shuffled, o);
  EXPECT_EQ(reordered.summary.late, 0u);
  ExpectSameSnapshots(in_order.snapshots, reordered.snapshots);
}

TEST(Pipeline, ARecordLaterThanTheLatencyIsCountedAndNotUsed) {
  const SimulatedLog& log = Visited();
  Pipeline::Options o = OptionsFor(log);
  o.reorder_latency_s = 0.02;
  Pipeline p(log.header, o, Model());
  // The camera frames of 5.0-5.5 s arrive just before the next one, at
  // least 0.2 s late while the laser and odometry went on.
  std::vector<est::CameraRecord> held;
  std::size_t late = 0;
  for (const est::LogRecord& r : log.records) {
    const auto* c = std::get_if<est::CameraRecord>(&r);
    if (c && c->t >= 5.0 && c->t < 5.5) {
      held.push_back(*c);
      continue;
    }
    if (c && !held.empty()) {
      for (const est::CameraRecord& h : held)
        EXPECT_EQ(p.AddCamera(h), Pipeline::AddResult::kLate) << h.t;
      late = held.size();
      held.clear();
      EXPECT_EQ(p.summary().late, late);
    }
    EXPECT_EQ(p.Add(r), Pipeline::AddResult::kAccepted);
  }
  ASSERT_GE(late, 2u);
  EXPECT_EQ(p.summary().late, late);
  EXPECT_NE(p.summary().BriefReport().find(std::to_string(late) + " late"), std::string::npos);
}

// A copy of the log's first scan.
est::LaserScan FirstScan(const SimulatedLog& log) {
  for (const est::LogRecord& r : log.records) {
    if (const auto* s = std::get_if<est::ScanRecord>(&r)) return s->scan;
  }
  throw std::logic_error("no scan");
}

void ExpectRefused(Pipeline* p, const est::LogRecord& r, const std::string& needle) {
  const Pipeline::Summary before = p->summary();
  try {
    (void)p->Add(r);
    ADD_FAILURE() << "accepted a record that should fail with '" << needle << "'";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
  EXPECT_EQ(p->summary().odometry, before.odometry);
  EXPECT_EQ(p->summary().scans, before.scans);
  EXPECT_EQ(p->summary().camera_frames, before.camera_frames);
}

TEST(Pipeline, BadInputIsRefusedNamingItAndChangesNothing) {
  const SimulatedLog& log = Visited();
  Pipeline p(log.header, OptionsFor(log), Model());
  // A camera frame before any odometry.
  ExpectRefused(&p, est::CameraRecord{0.0, {}}, "before any odometry");
  for (std::size_t i = 0; i < 200; ++i) (void)p.Add(log.records[i]);
  const double t = p.summary().scans > 0 ? est::RecordTime(log.records[199]) + 0.05 : 0.0;
  est::LaserScan scan = FirstScan(log);
  scan.t = t;
  est::LaserScan short_scan = scan;
  short_scan.ranges_m.pop_back();
  ExpectRefused(&p, est::ScanRecord{short_scan}, "beams, the laser set-up has");
  est::LaserScan nan_scan = scan;
  nan_scan.ranges_m[3] = std::numeric_limits<double>::quiet_NaN();
  ExpectRefused(&p, est::ScanRecord{nan_scan}, "ranges_m[3]");
  est::LaserScan turned = scan;
  turned.angle_min_rad += 0.01;
  ExpectRefused(&p, est::ScanRecord{turned}, "angle_min_rad");
  est::LaserScan old = scan;
  old.t = 0.0;
  ExpectRefused(&p, est::ScanRecord{old}, "goes back");
  est::OdometryRecord odo;
  odo.t = t;
  odo.T_odom_base = est::Pose2(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0);
  ExpectRefused(&p, odo, "not finite");
  // A finite pose beyond the coordinate limit (1e19 m overflowed the voxel
  // index of SLAMMOT's map: a crash).
  odo.T_odom_base = est::Pose2(1e19, 0.0, 0.0);
  ExpectRefused(&p, odo, "beyond the coordinate limit");
  ExpectRefused(&p, est::GroundTruthRecord{}, "sensor data only");
  // +inf / -inf are no return (ROS), counted.
  est::LaserScan inf = scan;
  inf.ranges_m[0] = std::numeric_limits<double>::infinity();
  inf.ranges_m[1] = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(p.AddScan(inf), Pipeline::AddResult::kAccepted);
  EXPECT_EQ(p.summary().no_return_infinite, 2u);

  // A set-up without a camera refuses camera frames; lenient counts them.
  est::LogHeader no_camera = log.header;
  no_camera.camera.reset();
  Pipeline::Options lenient = OptionsFor(log);
  lenient.lenient = true;
  Pipeline q(no_camera, lenient, Model());
  (void)q.Add(log.records[0]);
  EXPECT_EQ(q.AddCamera(est::CameraRecord{1.0, {}}), Pipeline::AddResult::kSkipped);
  EXPECT_EQ(q.summary().skipped, 1u);
  EXPECT_NE(q.summary().first_skip.find("no camera"), std::string::npos) << q.summary().first_skip;
}

TEST(Pipeline, OptionsAndSetUpAreValidated) {
  const SimulatedLog& log = Visited();
  auto refused = [&](auto change) {
    Pipeline::Options o = OptionsFor(log);
    change(&o);
    EXPECT_THROW(Pipeline(log.header, o, Model()), std::invalid_argument);
  };
  refused([](Pipeline::Options* o) {
    o->slammot.static_map = est::Slammot::Options::StaticMap::kVoxelMap;
  });
  refused([](Pipeline::Options* o) { o->tour_path_m.resize(1); });
  refused([](Pipeline::Options* o) { o->reorder_latency_s = -0.1; });
  refused([](Pipeline::Options* o) { o->decision_period_s = 0.0; });
  refused([](Pipeline::Options* o) { o->slammot.covariances = false; });
  est::LogHeader no_laser = log.header;
  no_laser.laser.reset();
  EXPECT_THROW(Pipeline(no_laser, OptionsFor(log), Model()), InputError);
  perception::BodyModel transitions = Model();
  transitions.class_names = {"sitDown", "standUp", "pickUp"};
  EXPECT_THROW(Pipeline(log.header, OptionsFor(log), transitions), InputError);
}

TEST(Pipeline, ThePolicyPlansOnThePipelinesOwnMap) {
  static const SimulatedLog empty = Simulate(20.0, false, 2);
  Pipeline::Options o = OptionsFor(empty);
  o.obstacle_update_period_s = 1.0;
  Pipeline p(empty.header, o, Model());
  for (const est::LogRecord& r : empty.records) (void)p.Add(r);
  p.Flush();
  const policy::ObstacleMap& obstacles = p.obstacles();
  ASSERT_GT(p.summary().obstacle_updates, 0u);
  // The occupied cells are the room's structure: each lies within 10 cm of
  // a true wall or object, and most cells just inside the walls are found.
  int occupied = 0, near_truth = 0;
  for (int iy = 0; iy < obstacles.height(); ++iy) {
    for (int ix = 0; ix < obstacles.width(); ++ix) {
      if (!obstacles.Occupied(ix, iy)) continue;
      ++occupied;
      near_truth += !empty.world.IsFree(obstacles.CellCenter(ix, iy), 0.1);
    }
  }
  ASSERT_GT(occupied, 200);
  EXPECT_GT(near_truth, 0.95 * occupied) << near_truth << " of " << occupied;
  // The policy's geometry is that raster (not the world): a pose on a wall
  // cell of the estimate is not free, the room's middle is.
  EXPECT_EQ(p.policy().geometry().map().occupied_cells(), obstacles.occupied_cells());

  // Unknown cells: free by default; obstacles with unknown_is_obstacle.
  // The extent's corner beyond the walls was never seen by the laser.
  Pipeline::Options cautious = o;
  cautious.unknown_is_obstacle = true;
  Pipeline q(empty.header, cautious, Model());
  for (const est::LogRecord& r : empty.records) (void)q.Add(r);
  q.Flush();
  int cx = 0, cy = 0;
  ASSERT_TRUE(obstacles.CellOf(empty.world.extent_min + Eigen::Vector2d(0.05, 0.05), &cx, &cy));
  EXPECT_FALSE(obstacles.Occupied(cx, cy));
  EXPECT_TRUE(q.obstacles().Occupied(cx, cy));
  EXPECT_GT(q.obstacles().occupied_cells(), obstacles.occupied_cells());
}

TEST(Pipeline, AfterFinishEachTracksBodyBeliefsAreSmoothedOverTheWholeTrack) {
  const SimulatedLog& log = Visited();
  Pipeline::Options o = OptionsFor(log);
  o.reorder_latency_s = 0.0;  // each record processed as it comes: the state is the step's
  o.smooth_body_beliefs = true;
  Pipeline p(log.header, o, Model());
  // (track, window time) -> the belief a snapshot gave
  std::map<std::pair<int, double>, perception::BodyProbabilities> online;
  for (const est::LogRecord& r : log.records) {
    (void)p.Add(r);
    for (const Snapshot& s : p.TakeSnapshots()) {
      for (const TrackOutput& t : s.tracks)
        if (t.body_observed_s) online[{t.id, *t.body_observed_s}] = t.body_belief;
    }
  }
  EXPECT_THROW((void)p.SmoothedBodyBeliefs(), InputError);  // before Finish
  p.Finish();
  const std::map<int, std::vector<BodyBeliefStep>> smoothed = p.SmoothedBodyBeliefs();
  ASSERT_GT(p.behaviors().windows_classified(), 0);
  ASSERT_FALSE(online.empty());
  long windows = 0;
  for (const auto& [id, steps] : smoothed) {
    windows += static_cast<long>(steps.size());
    EXPECT_EQ(steps.size(), p.behaviors().history().at(id).size()) << id;
  }
  EXPECT_EQ(windows, p.behaviors().windows_classified());
  EXPECT_EQ(static_cast<int>(smoothed.size()), p.behaviors().tracks_classified());
  // The filtered beliefs are the snapshots'.
  std::size_t matched = 0;
  for (const auto& [key, belief] : online) {
    const auto it = smoothed.find(key.first);
    ASSERT_NE(it, smoothed.end()) << "track " << key.first;
    for (const BodyBeliefStep& s : it->second) {
      if (s.t_s != key.second) continue;
      EXPECT_EQ(s.filtered, belief) << key.first << " " << key.second;
      ++matched;
    }
  }
  EXPECT_EQ(matched, online.size());
  // Without the option nothing was kept.
  Pipeline plain(log.header, OptionsFor(log), Model());
  plain.Finish();
  EXPECT_THROW((void)plain.SmoothedBodyBeliefs(), InputError);
}

TEST(Pipeline, EachTracksHandIntervalIsIdentifiedAgainstTheLearntLibrary) {
  // A camera frame without shoulders or wrists leaves an interval without
  // features: a longer log than Visited() for people seen whole for 1 s.
  static const SimulatedLog log = Simulate(90.0, true, 4);
  Pipeline::Options o = OptionsFor(log);
  o.reorder_latency_s = 0.0;  // each record processed as it comes: the state is the step's
  // A first run: the first hand interval a decision step saw becomes the
  // library's one recording of "wave".
  std::optional<std::pair<double, int>> first;  // (step time, track id)
  std::optional<perception::LmaInterval> recorded;
  perception::HandBehaviorLibrary library;
  library.SetDensities(cognition::CognitiveMap::Options::DefaultDensities());
  {
    Pipeline p(log.header, o, Model());
    for (const est::LogRecord& r : log.records) {
      (void)p.Add(r);
      for (const Snapshot& s : p.TakeSnapshots()) {
        for (const TrackOutput& t : s.tracks) {
          EXPECT_FALSE(t.hand.has_value());  // no library
          if (!first && t.hand_observed) {
            first = {s.t_s, t.id};
            recorded = p.behaviors().HandInterval(t.id, s.t_s, o.body_fresh_s);
            library.AddRecording("wave", *recorded);
          }
        }
      }
    }
  }
  ASSERT_TRUE(first.has_value()) << "no track's hand interval was observed";
  // The second run identifies that track's interval at that step as the
  // recording itself: the similarity of an interval to itself (0.98 with
  // the library's default similarity curve), the same behavior.
  const double itself = library.Identify(*recorded).score;
  ASSERT_GT(itself, library.options().same_threshold);
  Pipeline p(log.header, o, Model());
  p.SetHandLibrary(library);
  bool found = false;
  std::size_t identified = 0;
  for (const est::LogRecord& r : log.records) {
    (void)p.Add(r);
    for (const Snapshot& s : p.TakeSnapshots()) {
      for (const TrackOutput& t : s.tracks) {
        if (!t.hand) continue;
        EXPECT_TRUE(t.hand_observed);
        EXPECT_EQ(t.hand->behavior, "wave");
        EXPECT_EQ(t.hand->same, t.hand->similarity >= library.options().same_threshold);
        ++identified;
        if (s.t_s == first->first && t.id == first->second) {
          found = true;
          EXPECT_NEAR(t.hand->similarity, itself, 1e-12);
          EXPECT_TRUE(t.hand->same);
        }
      }
    }
  }
  EXPECT_TRUE(found);
  EXPECT_GT(identified, 1u);
  EXPECT_THROW(p.SetHandLibrary(perception::HandBehaviorLibrary()), InputError);
  perception::HandBehaviorLibrary no_densities;
  no_densities.AddRecording("wave", *recorded);
  EXPECT_THROW(p.SetHandLibrary(no_densities), InputError);
}

}  // namespace
}  // namespace bcm::pipeline
