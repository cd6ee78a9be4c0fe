// SLAMMOT over a log: the robot, the static map and every person around it
// estimated together (paper Eq. (14)). Per laser scan:
//
//   odometry since the last scan -> predicted robot pose
//   OnlineMapper::Localize       -> scan-to-map pose observation, static / dynamic beams
//   PeopleDetector on the dynamic returns -> person candidates (robot frame)
//   TrackManager (gating on the smoother's predictions, Hungarian) -> which track each is
//   SlammotSmoother: robot step (odometry factor), map pose factor, person
//     observations (robot-frame factors: people constrain the robot too),
//     motion factors (stationary mode for people who stand or sit still),
//     fixed-lag solve with marginalisation
//   OnlineMapper::Insert at the smoothed pose, beams on tracked people excluded,
//     so people never enter the static map
//   OnlineLaserSlam::AddScan (Options::static_map kPoseGraph, the default):
//     the same scan, people beams removed, into the keyframed pose graph of
//     the laser SLAM (laser_slam.h); the robot pose of the step is the pose
//     graph's, and the step's people are placed by it
//
// Two frames. People are tracked in the tracking frame: the voxel map of
// OnlineMapper and the fixed-lag smoother, continuous from scan to scan
// (like the odometry frame of a ROS robot) but without loop closure. The
// map frame is the pose graph's (kPoseGraph): loop closures correct it, and
// every output (robot_poses, tracks, CurrentPeople, CurrentRobotPose) is in
// it: a person's row at a step is the tracking frame's estimate moved by
// that step's map <- tracking correction, T_map_base(graph) *
// T_tracking_base^-1, so that its offset from the robot is the tracker's
// and its place follows the corrected robot. Online, the correction is the
// graph's at the step; batch, the graph's after its final solve. The robot
// trajectory is the laser SLAM's on static_scans() and the odometry: with
// track_people false (`bcm smooth --no-people`) on the raw scans, so
// `bcm slam`'s. With kVoxelMap the two frames are one (the robot of the
// smoother; no loop closure).
//
// Camera frames: each skeleton becomes a bearing (DetectFromSkeleton),
// associated with the nearest track in bearing; the body-behavior
// probabilities the caller's classifier gives for it are attached to that
// track's current step (optional: see SetBodyClassifier).
//
// Modes: kOnline reports each person's estimate at the step it is current
// (what the robot knows then); kBatch runs the same front end and
// association, then smooths the whole log in one problem (offline logs).
// The baseline tracker (per-person constant-velocity Kalman filter with the
// same association: kalman_tracker.h) runs on the same front end with
// Tracker::kKalman, for the comparison of docs/slammot.md.
//
//   Slammot slammot(reader.header(), {});
//   while (auto r = reader.Next()) slammot.Add(*r);
//   slammot.Finish();
//   evaluation::WriteTracksCsv("tracks.csv", slammot.tracks());  // bcm/evaluation/mot/track_csv.h
#ifndef BCM_ESTIMATION_SLAMMOT_SLAMMOT_H_
#define BCM_ESTIMATION_SLAMMOT_SLAMMOT_H_

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "bcm/estimation/log/log.h"
#include "bcm/estimation/people/dynamic_people_detector.h"
#include "bcm/estimation/people/kalman_tracker.h"
#include "bcm/estimation/people/people_detector.h"
#include "bcm/estimation/people/person_detection.h"
#include "bcm/estimation/people/track.h"
#include "bcm/estimation/people/track_manager.h"
#include "bcm/estimation/pose2.h"
#include "bcm/estimation/slam/laser_slam.h"
#include "bcm/estimation/slam/online_mapper.h"
#include "bcm/estimation/slammot/slammot_smoother.h"

namespace bcm::estimation {

class Slammot {
 public:
  struct Options {
    enum class Mode { kOnline, kBatch };
    enum class Tracker { kFactorGraph, kKalman };
    Mode mode = Mode::kOnline;
    Tracker tracker = Tracker::kFactorGraph;
    // The map frame of the outputs (see the top of this file): the pose
    // graph of the laser SLAM (loop closures, a map to save and
    // relocalise in), or the tracking frame's voxel map alone.
    enum class StaticMap { kPoseGraph, kVoxelMap };
    StaticMap static_map = StaticMap::kPoseGraph;
    // The pose graph (kPoseGraph): `bcm slam`'s options. Its input is each
    // scan with the beams on tracked people removed and the odometry at the
    // scan, in the laser frame.
    LaserSlam::Options slam;
    // The tracking frame's static map: scan-to-map localisation and the
    // static / dynamic split of the returns that finds people.
    OnlineMapper::Options mapper;
    // The leg detector, for scans that are not localised against the static
    // map or see too much unmapped structure, if leg_detector_fallback. Off by
    // default: without a map the leg detector takes structure (a poster on a
    // wall, a chair's legs) for people, and a false track that wanders at
    // start-up keeps its returns out of the map.
    PeopleDetector::Options detector;
    bool leg_detector_fallback = false;
    // People from the returns off the map, once the scan is localised.
    DynamicPeopleOptions dynamic;
    CameraDetectionOptions camera;
    TrackManager::Options tracking;
    SlammotSmoother::Options smoother;
    KalmanPeopleTracker::Options kalman;  // its `manager` is replaced by `tracking`
    // Odometry noise of a robot step: standard deviations proportional to the
    // distance and angle travelled, plus a floor (m/m, rad/rad, rad/m, m, rad). >= 0, floors > 0.
    double odometry_sigma_m_per_m = 0.05;
    double odometry_sigma_rad_per_rad = 0.05;
    double odometry_sigma_rad_per_m = 0.02;
    double odometry_floor_sigma_m = 0.005;
    double odometry_floor_sigma_rad = 0.002;
    // People: false runs SLAM only (the robot-ATE comparison "without people").
    bool track_people = true;
    // A person slower than this (m/s; >= 0) ...
    double stationary_speed_mps = 0.25;
    // ... for at least this long (s). >= 0.
    double stationary_after_s = 1.0;
    // Detections whose centre is within this distance of the static map are
    // dropped (counted): the map's structure seen from a new side, or beyond
    // the range it was mapped at. A person standing closer to a wall is not
    // tracked. (m) >= 0; 0 = off.
    double min_map_clearance_m = 0.3;
    // Beams ending within person_exclusion_radius_m of a track that has moved
    // at least walked_min_m since its birth (or appeared in seen-through
    // space, seen_free_min_scans) are kept out of the static map (m). >= 0 both.
    double walked_min_m = 0.5;
    double person_exclusion_radius_m = 0.4;
    // A track first detected where at least this many earlier scans saw
    // through (the laser passed the place, stopping short of its return by
    // person_exclusion_radius_m) is someone who arrived there, not structure
    // seen for the first time: its beams are kept out of the static map as
    // if it had walked, so people standing still stay tracked. >= 0; 0 = off.
    int seen_free_min_scans = 30;
    // A detection at such a place (seen through by seen_free_min_scans scans,
    // not hit since) is person evidence for the track manager
    // (MapDetection::person_evidence): a tentative track matched to it is
    // confirmed at tracking.evidence_confirm_hits hits instead of
    // tracking.confirm_hits. Someone walking into view arrives where the
    // laser saw through; structure first seen and a standing person's second,
    // split detection (hit by that person's beams) do not qualify. Applies to
    // the Kalman baseline too (the same front end). On the three crowd
    // sequences (online, docs/slammot.md) it cut the misses of each person's
    // first scans: MOTA 0.816 -> 0.851 and IDF1 0.778 -> 0.791 on average.
    bool arrival_evidence = true;
    // A camera skeleton associated with a live track (Camera frames, within
    // 1 m) is person evidence: a tentative track is confirmed
    // (TrackManager::AddPersonEvidence), and the track is known to be a person
    // for reporting as if it had walked (report_unproven_tracks). Confirmed
    // tracks take the skeletons first, tentative ones the rest. A small gain
    // beside arrival_evidence (zara01 MOTA +0.002, IDF1 +0.008; seq_eth and
    // seq_hotel unchanged): people in the camera's view mostly arrive in
    // seen-through space already.
    bool camera_person_evidence = true;
    // false: a confirmed track is reported only once it is known to be a
    // person (walked walked_min_m, or appeared in free space); before, it may
    // be structure seen for the first time. In batch mode its earlier steps
    // (tentative ones included) are then reported too.
    bool report_unproven_tracks = false;
    // The robot pose at the first scan, which fixes the map frame (unset: the
    // origin). `bcm smooth` sets it to the log's first ground-truth pose when
    // there is one, so that tracks compare with the simulator's truth.
    std::optional<Pose2> initial_pose;
    double initial_sigma_m = 0.01;
    double initial_sigma_rad = 0.005;
    // Marginal position covariance of each reported row (the smoother's window
    // covariance, the one its gating predictions use: once per step); false
    // writes zeros ("not computed").
    bool covariances = true;
    // The camera's clock may lag or lead the laser's by at most this (s); a
    // camera frame farther than this from the last scan is rejected and counted. >= 0.
    double max_camera_offset_s = 0.25;
    // A confirmed track missed by the detector for at most this long (s) is
    // still reported (online: its state at the step, predicted; batch: smoothed)
    // if its place is in the laser's open view (in range, not hidden behind a
    // nearer return): a scan or two without a detection. In [0,
    // tracking.confirmed_max_coast_s].
    double report_coasting_max_s = 0.3;
    // An observed step is reported only if the detection has at least this
    // many dynamic returns on the person (a person with one or two beams on
    // the legs, mostly hidden, is still tracked but not reported then; the
    // Kalman baseline follows the same rule). >= 1.
    int min_report_returns = 3;
    bool IsValid(std::string* why) const;
  };

  struct Summary {
    std::size_t odometry = 0, scans = 0, camera_frames = 0, ground_truth = 0;
    std::size_t scans_before_odometry = 0;    // skipped: no odometry yet (counted)
    std::size_t scans_dynamic_detection = 0;  // people from the off-map returns
    std::size_t scans_without_people = 0;     // not localised, or too much unmapped: no people
    std::size_t camera_rejected_clock = 0;    // frames too far from the last scan's time
    std::size_t skeletons = 0, skeletons_associated = 0, skeletons_unusable = 0;
    std::size_t detections = 0, detections_rejected = 0;
    std::size_t detections_near_map = 0;  // dropped: within min_map_clearance_m of the map
    std::size_t track_rows = 0;
    double wall_s = 0.0;          // time spent in Add / Finish
    std::vector<double> step_ms;  // wall time of each scan step (online part)
    OnlineMapper::Summary mapper;
    bool pose_graph = false;  // Options::static_map kPoseGraph: `slam` holds its summary
    LaserSlamSummary slam;
    TrackManager::Summary tracking;
    SlammotSmoother::Summary smoother;
    std::string BriefReport() const;
  };

  // What one scan step saw and decided (factor-graph tracker), for diagnosis
  // (SetStepObserver): the detections kept for association (map
  // frame), the tracks' predictions they were associated with, the
  // association's decisions and the live tracks after the step.
  struct StepReport {
    double t = 0.0;
    // The pose the detections were mapped with; the detections, predictions
    // and live tracks are in the tracking frame.
    Pose2 T_map_base;
    std::vector<MapDetection> detections;
    std::vector<TrackPrediction> predictions;  // of the live tracks before the step
    AssociationResult association;
    std::vector<TrackInfo> live;
  };

  // The body classifier hook: given a track id, its skeleton and the frame
  // time, the class probabilities of the window ending now, or nullopt
  // (window not full yet). Unset: no body behavior is attached.
  using BodyClassifier = std::function<std::optional<perception::BodyProbabilities>(
      int track_id, const perception::Skeleton2D& skeleton, double t)>;

  // InputError if the header has no laser set-up; std::invalid_argument for
  // invalid options.
  explicit Slammot(const LogHeader& header);
  Slammot(const LogHeader& header, const Options& options);
  ~Slammot();
  Slammot(const Slammot&) = delete;
  Slammot& operator=(const Slammot&) = delete;

  void SetBodyClassifier(BodyClassifier classifier);
  // Called at each scan step of the factor-graph tracker, right after the
  // association (not with Tracker::kKalman). Unset: nothing is reported.
  using StepObserver = std::function<void(const StepReport&)>;
  void SetStepObserver(StepObserver observer);

  // Records in log order (as LogReader gives them). A scan runs one step.
  void Add(const LogRecord& record);
  // Ends the log: online, the remaining window is reported; batch, the whole
  // log is smoothed. Further Add calls throw.
  void Finish();

  // Confirmed people, one row per (step, person observed at that step), in
  // the full tracks format (body probabilities 1/3 each where unknown), in
  // time order (online: as estimated at that step; batch: smoothed).
  const std::vector<TrackState>& tracks() const;
  // The robot pose at each scan (online: at that step; batch: smoothed).
  const std::vector<double>& robot_times() const;
  const std::vector<Pose2>& robot_poses() const;
  // The scans and their final poses, for the occupancy map (people beams
  // already removed: set to no return).
  const std::vector<LaserScan>& static_scans() const;
  // The tracking frame's voxel map.
  const OnlineMapper& mapper() const;
  // The pose graph's map (Options::static_map kPoseGraph), to save
  // (SaveSlamMap) and relocalise in (Relocalizer): OnlineLaserSlam::ExportMap
  // with the keyframe poses in the map frame of the outputs. After Finish,
  // as the final solve left it. Throws InputError with kVoxelMap or before
  // the first scan step.
  SlamMap ExportMap(const std::string& source) const;
  // Maps in a saved map (kPoseGraph; OnlineLaserSlam::SetPriorMap, the
  // pose graph's world placed by Options::initial_pose): the map frame is
  // then the saved map's and every new keyframe is tied to it where it
  // matches. Before the first scan step; InputError with kVoxelMap, after
  // it, or for a null map.
  void SetPriorMap(std::shared_ptr<const Relocalizer> map);
  // The pose graph's summary as of the last step (kPoseGraph): keyframes,
  // solves, loops so far (summary().slam holds it only after Finish).
  // Throws InputError with kVoxelMap.
  const LaserSlamSummary& PoseGraphSummary() const;
  const Summary& summary() const;
  // Live people now (online use: the tour guide), map frame.
  std::vector<TrackState> CurrentPeople() const;
  Pose2 CurrentRobotPose() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bcm::estimation

#endif  // BCM_ESTIMATION_SLAMMOT_SLAMMOT_H_
