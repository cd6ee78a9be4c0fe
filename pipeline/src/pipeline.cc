#include "bcm/pipeline/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <sstream>
#include <stdexcept>

#include <Eigen/LU>

#include "bcm/core/error.h"
#include "bcm/core/format.h"
#include "bcm/estimation/slam/slam_map.h"

namespace bcm::pipeline {
namespace {

namespace cog = bcm::cognition;
namespace est = bcm::estimation;
namespace pol = bcm::policy;

enum Sensor { kOdometry = 0, kLaser = 1, kCamera = 2 };
// A track the camera has not seen for this long is forgotten by the
// behavior stage (its belief would restart anyway after max_gap_s).
constexpr double kForgetTrackS = 60.0;
const char* const kSensorNames[] = {"odometry", "scan", "camera frame"};

StageTime Now() {
  StageTime t;
  t.wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  t.cpu_s = ts.tv_sec + 1e-9 * ts.tv_nsec;
  return t;
}

// Adds the time since `start` to `total`.
void AddSince(const StageTime& start, StageTime* total) {
  const StageTime now = Now();
  total->wall_s += now.wall_s - start.wall_s;
  total->cpu_s += now.cpu_s - start.cpu_s;
}

// Every digit of a double (the shortest text that reads back the same).
std::string Num(double v) { return FormatNumber(v, 17); }

// The policy's raster: the cognitive map's area at the occupancy grid's
// resolution, all free.
pol::ObstacleMap EmptyObstacles(const cog::CognitiveMap::Options& map, double resolution_m) {
  const int w = std::max(1, static_cast<int>(std::ceil(map.width_m / resolution_m)));
  const int h = std::max(1, static_cast<int>(std::ceil(map.height_m / resolution_m)));
  return pol::ObstacleMap(w, h, resolution_m, {map.origin_x_m, map.origin_y_m});
}

bool Finite(const est::Pose2& T) {
  return std::isfinite(T.x()) && std::isfinite(T.y()) && std::isfinite(T.theta());
}

// A track's covariance as the map and the policy take it: symmetric,
// finite, positive definite; nullopt otherwise.
std::optional<Eigen::Matrix2d> UsableCovariance(const Eigen::Matrix2d& c) {
  const Eigen::Matrix2d s = 0.5 * (c + c.transpose());
  if (!s.allFinite() || !(s(0, 0) > 0) || !(s.determinant() > 0)) return std::nullopt;
  return s;
}

}  // namespace

bool Pipeline::Options::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  std::string w;
  if (!slammot.IsValid(&w)) return fail("slammot: " + w);
  if (slammot.static_map != est::Slammot::Options::StaticMap::kPoseGraph)
    return fail("slammot.static_map must be the pose graph (the static map the policy plans on)");
  if (!slammot.covariances)
    return fail(
        "slammot.covariances must be true (the map and the policy use the tracks' covariances)");
  if (!behavior.IsValid(&w)) return fail("behavior: " + w);
  if (!map.IsValid(&w)) return fail("map: " + w);
  if (!responses.IsValid(&w)) return fail("responses: " + w);
  if (!policy.IsValid(&w)) return fail("policy: " + w);
  if (!occupancy.IsValid(&w)) return fail("occupancy: " + w);
  if (image && !image->IsValid(&w)) return fail("image." + w);
  if (tour_path_m.size() < 2)
    return fail("tour_path_m has " + std::to_string(tour_path_m.size()) +
                " points: the policy needs at least 2");
  for (std::size_t i = 0; i < tour_path_m.size(); ++i) {
    if (!tour_path_m[i].allFinite())
      return fail("tour_path_m[" + std::to_string(i) + "] is not finite");
  }
  if (!std::isfinite(learn_until_s)) return fail("learn_until_s must be finite");
  const std::pair<const char*, double> positive[] = {
      {"decision_period_s", decision_period_s},
      {"obstacle_update_period_s", obstacle_update_period_s},
      {"seen_range_m", seen_range_m},
      {"body_fresh_s", body_fresh_s},
      {"seen_recent_s", seen_recent_s},
      {"relocalize_every_s", relocalize_every_s}};
  for (const auto& [name, v] : positive) {
    if (!(std::isfinite(v) && v > 0))
      return fail(std::string(name) + " = " + Num(v) + " must be finite and > 0");
  }
  if (!(std::isfinite(reorder_latency_s) && reorder_latency_s >= 0))
    return fail("reorder_latency_s = " + Num(reorder_latency_s) + " must be finite and >= 0");
  return true;
}

std::string Pipeline::Summary::BriefReport() const {
  std::ostringstream os;
  os << odometry << " odometry, " << scans << " scans, " << camera_frames << " camera frames; "
     << late << " late (refused), " << skipped << " skipped, " << no_return_infinite
     << " infinite ranges as no return; " << decision_steps << " decision steps, "
     << obstacle_updates << " obstacle updates, " << commands
     << " commands; map frame: " << map_frame;
  if (relocalizations_tried > 0) {
    os << "; " << relocalizations_tried << " relocalisations tried, " << relocalizations_refused
       << " refused";
    if (relocalized_s) os << ", relocalised at " << *relocalized_s << " s";
  }
  if (images + images_skipped_by_rate > 0)
    os << "; " << images << " images through the pose network, " << images_skipped_by_rate
       << " skipped by its rate";
  return os.str();
}

namespace {

const Pipeline::Options& Checked(const Pipeline::Options& o) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("Pipeline::Options: " + why);
  return o;
}

// The behavior stage's options: smoothing needs every window kept.
TrackBehaviors::Options BehaviorOptions(const Pipeline::Options& o) {
  TrackBehaviors::Options b = o.behavior;
  b.keep_history = b.keep_history || o.smooth_body_beliefs;
  return b;
}

}  // namespace

Pipeline::Pipeline(const est::LogHeader& sensors,
                   const Options& options,
                   const perception::BodyModel& body_model)
    : options_(Checked(options)),
      sensors_(sensors),
      behaviors_(body_model, BehaviorOptions(options)),
      map_(options.map),
      accumulators_(map_.cells_x(), map_.cells_y(), options.responses),
      obstacles_(EmptyObstacles(options.map, options.occupancy.resolution_m)) {
  if (!sensors.laser) throw InputError("Pipeline: the sensor set-up has no laser");
  policy_ = std::make_unique<pol::Policy>(obstacles_, options.tour_path_m, options.policy);
  StartSlammot(options.slammot.initial_pose);
  if (options.image) image_ = std::make_unique<ImageSkeletons>(*options.image);
  summary_.map_frame = options.slammot.initial_pose ? "the given initial pose at the first scan"
                                                    : "the first pose at the origin";
}

Pipeline::Pipeline(const est::LogHeader& sensors,
                   const Options& options,
                   const perception::BodyModel& body_model,
                   const std::string& state_dir)
    : Pipeline(sensors, options, body_model) {
  if (options.slammot.initial_pose) {
    throw InputError("Pipeline: started from the saved state in '" + state_dir +
                     "', options.slammot.initial_pose must be unset (the saved map fixes the "
                     "frame; the robot relocalises in it)");
  }
  slammot_.reset();
  LoadState(state_dir);
}

void Pipeline::StartSlammot(const std::optional<est::Pose2>& initial_pose) {
  est::Slammot::Options o = options_.slammot;
  o.initial_pose = initial_pose;
  slammot_ = std::make_unique<est::Slammot>(sensors_, o);
  if (relocalizer_ && options_.track_in_saved_map) slammot_->SetPriorMap(relocalizer_);
  if (sensors_.camera) {
    slammot_->SetBodyClassifier([this](int id, const perception::Skeleton2D& skeleton, double t) {
      return behaviors_.Push(id, skeleton, t);
    });
  }
}

Pipeline::~Pipeline() = default;

void Pipeline::SetHandLibrary(perception::HandBehaviorLibrary library) {
  if (library.num_recordings() == 0)
    throw InputError("Pipeline::SetHandLibrary: the library has no recording");
  if (!library.has_densities())
    throw InputError("Pipeline::SetHandLibrary: the library has no densities (SetDensities)");
  hand_library_ = std::move(library);
}

const est::Slammot& Pipeline::slammot() const {
  if (!slammot_) throw InputError("Pipeline::slammot: not localised in the saved map yet");
  return *slammot_;
}

est::Pose2 Pipeline::CurrentRobotPose() const {
  if (!slammot_) throw InputError("Pipeline::CurrentRobotPose: not localised in the saved map yet");
  return slammot_->CurrentRobotPose();
}

Pipeline::AddResult Pipeline::Refuse(const std::string& message) {
  if (!options_.lenient) throw InputError(message);
  if (summary_.skipped++ == 0) summary_.first_skip = message;
  return AddResult::kSkipped;
}

Pipeline::AddResult Pipeline::Enqueue(est::LogRecord record, int sensor, const std::string& what) {
  if (finished_) throw InputError("Pipeline: " + what + ": after Finish (the input has ended)");
  const double t = est::RecordTime(record);
  if (!std::isfinite(t)) return Refuse("Pipeline: " + what + ": time is not finite");
  if (t < last_s_[sensor]) {
    return Refuse("Pipeline: " + what + ": time " + Num(t) + " s goes back from the previous " +
                  kSensorNames[sensor] + " at " + Num(last_s_[sensor]) +
                  " s (one sensor's times must not decrease)");
  }
  if (t < released_s_) {
    // Older than what the buffer already released: using it would put the
    // estimate out of time order.
    ++summary_.late;
    last_s_[sensor] = t;
    return AddResult::kLate;
  }
  last_s_[sensor] = t;
  if (saved_map_time_s_ && newest_s_ == -1e300)  // the first record after a load
    map_time_offset_s_ = std::max(0.0, *saved_map_time_s_ - t);
  switch (sensor) {
    case kOdometry:
      ++summary_.odometry;
      break;
    case kLaser:
      ++summary_.scans;
      break;
    default:
      ++summary_.camera_frames;
      break;
  }
  const std::pair<double, int> key(t, sensor);
  buffer_.emplace_hint(buffer_.upper_bound(key), key, std::move(record));
  newest_s_ = std::max(newest_s_, t);
  Release(newest_s_ - options_.reorder_latency_s);
  return AddResult::kAccepted;
}

Pipeline::AddResult Pipeline::AddOdometry(const est::OdometryRecord& odometry) {
  const std::string what = "odometry at " + Num(odometry.t) + " s";
  if (!Finite(odometry.T_odom_base) || !std::isfinite(odometry.v_mps) ||
      !std::isfinite(odometry.omega_radps))
    return Refuse("Pipeline: " + what + ": pose or velocity is not finite");
  if (!est::WithinCoordinateLimit(odometry.T_odom_base.x(), odometry.T_odom_base.y()))
    return Refuse("Pipeline: " + what + ": T_odom_base (" + Num(odometry.T_odom_base.x()) + ", " +
                  Num(odometry.T_odom_base.y()) + ") m is beyond the coordinate limit of +-" +
                  Num(est::kMaxCoordinateM) + " m (kMaxCoordinateM)");
  const AddResult r = Enqueue(odometry, kOdometry, what);
  if (r == AddResult::kAccepted) have_odometry_ = true;
  return r;
}

void Pipeline::CheckScan(const est::LaserScan& scan, const std::string& where) const {
  const est::LaserSetup& laser = *sensors_.laser;
  if (static_cast<int>(scan.ranges_m.size()) != laser.num_beams) {
    throw InputError(where + ": " + std::to_string(scan.ranges_m.size()) +
                     " beams, the laser set-up has " + std::to_string(laser.num_beams));
  }
  const double tol = 1e-9;
  if (std::abs(scan.angle_min_rad - laser.angle_min_rad) > tol ||
      std::abs(scan.angle_increment_rad - laser.angle_increment_rad) > tol) {
    throw InputError(where + ": angle_min_rad " + Num(scan.angle_min_rad) +
                     " / angle_increment_rad " + Num(scan.angle_increment_rad) +
                     " differ from the laser set-up's " + Num(laser.angle_min_rad) + " / " +
                     Num(laser.angle_increment_rad));
  }
  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const double r = scan.ranges_m[i];
    if (std::isnan(r) || (r < 0 && !std::isinf(r))) {
      throw InputError(where + ": ranges_m[" + std::to_string(i) + "] = " + Num(r) +
                       " (a range is >= 0, or +inf / -inf for no return)");
    }
  }
}

Pipeline::AddResult Pipeline::AddScan(const est::LaserScan& scan) {
  const std::string what = "scan at " + Num(scan.t) + " s";
  est::ScanRecord record{scan};
  std::size_t infinite = 0;
  try {
    CheckScan(scan, "Pipeline: " + what);
    // ROS's convention (REP 117): +inf no return, -inf too close; both are
    // no return here (the library's: at or above range_max_m).
    for (double& r : record.scan.ranges_m) {
      if (std::isinf(r)) r = record.scan.range_max_m, ++infinite;
    }
    est::ValidateScan(record.scan, "Pipeline: " + what);
  } catch (const InputError& e) {
    return Refuse(e.what());
  }
  const AddResult r = Enqueue(std::move(record), kLaser, what);
  if (r == AddResult::kAccepted) summary_.no_return_infinite += infinite;
  return r;
}

Pipeline::AddResult Pipeline::AddCamera(const est::CameraRecord& frame) {
  const std::string what = "camera frame at " + Num(frame.t) + " s";
  if (!sensors_.camera) return Refuse("Pipeline: " + what + ": the sensor set-up has no camera");
  if (!have_odometry_)
    return Refuse("Pipeline: " + what + ": before any odometry (no robot pose to place it at)");
  return Enqueue(frame, kCamera, what);
}

Pipeline::AddResult Pipeline::AddImage(double t_s, const Image& image) {
  const std::string what = "image at " + Num(t_s) + " s";
  if (!image_) {
    return Refuse("Pipeline: " + what +
                  ": Options::image is unset (the pipeline was built without image input)");
  }
  if (!sensors_.camera) return Refuse("Pipeline: " + what + ": the sensor set-up has no camera");
  const est::CameraSetup& cam = *sensors_.camera;
  if (image.width() != cam.width_px || image.height() != cam.height_px) {
    return Refuse("Pipeline: " + what + ": " + std::to_string(image.width()) + " x " +
                  std::to_string(image.height()) + " pixels, the camera set-up's is " +
                  std::to_string(cam.width_px) + " x " + std::to_string(cam.height_px) +
                  " (LogHeader::camera width_px x height_px; an image must have that size)");
  }
  if (!have_odometry_)
    return Refuse("Pipeline: " + what + ": before any odometry (no robot pose to place it at)");
  // What Enqueue refuses or counts late, it does so without the network.
  if (finished_ || !std::isfinite(t_s) || t_s < last_s_[kCamera] || t_s < released_s_)
    return Enqueue(est::CameraRecord{t_s, {}}, kCamera, what);
  const StageTime start = Now();
  std::optional<est::CameraRecord> frame = image_->Process(t_s, image);
  AddSince(start, &summary_.pose);
  if (!frame) {
    ++summary_.images_skipped_by_rate;
    return AddResult::kSkippedByRate;
  }
  ++summary_.images;
  last_image_frame_ = frame;
  return Enqueue(std::move(*frame), kCamera, what);
}

Pipeline::AddResult Pipeline::Add(const est::LogRecord& record) {
  if (const auto* o = std::get_if<est::OdometryRecord>(&record)) return AddOdometry(*o);
  if (const auto* s = std::get_if<est::ScanRecord>(&record)) return AddScan(s->scan);
  if (const auto* c = std::get_if<est::CameraRecord>(&record)) return AddCamera(*c);
  throw InputError("Pipeline::Add: a ground-truth record at " + Num(est::RecordTime(record)) +
                   " s (the pipeline runs on sensor data only; skip it in the caller)");
}

void Pipeline::Flush() { Release(newest_s_); }

void Pipeline::Finish() {
  if (finished_) return;
  Flush();
  const StageTime start = Now();
  if (slammot_) slammot_->Finish();  // unset: a loaded state never relocalised
  AddSince(start, &summary_.slammot);
  finished_ = true;
}

void Pipeline::Release(double up_to_s) {
  while (!buffer_.empty() && buffer_.begin()->first.first <= up_to_s) {
    const auto node = buffer_.extract(buffer_.begin());
    released_s_ = node.key().first;
    Process(node.mapped());
  }
}

void Pipeline::Process(const est::LogRecord& record) {
  const StageTime start = Now();
  if (slammot_) {
    slammot_->Add(record);
  } else if (!TryRelocalize(record)) {
    ++summary_.records_before_localisation;
    AddSince(start, &summary_.slammot);
    return;
  }
  AddSince(start, &summary_.slammot);
  const auto* scan = std::get_if<est::ScanRecord>(&record);
  if (!scan) return;
  const double t = scan->scan.t;
  if (!decided_once_) {
    decided_once_ = true;
    next_decision_s_ = t + options_.decision_period_s;
    return;
  }
  if (t + 1e-9 < next_decision_s_) return;
  // Decision steps on the period's grid from the first scan, at the first
  // scan at or after each.
  next_decision_s_ +=
      options_.decision_period_s *
      std::max(1.0, std::floor((t + 1e-9 - next_decision_s_) / options_.decision_period_s) + 1.0);
  Decide(t);
}

void Pipeline::UpdateObstacles(double t_s) {
  if (!slammot_ || t_s - obstacles_built_s_ < options_.obstacle_update_period_s) return;
  const est::LaserSlamSummary& slam = slammot_->PoseGraphSummary();
  if (slam.keyframes == 0 ||
      (slam.keyframes == obstacles_keyframes_ && slam.solves == obstacles_solves_))
    return;
  const StageTime start = Now();
  const est::SlamMap m = StaticMap();
  std::vector<est::LaserScan> scans;
  std::vector<est::Pose2> poses;
  scans.reserve(m.keyframes.size());
  poses.reserve(m.keyframes.size());
  for (const est::SlamMapKeyframe& k : m.keyframes) {
    scans.push_back(k.scan);
    poses.push_back(k.T_world_scan);
  }
  est::OccupancyGrid grid(options_.occupancy);
  (void)grid.Build(scans, poses);
  pol::ObstacleMap raster = EmptyObstacles(options_.map, options_.occupancy.resolution_m);
  for (int iy = 0; iy < raster.height(); ++iy) {
    for (int ix = 0; ix < raster.width(); ++ix) {
      const est::CellState s = grid.StateAt(raster.CellCenter(ix, iy));
      if (s == est::CellState::kOccupied ||
          (s == est::CellState::kUnknown && options_.unknown_is_obstacle))
        raster.SetOccupied(ix, iy, true);
    }
  }
  obstacles_ = raster;
  policy_->SetStaticMap(std::move(raster));
  obstacles_built_s_ = t_s;
  obstacles_keyframes_ = slam.keyframes;
  obstacles_solves_ = slam.solves;
  ++summary_.obstacle_updates;
  AddSince(start, &summary_.obstacles);
}

void Pipeline::RecordSeenEmpty(double t,
                               const est::Pose2& T_map_robot,
                               const std::vector<Eigen::Vector2d>& tracks) {
  if (!sensors_.camera) return;
  // The camera's view: within seen_range_m and its horizontal field of view
  // (the wider side of the principal point), no track near.
  const est::CameraSetup& cam = *sensors_.camera;
  const double half_px = std::max(cam.cx_px + 0.5, cam.width_px - cam.cx_px - 0.5);
  const double cos_half_fov = std::cos(std::atan2(half_px, cam.fx_px));
  const est::Pose2 T_map_camera = T_map_robot * cam.T_base_camera;
  const Eigen::Vector2d axis(std::cos(T_map_camera.theta()), std::sin(T_map_camera.theta()));
  const double c = map_.options().cell_size_m;
  std::vector<cog::CellIndex> empty;
  for (int iy = 0; iy < map_.cells_y(); ++iy) {
    for (int ix = 0; ix < map_.cells_x(); ++ix) {
      const Eigen::Vector2d p = map_.CellCenter({ix, iy});
      const Eigen::Vector2d d = p - T_map_camera.translation();
      const double r = d.norm();
      if (r > options_.seen_range_m || d.dot(axis) < r * cos_half_fov) continue;
      bool near = false;
      for (const Eigen::Vector2d& q : tracks) near |= (q - p).norm() < 0.5 + c;
      if (!near) empty.push_back({ix, iy});
    }
  }
  (void)map_.RecordEmpty(empty, t + map_time_offset_s_);
}

void Pipeline::RunPolicy(std::vector<policy::TrackedPerson> people,
                         std::vector<policy::PersonJudgement> judgements,
                         Snapshot* snap) {
  const StageTime start = Now();
  pol::PolicyInput in;
  in.t_s = snap->t_s;
  in.T_map_robot = snap->T_map_robot;
  in.touring = touring_;
  in.people = std::move(people);
  in.judgements = std::move(judgements);
  in.events = snap->events;
  (void)policy_->Tick(in);
  snap->commands = policy_->TakeCommands();
  summary_.commands += snap->commands.size();
  AddSince(start, &summary_.policy);
}

void Pipeline::Decide(double t) {
  UpdateObstacles(t);
  const StageTime start = Now();
  Snapshot snap;
  snap.step = ++summary_.decision_steps;
  snap.t_s = t;
  snap.learning = t <= options_.learn_until_s;
  snap.T_map_robot = slammot_->CurrentRobotPose();

  // Tracks -> people and map intervals.
  std::vector<cog::PersonInterval> intervals;
  std::vector<std::size_t> interval_track;  // index into snap.tracks
  std::vector<bool> fresh;
  std::vector<pol::TrackedPerson> people;
  std::vector<Eigen::Vector2d> all_tracks;
  for (const est::TrackState& tr : slammot_->CurrentPeople()) {
    all_tracks.push_back(tr.p_map);
    TrackOutput out;
    out.id = tr.id;
    out.p_map = tr.p_map;
    out.v_map = tr.v_map;
    out.covariance_map = tr.covariance_map;
    const TrackBehaviors::Track* b = behaviors_.Find(tr.id);
    if (b) {
      out.seen_by_camera = t - b->last_seen_s <= options_.seen_recent_s;
      out.body_observed_s = b->classified_s;
      if (b->classified_s) out.body_belief = b->belief;
    }
    const std::optional<Eigen::Matrix2d> cov = UsableCovariance(tr.covariance_map);
    if (!cov) {
      ++summary_.tracks_invalid_covariance;
      snap.tracks.push_back(out);
      continue;
    }
    cog::PersonInterval in;
    in.t_s = t + map_time_offset_s_;
    in.p_map_person = tr.p_map;
    in.covariance_map = *cov;
    in.body_probabilities = out.body_belief;
    in.speed_mps = tr.v_map.norm();
    if (options_.behavior.hand_features)
      in.hand_features = behaviors_.HandInterval(tr.id, t, options_.body_fresh_s);
    out.hand_observed = in.hand_features.has_value();
    if (hand_library_ && in.hand_features) {
      const perception::HandBehaviorLibrary::Match m = hand_library_->Identify(*in.hand_features);
      if (m.computable) out.hand = TrackOutput::HandIdentification{m.behavior, m.score, m.same};
    }
    intervals.push_back(std::move(in));
    interval_track.push_back(snap.tracks.size());
    fresh.push_back(b && b->classified_s && t - *b->classified_s <= options_.body_fresh_s);
    pol::TrackedPerson p;
    p.id = tr.id;
    p.t_s = t;
    p.p_map = tr.p_map;
    p.covariance_map = *cov;
    p.v_map_mps = tr.v_map;
    p.body_probabilities = out.body_belief;
    p.seen_by_camera = out.seen_by_camera;
    people.push_back(p);
    snap.tracks.push_back(out);
  }

  std::vector<pol::PersonJudgement> judgements;
  if (snap.learning) {
    std::vector<cog::PersonInterval> observed;
    for (std::size_t i = 0; i < intervals.size(); ++i) {
      if (fresh[i]) observed.push_back(intervals[i]);
    }
    (void)map_.Record(observed);
    RecordSeenEmpty(t, snap.T_map_robot, all_tracks);
  } else {
    for (std::size_t i = 0; i < intervals.size(); ++i) {
      const auto cell = map_.CellAt(intervals[i].p_map_person);
      if (!cell) continue;
      // Pedestrians are not judged (as in the paper).
      if (intervals[i].speed_mps > map_.options().pedestrian_speed_mps) continue;
      const cog::CognitiveMap::Normality n = map_.Judge(intervals[i]);
      snap.tracks[interval_track[i]].judgement = n;
      judgements.push_back({people[i].id, *cell, n});
      if (n.decision == cog::Decision::kAbnormal) {
        if (auto e = accumulators_.Add(*cell, t, 1.0 - n.score))
          snap.events.push_back({people[i].id, *e});
      }
    }
  }
  AddSince(start, &summary_.cognitive_map);

  if (!snap.learning) RunPolicy(std::move(people), std::move(judgements), &snap);
  const std::vector<pol::LogEntry>& log = policy_->log();
  snap.log.assign(log.begin() + static_cast<std::ptrdiff_t>(policy_log_seen_), log.end());
  policy_log_seen_ = log.size();
  snap.policy_state = policy_->state();
  behaviors_.Forget(t, kForgetTrackS);
  snapshots_.push_back(std::move(snap));
}

std::map<int, std::vector<BodyBeliefStep>> Pipeline::SmoothedBodyBeliefs() const {
  if (!options_.smooth_body_beliefs)
    throw InputError(
        "Pipeline::SmoothedBodyBeliefs: Options::smooth_body_beliefs is false (the windows "
        "were not kept)");
  if (!finished_)
    throw InputError(
        "Pipeline::SmoothedBodyBeliefs: before Finish (a smoothed belief uses the later windows: "
        "call it after the input has ended)");
  return behaviors_.Smoothed();
}

std::vector<Snapshot> Pipeline::TakeSnapshots() {
  std::vector<Snapshot> out;
  out.swap(snapshots_);
  return out;
}

}  // namespace bcm::pipeline
