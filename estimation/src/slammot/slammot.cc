#include "bcm/estimation/slammot/slammot.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <variant>

#include <Eigen/Cholesky>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"
#include "bcm/estimation/people/assignment.h"

namespace bcm::estimation {

namespace {

// No beam may have ended this close to a new track's first position since
// the laser last saw through there (m): about a person's radius.
constexpr double kArrivalClearRadius = 0.3;
// ... and at most this many scans ended near it per scan that saw through.
constexpr double kArrivalMaxHitRatio = 0.2;

bool FiniteNonNegative(double v) { return std::isfinite(v) && v >= 0.0; }
bool FinitePositive(double v) { return std::isfinite(v) && v > 0.0; }

// Where the laser has seen through and where it has hit: per 0.1 m cell of
// the map plane, the number of scans with a beam passing through it
// (stopping short of its return by a person's depth) and the last scan that
// passed through it and that ended in it, in tiles of 64 x 64 cells
// allocated where beams go (memory bounded by the area seen, not by time).
class FreeSpace {
 public:
  static constexpr double kCell = 0.1;
  void Insert(const LaserScan& scan, const Pose2& T_map_laser, double stop_short_m, double edge_m) {
    ++scan_index_;
    const Eigen::Vector2d o = T_map_laser.translation();
    const int beams = static_cast<int>(scan.ranges_m.size());
    for (int i = 0; i < beams; ++i) {
      const double a = T_map_laser.theta() + scan.BeamAngle(i);
      const Eigen::Vector2d u(std::cos(a), std::sin(a));
      const bool hit = scan.IsReturn(i);
      const double r = hit ? scan.ranges_m[i] : scan.range_max_m - edge_m;
      if (hit) {
        Cell& c = At(o + r * u);
        if (c.last_hit != scan_index_ && c.hit_scans < 0xffff) ++c.hit_scans;
        c.last_hit = scan_index_;
      }
      const double reach = std::min(r, scan.range_max_m - edge_m) - stop_short_m;
      for (double s = 0.5 * kCell; s < reach; s += 0.5 * kCell) {
        Cell& c = At(o + s * u);
        if (c.last_free == scan_index_) continue;
        c.last_free = scan_index_;
        if (c.free_scans < 0xffff) ++c.free_scans;
      }
    }
  }
  // Whether p is a place someone arrived at: seen through by at least
  // min_scans scans, and each cell within radius_m of it ended in by beams
  // in at most max_hit_ratio as many scans as seen through (a thin
  // structure, a table's legs, is hit about as often as the beams beside it
  // pass through its cells: not a new arrival; a walker passing by hits
  // a few times).
  bool SeenFreeBefore(const Eigen::Vector2d& p,
                      int min_scans,
                      double radius_m,
                      double max_hit_ratio) const {
    const Cell* centre = Find(p);
    if (centre == nullptr || centre->free_scans < min_scans) return false;
    const int n = static_cast<int>(std::ceil(radius_m / kCell));
    for (int dx = -n; dx <= n; ++dx) {
      for (int dy = -n; dy <= n; ++dy) {
        const Eigen::Vector2d q = p + kCell * Eigen::Vector2d(dx, dy);
        if ((q - p).norm() > radius_m) continue;
        const Cell* c = Find(q);
        if (c != nullptr && c->hit_scans > max_hit_ratio * c->free_scans) return false;
      }
    }
    return true;
  }

 private:
  struct Cell {
    std::uint32_t last_free = 0;
    std::uint32_t last_hit = 0;
    std::uint16_t free_scans = 0;
    std::uint16_t hit_scans = 0;
  };
  using Tile = std::vector<Cell>;
  static constexpr int kTile = 64;
  static std::pair<std::int64_t, int> Locate(const Eigen::Vector2d& p) {
    const auto ix = static_cast<std::int64_t>(std::floor(p.x() / kCell));
    const auto iy = static_cast<std::int64_t>(std::floor(p.y() / kCell));
    const std::int64_t tx = ix >= 0 ? ix / kTile : -((-ix + kTile - 1) / kTile);
    const std::int64_t ty = iy >= 0 ? iy / kTile : -((-iy + kTile - 1) / kTile);
    const int index = static_cast<int>((iy - ty * kTile) * kTile + (ix - tx * kTile));
    return {tx * 1000003 + ty, index};
  }
  const Cell* Find(const Eigen::Vector2d& p) const {
    const auto [key, index] = Locate(p);
    const auto it = tiles_.find(key);
    return it == tiles_.end() ? nullptr : &it->second[index];
  }
  Cell& At(const Eigen::Vector2d& p) {
    const auto [key, index] = Locate(p);
    if (key != last_key_ || last_tile_ == nullptr) {
      Tile& t = tiles_[key];
      if (t.empty()) t.resize(kTile * kTile);
      last_tile_ = &t;
      last_key_ = key;
    }
    return (*last_tile_)[index];
  }
  std::map<std::int64_t, Tile> tiles_;
  Tile* last_tile_ = nullptr;
  std::int64_t last_key_ = 0;
  std::uint32_t scan_index_ = 0;
};

// The scan's dynamic returns within a person's reach (0.45 m) of a detection
// at p_base (base frame). Without a static mask (no map): no limit.
int DynamicReturnsNear(const LaserScan& scan,
                       const std::vector<char>& is_static,
                       const Pose2& T_base_laser,
                       const Eigen::Vector2d& p_base) {
  if (is_static.size() != scan.ranges_m.size()) return std::numeric_limits<int>::max();
  int n = 0;
  for (int i = 0; i < static_cast<int>(scan.ranges_m.size()); ++i) {
    if (is_static[i] != 0 || !scan.IsReturn(i)) continue;
    const double a = scan.BeamAngle(i);
    const Eigen::Vector2d q = T_base_laser * Eigen::Vector2d(scan.ranges_m[i] * std::cos(a),
                                                             scan.ranges_m[i] * std::sin(a));
    if ((q - p_base).norm() <= 0.45) ++n;
  }
  return n;
}

// Whether a point (laser frame) lies in the scan's view and range, with no
// return of the beams around its bearing nearer than it by more than a
// person's depth (it would be hidden).
bool InOpenView(const LaserScan& scan, const Eigen::Vector2d& q, const DynamicPeopleOptions& o) {
  const double r = q.norm();
  if (!(r > scan.range_min_m) || r > scan.range_max_m - o.range_edge_margin_m) return false;
  const double a = std::atan2(q.y(), q.x());
  const int beams = static_cast<int>(scan.ranges_m.size());
  const int i = static_cast<int>(std::lround((a - scan.angle_min_rad) / scan.angle_increment_rad));
  if (i < 0 || i >= beams) return false;
  for (int j = std::max(0, i - 2); j <= std::min(beams - 1, i + 2); ++j) {
    if (scan.IsReturn(j) && scan.ranges_m[j] < r - 0.3) return false;
  }
  return true;
}

// A row estimated in the tracking frame, moved into the map frame by the
// correction T_map_tracking of its step.
void MoveToMapFrame(const Pose2& T_map_tracking, TrackState* row) {
  const Eigen::Matrix2d R = T_map_tracking.rotation();
  row->p_map = T_map_tracking * row->p_map;
  row->v_map = R * row->v_map;
  row->covariance_map = R * row->covariance_map * R.transpose();
}

}  // namespace

bool Slammot::Options::IsValid(std::string* why) const {
  OptionCheck check(why);
  check.Nested(mapper, "mapper: ").Nested(detector, "detector: ").Nested(dynamic, "dynamic: ");
  check.Nested(camera, "camera: ").Nested(tracking, "tracking: ").Nested(smoother, "smoother: ");
  check.Nested(slam, "slam: ");
  check.Require(FiniteNonNegative(odometry_sigma_m_per_m) &&
                    FiniteNonNegative(odometry_sigma_rad_per_rad) &&
                    FiniteNonNegative(odometry_sigma_rad_per_m),
                "odometry_sigma_*_per_* must be finite and >= 0");
  check.Rule(FinitePositive(odometry_floor_sigma_m) && FinitePositive(odometry_floor_sigma_rad),
             "odometry_floor_sigma_m",
             odometry_floor_sigma_m,
             "and odometry_floor_sigma_rad " + FormatNumber(odometry_floor_sigma_rad) +
                 " must be finite and > 0");
  check.NonNegative("stationary_speed_mps", stationary_speed_mps);
  check.NonNegative("stationary_after_s", stationary_after_s);
  check.NonNegative("min_map_clearance_m", min_map_clearance_m);
  check.NonNegative("walked_min_m", walked_min_m);
  check.AtLeast("min_report_returns", min_report_returns, 1);
  check.AtLeast("seen_free_min_scans", seen_free_min_scans, 0);
  check.NonNegative("person_exclusion_radius_m", person_exclusion_radius_m);
  check.Require(!initial_pose || initial_pose->IsFinite(), "initial_pose is not finite");
  check.Require(FinitePositive(initial_sigma_m) && FinitePositive(initial_sigma_rad),
                "initial_sigma_m and initial_sigma_rad must be finite and > 0");
  check.NonNegative("max_camera_offset_s", max_camera_offset_s);
  check.InRange(
      "report_coasting_max_s",
      report_coasting_max_s,
      0.0,
      tracking.confirmed_max_coast_s,
      "[0, tracking.confirmed_max_coast_s = " + FormatNumber(tracking.confirmed_max_coast_s) + "]");
  // The Kalman baseline runs with the tracking options of the smoother.
  KalmanPeopleTracker::Options k = kalman;
  k.manager = tracking;
  check.Nested(k, "kalman: ");
  return check.ok();
}

std::string Slammot::Summary::BriefReport() const {
  std::ostringstream out;
  out << "SLAMMOT: " << scans << " scans, " << odometry << " odometry, " << camera_frames
      << " camera frames (" << skeletons << " skeletons, " << skeletons_associated
      << " associated, " << skeletons_unusable << " unusable";
  if (camera_rejected_clock > 0)
    out << ", " << camera_rejected_clock << " frames off the laser clock";
  out << "), " << detections << " person detections";
  if (scans_before_odometry > 0) out << ", " << scans_before_odometry << " scans before odometry";
  out << ", " << track_rows << " track rows";
  if (!step_ms.empty()) {
    std::vector<double> s = step_ms;
    std::sort(s.begin(), s.end());
    out << "; step median " << s[s.size() / 2] << " ms, max " << s.back() << " ms";
  }
  out << "; " << wall_s << " s wall\n  " << mapper.BriefReport() << "\n  " << tracking.BriefReport()
      << "\n  " << smoother.BriefReport();
  if (pose_graph) out << "\n  pose graph: " << slam.BriefReport();
  return out.str();
}

// One person observation or life-cycle event at a step, kept for the batch
// solve (the same front end and association, smoothed over the whole log).
struct JournalEntry {
  enum class Kind { kObserve, kContinue, kMode, kBody, kEnd } kind;
  int id = 0;
  Eigen::Vector2d p_base = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();
  PersonMotionMode mode = PersonMotionMode::kWalking;
  perception::BodyProbabilities body{};
};
struct JournalStep {
  double t = 0.0;
  Pose2 T_prev_curr;
  Eigen::Matrix3d odometry_covariance = Eigen::Matrix3d::Identity();
  std::optional<std::pair<Pose2, Eigen::Matrix3d>> map_pose;
  std::vector<JournalEntry> entries;
  std::set<int> reported;  // confirmed people observed at this step (output rows)
};

// What Slammot knows of a live track beyond the track manager's and the
// smoother's state: the evidence that it is a person, and what its motion
// mode and its reported rows need.
struct TrackNotes {
  std::optional<perception::BodyProbabilities> last_body;  // the body behavior last attached
  std::optional<double> slow_since;        // time its speed fell below stationary_speed_mps
  std::optional<Eigen::Vector2d> birth_p;  // first detected position
  double travel = 0.0;                     // farthest detection from birth_p (m)
  // First seen where the laser had seen through before (a person arrived
  // there, not structure first seen): kept out of the map.
  bool appeared_in_free_space = false;
  bool camera_seen = false;  // a camera skeleton was associated (camera_person_evidence)
  // Batch: journal steps at which it was observed but not reported
  // (tentative, or not shown to be a person yet).
  std::vector<std::size_t> unreported_steps;
};

// The person detections of one scan kept for association (map frame), and
// the dynamic returns on each.
struct StepDetections {
  std::vector<MapDetection> map;
  std::vector<int> returns;
};

// The tracks the association observed at one scan step, in the order of
// the association's matches then births, with the map-frame detection and
// the dynamic returns of each.
struct StepObservations {
  std::vector<int> ids;
  std::map<int, Eigen::Vector2d> p_map;
  std::map<int, int> returns;
};

struct Slammot::Impl {
  LogHeader header;
  Slammot::Options options;
  LaserSetup laser;
  PeopleDetector detector;
  TrackManager manager;
  std::optional<KalmanPeopleTracker> kalman;
  SlammotSmoother smoother;
  OnlineMapper mapper;
  // The map frame's pose graph (Options::static_map kPoseGraph), and where
  // its world (the first scan's laser frame) lies in the map frame.
  std::optional<OnlineLaserSlam> slam;
  Pose2 T_map_world;
  BodyClassifier body_classifier;
  Slammot::StepObserver step_observer;
  Slammot::Summary summary;

  std::optional<OdometryRecord> last_odometry;
  std::optional<Pose2> odometry_at_last_step;  // T_odom_base at the previous scan
  bool initialized = false;
  Pose2 last_robot;  // the robot pose estimated at the previous scan
  // The robot pose's covariance (map frame, x y theta) that puts this
  // scan's detections into the map frame for association: what the pose
  // gained since the previous scan, when the tracks' predictions were
  // last tied to the robot (the odometry step, StepCovarianceInMap), fused
  // with this scan's map match (FuseRobotCovariance).
  // Not the match's own covariance, which is unbounded along a direction
  // the scan does not constrain, and not the pose's whole uncertainty:
  // the tracks were estimated with the same robot, so its drift moves
  // predictions and detections together (docs/slammot.md).
  Eigen::Matrix3d robot_cov_step = Eigen::Matrix3d::Zero();
  bool finished = false;
  double last_scan_t = -std::numeric_limits<double>::infinity();
  LaserScan last_scan;
  std::vector<JournalStep> journal;
  // What is known of each live track beyond the track manager's and the
  // smoother's state, by track id; ForgetDeadTracks ends a track's notes
  // with the track.
  std::map<int, TrackNotes> notes;
  FreeSpace free_space;
  std::size_t steps_done = 0;

  std::vector<TrackState> rows;
  std::vector<double> robot_t;
  std::vector<Pose2> robot_T;     // map frame
  std::vector<Pose2> tracking_T;  // the same steps in the tracking frame
  std::vector<LaserScan> static_scans;

  Impl(const LogHeader& h, const Slammot::Options& o)
      : header(h),
        options(o),
        detector(o.detector),
        manager(o.tracking),
        smoother(o.smoother),
        mapper(o.mapper) {
    laser = *header.laser;
    if (o.static_map == Slammot::Options::StaticMap::kPoseGraph) slam.emplace(o.slam);
    if (o.tracker == Slammot::Options::Tracker::kKalman) {
      KalmanPeopleTracker::Options k = o.kalman;
      k.manager = o.tracking;
      kalman.emplace(k);
    }
  }

  // The covariance Q of an odometry step (in the previous base frame, x y
  // theta) in the map frame, at the previous pose T_prev: B Q B^T with
  // B = diag(R(theta_prev), 1).
  static Eigen::Matrix3d StepCovarianceInMap(const Pose2& T_prev, const Eigen::Matrix3d& Q) {
    Eigen::Matrix3d B = Eigen::Matrix3d::Identity();
    B.topLeftCorner<2, 2>() = T_prev.rotation();
    const Eigen::Matrix3d out = B * Q * B.transpose();
    return 0.5 * (out + out.transpose());
  }
  // P fused with a map match of covariance L (the Kalman update with an
  // identity measurement): P - P (P + L)^-1 P. Stable when L is huge along
  // a direction (P is kept there) or P is (L is taken).
  static Eigen::Matrix3d FuseRobotCovariance(const Eigen::Matrix3d& P, const Eigen::Matrix3d& L) {
    const Eigen::Matrix3d S = P + L;
    const Eigen::Matrix3d out = P - P * S.ldlt().solve(P);
    return 0.5 * (out + out.transpose());
  }

  Eigen::Matrix3d OdometryCovariance(const Pose2& d) const {
    const double dist = d.translation().norm();
    const double rot = std::abs(d.theta());
    const double sm = options.odometry_floor_sigma_m + options.odometry_sigma_m_per_m * dist;
    const double sr = options.odometry_floor_sigma_rad + options.odometry_sigma_rad_per_rad * rot +
                      options.odometry_sigma_rad_per_m * dist;
    return Eigen::Vector3d(sm * sm, sm * sm, sr * sr).asDiagonal();
  }

  // The odometry pose at time t: the last record, carried forward by its
  // velocities if t is later.
  Pose2 OdometryAt(double t) const {
    const OdometryRecord& o = *last_odometry;
    const double dt = t - o.t;
    if (dt <= 0.0) return o.T_odom_base;
    const double th = o.omega_radps * dt;
    return o.T_odom_base *
           Pose2(o.v_mps * dt * std::cos(th / 2), o.v_mps * dt * std::sin(th / 2), th);
  }

  std::vector<TrackPrediction> Predictions(double t) const {
    std::vector<TrackPrediction> out;
    for (const TrackInfo& info : manager.LiveTracks()) {
      const auto pred = smoother.PredictPerson(info.id, t);
      if (!pred) {
        throw InvariantError("Slammot: live track " + std::to_string(info.id) +
                             " has no state in the smoother");
      }
      out.push_back({info.id, pred->first, pred->second});
    }
    return out;
  }

  void Step(const LaserScan& scan) {
    const auto start = std::chrono::steady_clock::now();
    const double t = scan.t;
    const std::size_t first_row = rows.size();
    JournalStep step;
    step.t = t;
    const Pose2 predicted = PredictRobot(t, &step);

    // Localise against the static map built so far.
    OnlineMapper::Localization loc = mapper.Localize(scan, laser.T_base_laser, predicted);
    mapper.CountLocalization(loc);
    const Pose2 T_map_base_now = loc.matched ? loc.T_map_base : predicted;
    if (loc.matched) robot_cov_step = FuseRobotCovariance(robot_cov_step, loc.covariance);

    // People from the dynamic returns, and their predictions (from the
    // previous step's estimates) for association.
    StepDetections detections;
    std::vector<TrackPrediction> predictions;
    if (options.track_people) {
      detections = DetectPeople(scan, loc, T_map_base_now);
      if (!kalman) predictions = Predictions(t);
    }

    // The robot step (the first one is the prior of Initialize).
    if (steps_done > 0) {
      if (!kalman) smoother.AddRobotStep(t, step.T_prev_curr, step.odometry_covariance);
      if (loc.matched) {
        if (!kalman) smoother.AddRobotPoseObservation(loc.T_map_base, loc.covariance);
        step.map_pose = std::make_pair(loc.T_map_base, loc.covariance);
      }
    }

    StepObservations observed;
    if (options.track_people && kalman) {
      ReportKalmanTracks(t, detections);
    } else if (options.track_people) {
      observed = AssociateAndObserve(t, T_map_base_now, detections, predictions, &step);
    }
    for (const int id : observed.ids) RecordTravel(id, observed.p_map.at(id));
    if (!kalman) {
      smoother.Update();
      // The steps that left the window: online output is per current step,
      // so their final estimates are not needed (and must not pile up).
      smoother.TakeFinalized();
      if (options.track_people) {
        SetMotionModes(t, &step);
        ReportRows(scan, observed, &step);
      }
    }
    const Pose2 T_tracking_base = kalman ? T_map_base_now : smoother.RobotPose();
    last_robot = T_tracking_base;

    // The static maps, without the beams on people.
    const std::vector<Eigen::Vector2d> people_now = PeopleOffTheMap(detections, observed);
    ForgetDeadTracks();
    InsertIntoMap(scan, T_tracking_base, people_now);
    robot_t.push_back(t);
    tracking_T.push_back(T_tracking_base);
    robot_T.push_back(slam ? AddToPoseGraph(first_row) : T_tracking_base);
    last_scan = scan;
    last_scan_t = t;
    // The journal is kept for the batch solve only (online memory stays flat).
    if (options.mode == Slammot::Options::Mode::kBatch) journal.push_back(std::move(step));
    ++steps_done;
    summary.step_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count());
  }

  void Camera(const CameraRecord& frame) {
    ++summary.camera_frames;
    if (!header.camera || !options.track_people || kalman || steps_done == 0) return;
    if (std::abs(frame.t - last_scan_t) > options.max_camera_offset_s) {
      ++summary.camera_rejected_clock;
      return;
    }
    summary.skeletons += frame.people.size();
    // Skeleton bearings (with the laser range) against the live tracks,
    // in the robot frame, by optimal assignment within 1 m.
    const std::vector<TrackInfo> live = manager.LiveTracks();
    if (live.empty() || frame.people.empty()) return;
    const Pose2 T_base_map = smoother.RobotPose().inverse();
    std::vector<Eigen::Vector2d> track_base;
    for (const TrackInfo& info : live) {
      const auto est = smoother.Person(info.id);
      track_base.push_back(est ? Eigen::Vector2d(T_base_map * est->p_map)
                               : Eigen::Vector2d::Constant(1e9));
    }
    std::vector<std::optional<PersonDetection>> dets;
    for (const perception::Skeleton2D& s : frame.people) {
      dets.push_back(DetectFromSkeleton(
          s, *header.camera, frame.t, &last_scan, laser.T_base_laser, options.camera));
      if (!dets.back()) ++summary.skeletons_unusable;
    }
    // Confirmed tracks first, then the tentative ones with the skeletons
    // left (as the track manager's cascade): a skeleton is evidence for the
    // person's track, not for a second detection of them nearby.
    std::vector<int> match(dets.size(), -1);
    for (int stage = 0; stage < 2; ++stage) {
      Eigen::MatrixXd cost = Eigen::MatrixXd::Constant(dets.size(), live.size(), kForbidden);
      bool any = false;
      for (std::size_t i = 0; i < dets.size(); ++i) {
        if (!dets[i] || match[i] >= 0) continue;
        for (std::size_t j = 0; j < live.size(); ++j) {
          if ((live[j].status == TrackStatus::kTentative) != (stage == 1)) continue;
          if (std::find(match.begin(), match.end(), static_cast<int>(j)) != match.end()) continue;
          const double d = (dets[i]->p_base - track_base[j]).norm();
          if (d <= 1.0) {
            cost(i, j) = d;
            any = true;
          }
        }
      }
      if (!any) continue;
      const std::vector<int> m = SolveAssignment(cost);
      for (std::size_t i = 0; i < dets.size(); ++i) {
        if (m[i] >= 0) match[i] = m[i];
      }
    }
    for (std::size_t i = 0; i < dets.size(); ++i) {
      if (match[i] < 0) continue;
      ++summary.skeletons_associated;
      const int id = live[match[i]].id;
      if (options.camera_person_evidence) {
        manager.AddPersonEvidence(id, frame.t);
        notes[id].camera_seen = true;
      }
      if (!body_classifier) continue;
      const auto q = body_classifier(id, frame.people[i], frame.t);
      if (!q) continue;
      notes[id].last_body = *q;
      smoother.AttachBodyObservation(id, *q);
      JournalEntry e{JournalEntry::Kind::kBody, id};
      e.body = *q;
      if (!journal.empty()) journal.back().entries.push_back(e);
    }
  }

  // The batch solve: the journal replayed into one smoother without a
  // window, solved once. `graph`: the pose graph's final robot poses (map
  // frame), one per step, that the rows are moved to; null: the tracking frame's.
  void Batch(const std::vector<Pose2>* graph) {
    SlammotSmoother::Options o = options.smoother;
    o.window_s = std::numeric_limits<double>::infinity();
    SlammotSmoother batch(o);
    for (std::size_t k = 0; k < journal.size(); ++k) {
      const JournalStep& s = journal[k];
      if (k == 0) {
        batch.Initialize(s.t, s.map_pose->first, s.map_pose->second);
      } else {
        batch.AddRobotStep(s.t, s.T_prev_curr, s.odometry_covariance);
        if (s.map_pose) batch.AddRobotPoseObservation(s.map_pose->first, s.map_pose->second);
      }
      for (const JournalEntry& e : s.entries) {
        switch (e.kind) {
          case JournalEntry::Kind::kObserve:
            batch.AddPersonObservation(e.id, e.p_base, e.covariance);
            break;
          case JournalEntry::Kind::kContinue:
            batch.ContinuePerson(e.id);
            break;
          case JournalEntry::Kind::kMode:
            batch.SetPersonMode(e.id, e.mode);
            break;
          case JournalEntry::Kind::kBody:
            batch.AttachBodyObservation(e.id, e.body);
            break;
          case JournalEntry::Kind::kEnd:
            batch.EndPerson(e.id);
            break;
        }
      }
    }
    batch.Update();
    const std::vector<SlammotSmoother::StepEstimate> steps = batch.Window();
    if (steps.size() != journal.size()) {
      throw InvariantError("Slammot batch: " + std::to_string(steps.size()) +
                           " estimated steps for " + std::to_string(journal.size()) + " scans");
    }
    robot_T.clear();
    tracking_T.clear();
    for (std::size_t k = 0; k < steps.size(); ++k) {
      tracking_T.push_back(steps[k].T_map_base);
      robot_T.push_back(graph ? (*graph)[k] : steps[k].T_map_base);
      const Pose2 T_map_tracking = robot_T.back() * tracking_T.back().inverse();
      std::map<int, perception::BodyProbabilities> body;
      for (const auto& [id, q] : steps[k].body) body[id] = q;
      for (const PersonEstimate& p : steps[k].people) {
        if (journal[k].reported.count(p.id) == 0) continue;
        TrackState row;
        row.t = steps[k].t;
        row.id = p.id;
        row.p_map = p.p_map;
        row.v_map = p.v_map;
        row.covariance_map = p.has_covariance ? p.covariance_map : Eigen::Matrix2d::Zero();
        const auto b = body.find(p.id);
        if (b != body.end()) row.body_probabilities = b->second;
        if (graph) MoveToMapFrame(T_map_tracking, &row);
        rows.push_back(row);
      }
    }
    summary.smoother = batch.summary();
  }

 private:
  // The step's scan, people beams removed (static_scans.back()), with the
  // odometry at it into the pose graph; returns the step's robot pose in
  // the map frame and moves the rows reported at the step (from
  // first_row) into it. The map frame is anchored at the first scan: its
  // robot pose there is the initial pose, as the tracking frame's.
  Pose2 AddToPoseGraph(std::size_t first_row) {
    const Pose2& T_base_laser = laser.T_base_laser;
    const KeyframeUpdate u =
        slam->AddScan({static_scans.back(), *odometry_at_last_step * T_base_laser, true});
    if (slam->num_scans() == 1) {
      const Pose2 T0 = options.initial_pose ? *options.initial_pose : Pose2();
      T_map_world = T0 * T_base_laser * u.T_world_scan.inverse();
    }
    const Pose2 T_map_base = T_map_world * u.T_world_scan * T_base_laser.inverse();
    const Pose2 T_map_tracking = T_map_base * tracking_T.back().inverse();
    for (std::size_t i = first_row; i < rows.size(); ++i) MoveToMapFrame(T_map_tracking, &rows[i]);
    return T_map_base;
  }

  // The robot pose at scan time t before the map match: the initial pose
  // at the first scan, else the last pose moved by the odometry since.
  // Fills the journal step's odometry (or prior) and sets robot_cov_step.
  Pose2 PredictRobot(double t, JournalStep* step) {
    const Pose2 odom_now = OdometryAt(t);
    Pose2 predicted;
    if (!initialized) {
      const Pose2 T0 = options.initial_pose ? *options.initial_pose : Pose2();
      const Eigen::Matrix3d cov =
          Eigen::Vector3d(options.initial_sigma_m * options.initial_sigma_m,
                          options.initial_sigma_m * options.initial_sigma_m,
                          options.initial_sigma_rad * options.initial_sigma_rad)
              .asDiagonal();
      if (!kalman) smoother.Initialize(t, T0, cov);
      step->map_pose = std::make_pair(T0, cov);  // the batch replay's prior
      predicted = T0;
      robot_cov_step = cov;
      initialized = true;
    } else {
      step->T_prev_curr = odometry_at_last_step->between(odom_now);
      step->odometry_covariance = OdometryCovariance(step->T_prev_curr);
      predicted = last_robot * step->T_prev_curr;
      robot_cov_step = StepCovarianceInMap(last_robot, step->odometry_covariance);
    }
    odometry_at_last_step = odom_now;
    return predicted;
  }

  // The scan's person detections in the map frame: from the returns off the
  // map once the scan is localised, else from the leg detector if
  // leg_detector_fallback; those near the static map are dropped (counted).
  StepDetections DetectPeople(const LaserScan& scan,
                              const OnlineMapper::Localization& loc,
                              const Pose2& T_map_base_now) {
    StepDetections out;
    std::optional<std::vector<PersonDetection>> people;
    // A bootstrap match (against the first second's unconfirmed voxels)
    // places the robot but cannot tell people from structure yet.
    if (loc.matched && !loc.bootstrap) {
      people = DetectDynamicPeople(scan, loc.is_static, laser.T_base_laser, options.dynamic);
    }
    if (people) {
      ++summary.scans_dynamic_detection;
    } else if (options.leg_detector_fallback) {
      const StaticMap static_map([this](const Eigen::Vector2d& p) {
        return mapper.DistanceToStatic(p, options.mapper.static_distance_m);
      });
      people =
          detector
              .Detect(
                  scan, laser.T_base_laser, mapper.empty() ? nullptr : &static_map, T_map_base_now)
              .people;
    } else {
      // No map to tell people from structure yet (the first scans), or
      // an unmapped view: no people at this step (counted).
      ++summary.scans_without_people;
      people.emplace();
    }
    for (const PersonDetection& d : *people) {
      MapDetection md = ToMapFrame(d, T_map_base_now, robot_cov_step);
      if (options.min_map_clearance_m > 0.0 &&
          std::isfinite(mapper.DistanceToStatic(md.p_map, options.min_map_clearance_m))) {
        ++summary.detections_near_map;  // structure seen anew, not a person
        continue;
      }
      if (options.arrival_evidence && options.seen_free_min_scans > 0) {
        md.person_evidence = free_space.SeenFreeBefore(
            md.p_map, options.seen_free_min_scans, kArrivalClearRadius, kArrivalMaxHitRatio);
      }
      out.map.push_back(md);
      out.returns.push_back(DynamicReturnsNear(scan, loc.is_static, laser.T_base_laser, d.p_base));
    }
    summary.detections += people->size();
    return out;
  }

  // The Kalman baseline's step: its tracks' rows at time t.
  void ReportKalmanTracks(double t, const StepDetections& detections) {
    for (const auto& s : kalman->Step(t, detections.map)) {
      // The same reporting rule as the factor graph's: a track seen at
      // this step with fewer than min_report_returns returns on its
      // detection (the nearest within 1 m: the filter does not say which
      // it matched) is not reported then.
      if (s.status == TrackStatus::kConfirmed) {
        int best = -1;
        double best_d = 1.0;
        for (std::size_t j = 0; j < detections.map.size(); ++j) {
          const double dist = (detections.map[j].p_map - s.x.head<2>()).norm();
          if (dist < best_d) {
            best_d = dist;
            best = static_cast<int>(j);
          }
        }
        if (best >= 0 && detections.returns[best] < options.min_report_returns) continue;
      }
      TrackState row;
      row.t = t;
      row.id = s.id;
      row.p_map = s.x.head<2>();
      row.v_map = s.x.tail<2>();
      row.covariance_map = s.P.topLeftCorner<2, 2>();
      rows.push_back(row);
    }
  }

  // The factor graph's association at time t (shown to the step observer),
  // and its decisions given to the smoother and the journal: an
  // observation for each matched or born track, the end of each dead one,
  // a continued state for each live track not observed.
  StepObservations AssociateAndObserve(double t,
                                       const Pose2& T_map_base_now,
                                       const StepDetections& detections,
                                       const std::vector<TrackPrediction>& predictions,
                                       JournalStep* step) {
    const AssociationResult assoc = manager.Step(t, predictions, detections.map);
    if (step_observer) {
      Slammot::StepReport report;
      report.t = t;
      report.T_map_base = T_map_base_now;
      report.detections = detections.map;
      report.predictions = predictions;
      report.association = assoc;
      report.live = manager.LiveTracks();
      step_observer(report);
    }
    summary.detections_rejected += assoc.rejected_detections.size();
    StepObservations observed;
    std::set<int> touched;
    auto observe = [&](int id, int det) {
      const PersonDetection& d = detections.map[det].detection;
      smoother.AddPersonObservation(id, d.p_base, d.covariance_base);
      step->entries.push_back({JournalEntry::Kind::kObserve, id, d.p_base, d.covariance_base});
      touched.insert(id);
      observed.ids.push_back(id);
      observed.p_map[id] = detections.map[det].p_map;
      observed.returns[id] = detections.returns[det];
    };
    for (const auto& [id, det] : assoc.matches) observe(id, det);
    for (const auto& [id, det] : assoc.births) observe(id, det);
    for (const int id : assoc.deaths) {
      smoother.EndPerson(id);
      step->entries.push_back({JournalEntry::Kind::kEnd, id});
    }
    for (const TrackInfo& info : manager.LiveTracks()) {
      if (touched.count(info.id) == 0) {
        smoother.ContinuePerson(info.id);
        step->entries.push_back({JournalEntry::Kind::kContinue, info.id});
      }
    }
    return observed;
  }

  // Beams on people who have been seen to walk (moved walked_min_m since
  // their birth) stay out of the map, whether they walk or stand now.
  // Tracks that never moved may be structure not mapped yet: their
  // returns go in, become static after min_static_span_s and the track
  // dies (a person standing still since first seen is lost the same way;
  // docs/slammot.md).
  bool Walked(int id) const {
    const auto n = notes.find(id);
    if (n == notes.end()) return false;
    if (n->second.appeared_in_free_space || n->second.camera_seen) return true;
    return n->second.birth_p && n->second.travel >= options.walked_min_m;
  }

  // Travel is measured on the detections (not the estimates, which a new
  // track's weak prior lets wander): structure does not move.
  void RecordTravel(int id, const Eigen::Vector2d& p) {
    TrackNotes& n = notes[id];
    if (!n.birth_p) {
      n.birth_p = p;
      if (options.seen_free_min_scans > 0 &&
          free_space.SeenFreeBefore(
              p, options.seen_free_min_scans, kArrivalClearRadius, kArrivalMaxHitRatio)) {
        n.appeared_in_free_space = true;
      }
    }
    const Eigen::Vector2d& birth = *n.birth_p;
    n.travel = std::max(n.travel, (p - birth).norm());
  }

  // Motion modes for the next step, from the speed just estimated at time
  // t and the body behavior last seen.
  void SetMotionModes(double t, JournalStep* step) {
    for (const TrackInfo& info : manager.LiveTracks()) {
      const auto est = smoother.Person(info.id);
      if (!est) continue;
      TrackNotes& n = notes[info.id];
      // Stationary once slow for stationary_after_s: a newborn track's
      // velocity is still the prior's zero, not evidence of standing.
      bool stationary = false;
      if (est->v_map.norm() < options.stationary_speed_mps) {
        if (!n.slow_since) n.slow_since = t;
        stationary = t - *n.slow_since >= options.stationary_after_s;
      } else {
        n.slow_since.reset();
      }
      if (n.last_body) {
        // Sitting or picking up: not walking, whatever the velocity noise says.
        const perception::BodyProbabilities& q = *n.last_body;
        if (q[static_cast<int>(perception::BodyBehavior::kSit)] +
                q[static_cast<int>(perception::BodyBehavior::kPickUp)] >
            0.5) {
          stationary = true;
        }
      }
      const PersonMotionMode mode =
          stationary ? PersonMotionMode::kStationary : PersonMotionMode::kWalking;
      smoother.SetPersonMode(info.id, mode);
      JournalEntry e{JournalEntry::Kind::kMode, info.id};
      e.mode = mode;
      step->entries.push_back(e);
    }
  }

  // Online rows: confirmed people observed at this step, and those missed
  // for at most report_coasting_max_s (a scan or two without a detection:
  // the prediction), as estimated now. Batch: the journal step's reported
  // people, and the earlier steps of those now known to be people.
  void ReportRows(const LaserScan& scan, const StepObservations& observed, JournalStep* step) {
    const bool batch = options.mode == Slammot::Options::Mode::kBatch;
    if (batch) {
      for (const int id : observed.ids) {
        const auto info = manager.Track(id);
        if (info && !info->ever_confirmed) notes[id].unreported_steps.push_back(steps_done);
      }
    }
    for (const int id : ObservablePeople(scan, observed)) {
      const auto info = manager.Track(id);
      if (!info || !info->ever_confirmed) continue;
      // A track that has neither walked nor appeared in free space may
      // be structure seen for the first time: not reported (yet).
      if (!options.report_unproven_tracks && !Walked(id)) {
        if (batch) notes[id].unreported_steps.push_back(steps_done);
        continue;
      }
      step->reported.insert(id);
      if (batch) {
        // Offline, a track known to be a person is reported over its
        // whole observed life: the steps before its confirmation too.
        std::vector<std::size_t>& pending = notes[id].unreported_steps;
        for (const std::size_t k : pending) journal[k].reported.insert(id);
        pending.clear();
      }
      if (options.mode == Slammot::Options::Mode::kOnline) {
        const auto est = smoother.Person(id, options.covariances);
        if (!est) continue;
        TrackState row;
        row.covariance_map = est->has_covariance ? est->covariance_map : Eigen::Matrix2d::Zero();
        row.t = scan.t;
        row.id = id;
        row.p_map = est->p_map;
        row.v_map = est->v_map;
        const auto n = notes.find(id);
        if (n != notes.end() && n->second.last_body) row.body_probabilities = *n->second.last_body;
        rows.push_back(row);
      }
    }
  }

  // The tracks observable at this scan: those observed with at least
  // min_report_returns returns, then the coasting ones missed for at most
  // report_coasting_max_s whose place the scan shows (not hidden behind a
  // nearer return): an occluded person is not observable, and reporting
  // them would be a false positive.
  std::vector<int> ObservablePeople(const LaserScan& scan, const StepObservations& observed) const {
    std::vector<int> report;
    for (const int id : observed.ids) {
      // Too few returns on the person: not observable at this step.
      if (observed.returns.at(id) >= options.min_report_returns) report.push_back(id);
    }
    const Pose2 T_laser_map = (smoother.RobotPose() * laser.T_base_laser).inverse();
    for (const TrackInfo& info : manager.LiveTracks()) {
      if (info.status != TrackStatus::kCoasting ||
          scan.t - info.last_seen_t > options.report_coasting_max_s) {
        continue;
      }
      const auto est = smoother.Person(info.id);
      if (est && InOpenView(scan, T_laser_map * est->p_map, options.dynamic)) {
        report.push_back(info.id);
      }
    }
    return report;
  }

  // Where the people who have walked are now (map frame), whose beams stay
  // out of the static map.
  std::vector<Eigen::Vector2d> PeopleOffTheMap(const StepDetections& detections,
                                               const StepObservations& observed) {
    std::vector<Eigen::Vector2d> people_now;
    if (kalman) {
      for (const MapDetection& d : detections.map) {
        // The Kalman tracker does not say which detection it matched: each
        // detection counts for the nearest live track within 1 m.
        int best = -1;
        double best_d = 1.0;
        for (const auto& k : kalman->LiveTracks()) {
          const double dist = (k.x.head<2>() - d.p_map).norm();
          if (dist < best_d) {
            best_d = dist;
            best = k.id;
          }
        }
        if (best < 0) continue;
        RecordTravel(best, d.p_map);
        if (Walked(best)) people_now.push_back(d.p_map);
      }
      for (const auto& k : kalman->LiveTracks()) {
        if (Walked(k.id)) people_now.push_back(k.x.head<2>());
      }
    } else if (options.track_people) {
      for (const TrackInfo& info : manager.LiveTracks()) {
        if (!Walked(info.id)) continue;
        if (const auto est = smoother.Person(info.id)) people_now.push_back(est->p_map);
      }
      for (const int id : observed.ids) {
        if (Walked(id)) people_now.push_back(observed.p_map.at(id));
      }
    }
    return people_now;
  }

  // The notes of the tracks that are no longer live: the one place they
  // end, whether the track died in the association or left the Kalman
  // baseline's tracks.
  void ForgetDeadTracks() {
    std::set<int> live;
    if (kalman) {
      for (const auto& k : kalman->LiveTracks()) live.insert(k.id);
    } else {
      for (const TrackInfo& info : manager.LiveTracks()) live.insert(info.id);
    }
    for (auto it = notes.begin(); it != notes.end();) {
      it = live.count(it->first) == 0 ? notes.erase(it) : std::next(it);
    }
  }

  // The scan into the static map (and the free-space record) at the robot
  // pose T_map_base, its beams within person_exclusion_radius_m of
  // people_now excluded; the scan kept for the occupancy map without them.
  void InsertIntoMap(const LaserScan& scan,
                     const Pose2& T_map_base,
                     const std::vector<Eigen::Vector2d>& people_now) {
    std::vector<char> exclude(scan.ranges_m.size(), 0);
    LaserScan kept = scan;
    if (!people_now.empty()) {
      const Pose2 T_map_laser = T_map_base * laser.T_base_laser;
      const double r2 = options.person_exclusion_radius_m * options.person_exclusion_radius_m;
      for (int i = 0; i < static_cast<int>(scan.ranges_m.size()); ++i) {
        if (!scan.IsReturn(i)) continue;
        const double a = scan.BeamAngle(i);
        const Eigen::Vector2d p = T_map_laser * Eigen::Vector2d(scan.ranges_m[i] * std::cos(a),
                                                                scan.ranges_m[i] * std::sin(a));
        for (const Eigen::Vector2d& q : people_now) {
          if ((p - q).squaredNorm() <= r2) {
            exclude[i] = 1;
            kept.ranges_m[i] = scan.range_max_m;  // no return
            break;
          }
        }
      }
    }
    mapper.Insert(scan, laser.T_base_laser, T_map_base, exclude);
    if (options.track_people && options.seen_free_min_scans > 0) {
      free_space.Insert(scan,
                        T_map_base * laser.T_base_laser,
                        options.person_exclusion_radius_m,
                        options.dynamic.range_edge_margin_m);
    }
    static_scans.push_back(std::move(kept));
  }
};

Slammot::Slammot(const LogHeader& header) : Slammot(header, Options()) {}

Slammot::Slammot(const LogHeader& header, const Options& options) {
  if (!header.laser) {
    throw InputError("Slammot: the log header has no laser set-up; SLAMMOT needs the laser");
  }
  ThrowIfInvalid<std::invalid_argument>(options, "Slammot::Options: ");
  impl_ = std::make_unique<Impl>(header, options);
}

Slammot::~Slammot() = default;

void Slammot::SetBodyClassifier(BodyClassifier classifier) {
  impl_->body_classifier = std::move(classifier);
}

void Slammot::SetStepObserver(StepObserver observer) { impl_->step_observer = std::move(observer); }

void Slammot::Add(const LogRecord& record) {
  Impl& m = *impl_;
  if (m.finished) throw InputError("Slammot::Add after Finish()");
  const auto start = std::chrono::steady_clock::now();
  if (const auto* o = std::get_if<OdometryRecord>(&record)) {
    if (!o->T_odom_base.IsFinite() || !std::isfinite(o->t) || !std::isfinite(o->v_mps) ||
        !std::isfinite(o->omega_radps)) {
      throw InputError("Slammot: odometry at t = " + std::to_string(o->t) + " is not finite");
    }
    if (!WithinCoordinateLimit(o->T_odom_base.x(), o->T_odom_base.y())) {
      throw InputError("Slammot: odometry at t = " + std::to_string(o->t) + ": T_odom_base (" +
                       FormatNumber(o->T_odom_base.x()) + ", " + FormatNumber(o->T_odom_base.y()) +
                       ") m is beyond the coordinate limit of +-" + FormatNumber(kMaxCoordinateM) +
                       " m (kMaxCoordinateM)");
    }
    if (m.last_odometry && o->t < m.last_odometry->t) {
      throw InputError(
          "Slammot: odometry at t = " + FormatNumber(o->t) +
          " is older than the previous odometry (t = " + FormatNumber(m.last_odometry->t) +
          "): odometry must come in time order (it replaced the newer one)");
    }
    m.last_odometry = *o;
    ++m.summary.odometry;
  } else if (const auto* s = std::get_if<ScanRecord>(&record)) {
    ValidateScan(s->scan, "Slammot: scan at t = " + std::to_string(s->scan.t));
    if (s->scan.t <= m.last_scan_t) {
      throw InputError("Slammot: scan at t = " + std::to_string(s->scan.t) +
                       " is not after the previous scan (t = " + std::to_string(m.last_scan_t) +
                       ")");
    }
    ++m.summary.scans;
    if (!m.last_odometry) {
      ++m.summary.scans_before_odometry;
    } else {
      m.Step(s->scan);
    }
  } else if (const auto* c = std::get_if<CameraRecord>(&record)) {
    m.Camera(*c);
  } else if (std::holds_alternative<GroundTruthRecord>(record)) {
    ++m.summary.ground_truth;
  }
  m.summary.wall_s +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void Slammot::Finish() {
  Impl& m = *impl_;
  if (m.finished) return;
  const auto start = std::chrono::steady_clock::now();
  m.finished = true;
  // The pose graph's final solve; batch, its poses are the output's.
  std::vector<Pose2> graph;
  if (m.slam && m.slam->num_scans() > 0) {
    const LaserSlamResult result = m.slam->Finish();
    const Pose2 T_laser_base = m.laser.T_base_laser.inverse();
    for (const Pose2& T : result.T_world_scan) graph.push_back(m.T_map_world * T * T_laser_base);
    m.summary.pose_graph = true;
    m.summary.slam = result.summary;
  }
  if (m.options.mode == Slammot::Options::Mode::kBatch && !m.kalman && !m.journal.empty()) {
    m.Batch(m.slam ? &graph : nullptr);
  } else {
    m.summary.smoother = m.smoother.summary();
  }
  std::stable_sort(m.rows.begin(), m.rows.end(), [](const TrackState& a, const TrackState& b) {
    return a.t != b.t ? a.t < b.t : a.id < b.id;
  });
  m.summary.track_rows = m.rows.size();
  m.summary.mapper = m.mapper.summary();
  m.summary.tracking = m.kalman ? m.kalman->manager().summary() : m.manager.summary();
  m.summary.wall_s +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

const std::vector<TrackState>& Slammot::tracks() const { return impl_->rows; }
const std::vector<double>& Slammot::robot_times() const { return impl_->robot_t; }
const std::vector<Pose2>& Slammot::robot_poses() const { return impl_->robot_T; }
const std::vector<LaserScan>& Slammot::static_scans() const { return impl_->static_scans; }
const OnlineMapper& Slammot::mapper() const { return impl_->mapper; }
SlamMap Slammot::ExportMap(const std::string& source) const {
  const Impl& m = *impl_;
  if (!m.slam) {
    throw InputError(
        "Slammot::ExportMap: the static map is the voxel map (Options::static_map "
        "kVoxelMap); only the pose graph's map can be exported");
  }
  if (m.slam->num_scans() == 0) {
    throw InputError("Slammot::ExportMap: no scan step yet (the pose graph is empty)");
  }
  SlamMap map = m.slam->ExportMap(source);
  for (SlamMapKeyframe& k : map.keyframes) k.T_world_scan = m.T_map_world * k.T_world_scan;
  return map;
}
void Slammot::SetPriorMap(std::shared_ptr<const Relocalizer> map) {
  Impl& m = *impl_;
  if (!m.slam) {
    throw InputError(
        "Slammot::SetPriorMap: the static map is the voxel map (Options::static_map "
        "kVoxelMap); a saved map needs the pose graph");
  }
  // The pose graph's world is the first scan's laser frame, which the
  // first step places at the initial pose (AddToPoseGraph).
  const Pose2 T0 = m.options.initial_pose ? *m.options.initial_pose : Pose2();
  m.slam->SetPriorMap(std::move(map), T0 * m.laser.T_base_laser);
}

const LaserSlamSummary& Slammot::PoseGraphSummary() const {
  if (!impl_->slam) {
    throw InputError(
        "Slammot::PoseGraphSummary: the static map is the voxel map (Options::static_map "
        "kVoxelMap)");
  }
  return impl_->slam->summary();
}
const Slammot::Summary& Slammot::summary() const { return impl_->summary; }

std::vector<TrackState> Slammot::CurrentPeople() const {
  const Impl& m = *impl_;
  std::vector<TrackState> out;
  if (m.kalman) {
    for (const auto& s : m.kalman->LiveTracks()) {
      TrackState row;
      row.t = s.t;
      row.id = s.id;
      row.p_map = s.x.head<2>();
      row.v_map = s.x.tail<2>();
      row.covariance_map = s.P.topLeftCorner<2, 2>();
      out.push_back(row);
    }
  } else {
    for (const TrackInfo& info : m.manager.LiveTracks()) {
      if (!info.ever_confirmed) continue;
      const auto est = m.smoother.Person(info.id, /*with_covariance=*/true);
      if (!est) continue;
      TrackState row;
      row.t = est->t;
      row.id = info.id;
      row.p_map = est->p_map;
      row.v_map = est->v_map;
      row.covariance_map = est->covariance_map;
      const auto n = m.notes.find(info.id);
      if (n != m.notes.end() && n->second.last_body) row.body_probabilities = *n->second.last_body;
      out.push_back(row);
    }
  }
  // Tracked in the tracking frame; placed by the latest step's correction.
  if (m.slam && !m.robot_T.empty()) {
    const Pose2 T_map_tracking = m.robot_T.back() * m.tracking_T.back().inverse();
    for (TrackState& row : out) MoveToMapFrame(T_map_tracking, &row);
  }
  return out;
}

Pose2 Slammot::CurrentRobotPose() const {
  return impl_->robot_T.empty() ? Pose2() : impl_->robot_T.back();
}

}  // namespace bcm::estimation
