// The library's front door: one online pipeline from time-stamped sensor
// data to robot commands.
//
//   odometry, laser scans, camera skeletons (Add*, any thread order within
//   the reorder latency), or camera images through the pose network
//   (AddImage, Options::image: image_skeletons.h, at most max_rate_hz)
//     -> reorder buffer (time order, at equal times odometry, then scans,
//        then camera frames; later than the latency: refused, counted)
//     -> SLAMMOT (estimation/slammot: the robot on the laser SLAM's pose
//        graph, the people as factor-graph tracks), with behavior as part of
//        each track (track_behavior.h: the GRU-DHN's windows through a
//        discrete Bayes filter, the LMA hand features)
//     -> every decision_period_s: the static occupancy map (the pose graph's
//        keyframes ray-cast), the cognitive map (learning: record; use:
//        judge, response accumulators), the policy planning on that map and
//        the tracked people only
//     -> a Snapshot per decision step (TakeSnapshots): robot pose, tracks
//        with their behavior and judgement, the policy's commands and log.
//
//   bcm::pipeline::Pipeline::Options o;
//   o.map.origin_x_m = 0; o.map.width_m = 20; ...      // the cognitive map's area
//   o.tour_path_m = {{1, 1}, {8, 1}, {8, 5}};
//   bcm::pipeline::Pipeline p(header, o, body_model);  // header: the sensor set-up
//   p.AddOdometry(odom); p.AddScan(scan); p.AddCamera(frame);
//   for (const auto& s : p.TakeSnapshots())
//     for (const auto& c : s.commands) robot.Execute(c);
//
// The map frame: Options::slammot.initial_pose (the robot's pose at the
// first scan) or, unset, the first pose is the origin; or, started from a
// saved state, the saved map's. Summary::map_frame says which. The static
// map and every output are in that frame.
//
// Persistence. SaveState(DIR) writes the lasting state: DIR/static_map.bcmslam
// (the pose graph's keyframes, with the loaded map's before them),
// DIR/cognitive_map.bcmmap, the learnt hand library when one is set
// (SetHandLibrary, or loaded with the state: DIR/hand_library.bcmlib) and,
// last, DIR/state.txt, which names them (a save interrupted before it is
// not a saved state; each file is written atomically under a name stamped
// with the save's counts, so an earlier save in DIR stays whole until the
// new one replaces it). The constructor with a state folder loads it: the
// cognitive map learnt then applies now, the hand library is the saved one
// (none if the state has none; a later SetHandLibrary replaces it; a
// damaged library file is a ParseError naming it, and nothing is loaded),
// and the robot, with no initial pose, relocalises in the saved static map
// (estimation/slam/relocalizer.h: a global search, refused when it is not
// sure) before anything else runs:
// until then scans are tried every relocalize_every_s, camera frames are
// counted and not used, no snapshot is made and localised() is false.
// The first relocalised scan starts SLAMMOT at that pose, the latest
// odometry before it first; from then on each new keyframe of its pose
// graph is tracked in the saved map and tied to it where it matches
// (Options::track_in_saved_map). The cognitive map keeps its own time: the
// sensor time, or, when the first record is older than the saved map (a
// clock that restarted, as a simulator's), shifted to start right after it. The static obstacles
// are then the saved map's keyframes and the new ones.
//
// Smoothing (batch). Online, a track's body belief at a window uses the
// windows up to it (the Bayes filter). Over a recorded log, with
// Options::smooth_body_beliefs, the pipeline keeps every classified window
// (time, gap, network output, filtered belief; 72 bytes each) and,
// after Finish, SmoothedBodyBeliefs() runs the forward-backward smoother
// of the same model over each track (the same transition, evidence and
// restarts at gaps). The snapshots are not changed: they were made online.
// Forgotten tracks keep their windows; nothing is freed before the
// pipeline is destroyed.
//
// Planning on the estimate only. The policy's obstacles are the cells the
// occupancy grid of the pose graph's keyframes calls occupied, rasterised
// over the cognitive map's area, and the tracked people (policy.h). Cells
// no ray has seen are free unless Options::unknown_is_obstacle (the ROS
// costmap's default, track_unknown_space false, likewise plans through
// unknown space; a robot that must not enter what it has not seen sets
// it). Outside the area nothing is traversable. The obstacles are rebuilt
// at most every obstacle_update_period_s, and only when the graph gained a
// keyframe or was solved again.
//
// Threading: not thread-safe. Every call on one Pipeline from one thread at
// a time (a robot's sensor callbacks post to one queue, or lock one mutex
// around the calls); the reorder buffer is about sensor clocks, not
// threads. Const accessors may run concurrently with each other only.
//
// Bad input (InputError naming the input, the field, the value and the
// rule; the pipeline unchanged): a time that is not finite or goes
// backwards within one sensor; a scan whose beam count or angles differ
// from the set-up's, or with a NaN or negative range (+inf and -inf are
// no return, ROS's REP 117, counted); a non-finite odometry pose; a camera
// frame without a camera in the set-up, or before any odometry. With
// Options::lenient such a record is skipped and counted instead
// (Summary::skipped, with the first message kept).
#ifndef BCM_PIPELINE_PIPELINE_H_
#define BCM_PIPELINE_PIPELINE_H_

#include <cstddef>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "bcm/cognition/cognitive_map.h"
#include "bcm/cognition/response_accumulator.h"
#include "bcm/estimation/log/log.h"
#include "bcm/estimation/slam/occupancy_grid.h"
#include "bcm/estimation/slam/relocalizer.h"
#include "bcm/estimation/slam/slam_map.h"
#include "bcm/estimation/slammot/slammot.h"
#include "bcm/perception/body/body_network.h"
#include "bcm/perception/hand/hand_behavior_library.h"
#include "bcm/pipeline/image_skeletons.h"
#include "bcm/pipeline/track_behavior.h"
#include "bcm/policy/obstacle_map.h"
#include "bcm/policy/policy.h"

namespace bcm::pipeline {

// One track after a decision step, map frame.
struct TrackOutput {
  int id = 0;
  Eigen::Vector2d p_map = Eigen::Vector2d::Zero();
  Eigen::Vector2d v_map = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance_map = Eigen::Matrix2d::Zero();
  // A skeleton was associated with the track within Options::seen_recent_s.
  bool seen_by_camera = false;
  // The Bayes filter's belief over stand / sit / pick up (uniform while no
  // window was classified), and the time of its latest window.
  perception::BodyProbabilities body_belief{1.0 / 3, 1.0 / 3, 1.0 / 3};
  std::optional<double> body_observed_s;
  // The LMA features of the track's latest 1 s interval, when the camera
  // covered it (hand stage on).
  bool hand_observed = false;
  // That interval against the learnt hand library (SetHandLibrary): the best
  // learnt behavior, its fused similarity (Sugeno integral) and whether it
  // counts as the same (HandBehaviorLibrary::Options::same_threshold);
  // unset without a library or an interval, or when no recording could be
  // compared. A behavior below the threshold is "unknown".
  struct HandIdentification {
    std::string behavior;
    double similarity = 0.0;
    bool same = false;
  };
  std::optional<HandIdentification> hand;
  // The cognitive map's judgement (use phase, the person not walking, inside
  // the map).
  std::optional<cognition::CognitiveMap::Normality> judgement;
};

struct Snapshot {
  std::size_t step = 0;  // decision steps so far, this one included
  double t_s = 0.0;
  bool learning = false;
  estimation::Pose2 T_map_robot;
  std::vector<TrackOutput> tracks;
  std::vector<policy::Command> commands;    // issued at this step
  std::vector<policy::LogEntry> log;        // the policy's log entries of this step
  std::vector<policy::PersonEvent> events;  // response accumulators that fired
  policy::PolicyState policy_state = policy::PolicyState::kIdle;
};

// Time spent per stage (this thread's CPU time and wall time, s).
struct StageTime {
  double wall_s = 0.0;
  double cpu_s = 0.0;
};

class Pipeline {
 public:
  struct Options {
    estimation::Slammot::Options slammot;  // static_map must be kPoseGraph
    TrackBehaviors::Options behavior;
    cognition::CognitiveMap::Options map;  // its area is also the policy's
    cognition::ResponseAccumulators::Options responses;
    policy::Policy::Options policy;
    std::vector<Eigen::Vector2d> tour_path_m;  // >= 2 finite points, map frame
    // Learning phase: the map records the decision steps at times <=
    // learn_until_s; later ones are judged and the policy acts.
    double learn_until_s = 0.0;
    double decision_period_s = 1.0;  // finite, > 0
    // Records are held this long (sensor time) to be put in time order
    // across sensors. Finite, >= 0.
    double reorder_latency_s = 0.1;
    // The policy's static obstacles (see the header comment).
    estimation::OccupancyGrid::Options occupancy;
    bool unknown_is_obstacle = false;
    double obstacle_update_period_s = 5.0;  // finite, > 0
    // Seen but empty while learning: the cells within seen_range_m of the
    // camera and within its horizontal field of view, no track near (the
    // camera that says where people are says where nobody is). > 0.
    double seen_range_m = 5.0;
    // Learning records a person's step only if a window of theirs was
    // classified this recently (the behavior observed, not carried over).
    double body_fresh_s = 1.0;   // > 0
    double seen_recent_s = 1.0;  // TrackOutput::seen_by_camera; > 0
    // Bad records skipped and counted instead of thrown.
    bool lenient = false;
    // Started from a saved state: a global relocalisation is tried on a
    // scan at most this often (s of scan time) until one succeeds. > 0.
    double relocalize_every_s = 0.5;
    // Relocalised: every new keyframe of the pose graph is tracked in the
    // saved map and tied to it where it matches (Slammot::SetPriorMap,
    // LaserSlam::Options::prior_map_*), so that the robot stays in the saved
    // frame instead of drifting as a new map would. False: the saved map
    // places the start only.
    bool track_in_saved_map = true;
    // Batch (a recorded log): keep every track's body windows so that
    // SmoothedBodyBeliefs() can give, after Finish, each window's belief
    // from the whole track (see the header comment). Memory grows with the
    // windows (72 bytes each, for the pipeline's life).
    bool smooth_body_beliefs = false;
    // Camera images in (AddImage): the pose network, its decoder and rate.
    // Unset: no image input (camera frames come as skeletons, AddCamera).
    std::optional<ImageSkeletons::Options> image;
    bool IsValid(std::string* why) const;
  };

  struct Summary {
    std::size_t odometry = 0, scans = 0, camera_frames = 0;  // accepted
    std::size_t late = 0;     // older than the reorder buffer's last released record: refused
    std::size_t skipped = 0;  // bad records skipped (Options::lenient)
    std::string first_skip;   // the first skipped record's message
    std::size_t no_return_infinite = 0;  // +inf / -inf ranges read as no return
    std::size_t decision_steps = 0;
    std::size_t obstacle_updates = 0;
    std::size_t tracks_invalid_covariance = 0;  // track-steps kept from the map and policy
    std::size_t commands = 0;
    std::string
        map_frame;  // "the first pose at the origin", "the given initial pose", "the saved map's"
    // Started from a saved state: relocalisations tried and refused, the
    // scan time of the one that succeeded and its verified score, and the
    // records that came before it (not used).
    std::size_t relocalizations_tried = 0, relocalizations_refused = 0;
    std::optional<double> relocalized_s;
    double relocalization_score = 0.0;
    std::string last_refusal;  // the latest relocaliser refusal's reason
    std::size_t records_before_localisation = 0;
    StageTime slammot, cognitive_map, obstacles, policy;
    // AddImage: images run through the pose network (their frames then
    // count as camera_frames or late), images skipped by the rate limit, and
    // the network's and the decoder's time.
    std::size_t images = 0, images_skipped_by_rate = 0;
    StageTime pose;
    std::string BriefReport() const;
  };

  // `sensors`: the laser (required) and camera set-up. Throws InputError
  // for a set-up without a laser or a body model of other classes
  // (CheckBodyModelClasses), std::invalid_argument for invalid options.
  Pipeline(const estimation::LogHeader& sensors,
           const Options& options,
           const perception::BodyModel& body_model);
  // Started from the state SaveState wrote to `state_dir` (see the header
  // comment). InputError when the folder holds no complete saved state, the
  // saved map's laser differs from the set-up's, or the saved cognitive
  // map's area or cells differ from options.map's (naming both);
  // ParseError for a damaged file. options.slammot.initial_pose must be
  // unset (the saved map fixes the frame).
  Pipeline(const estimation::LogHeader& sensors,
           const Options& options,
           const perception::BodyModel& body_model,
           const std::string& state_dir);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  enum class AddResult { kAccepted, kLate, kSkipped, kSkippedByRate };
  AddResult AddOdometry(const estimation::OdometryRecord& odometry);
  AddResult AddScan(const estimation::LaserScan& scan);
  AddResult AddCamera(const estimation::CameraRecord& frame);
  // A camera image (8-bit RGB, the camera set-up's width_px x height_px)
  // at sensor time t_s: the pose network and the decoder (Options::image)
  // make it a camera frame, which then goes the way of AddCamera. An image
  // within 1 / max_rate_hz of the last one processed is not run
  // (kSkippedByRate, counted); one that AddCamera would refuse or count
  // late is refused or counted before the network runs. InputError (or a
  // counted skip with lenient) without Options::image, without a camera in
  // the set-up, for an image of another size, before any odometry.
  AddResult AddImage(double t_s, const Image& image);
  // The camera frame the latest processed image became (its people in the
  // image's pixels), as handed to the reorder buffer.
  const std::optional<estimation::CameraRecord>& last_image_frame() const {
    return last_image_frame_;
  }
  // Any record: ground truth is refused (InputError: the pipeline runs on
  // sensors only).
  AddResult Add(const estimation::LogRecord& record);
  // Processes everything still buffered (a pause; more input may follow).
  void Flush();
  // The end of the input (a recorded log): Flush, then SLAMMOT's final
  // solve (Slammot::Finish; its summary complete). Later Add* calls throw
  // InputError.
  void Finish();

  // With Options::smooth_body_beliefs, after Finish: per track id (every
  // track with a window classified, forgotten ones too), each window's
  // time, filtered belief (as the snapshots had it) and smoothed belief
  // (SmoothBodyBeliefs, track_behavior.h). InputError without the option
  // or before Finish.
  std::map<int, std::vector<BodyBeliefStep>> SmoothedBodyBeliefs() const;

  // The snapshots of the decision steps since the last call, oldest first.
  std::vector<Snapshot> TakeSnapshots();
  // The robot's pose now (map frame), between decision steps too.
  // InputError before the robot is localised.
  estimation::Pose2 CurrentRobotPose() const;
  // False only while a pipeline started from a saved state has not yet
  // relocalised.
  bool localised() const { return slammot_ != nullptr; }
  // Writes the lasting state to `dir` (created if missing); see the header
  // comment. InputError before the first scan step; IoError when a file
  // cannot be written.
  void SaveState(const std::string& dir) const;
  // The static map now: the loaded map's keyframes (a saved state), then
  // the pose graph's, in the map frame. InputError before the first scan
  // step.
  estimation::SlamMap StaticMap() const;
  // The learnt hand behaviors each track's intervals are identified
  // against (TrackOutput::hand). InputError (nothing changed) for a library
  // without recordings or densities.
  void SetHandLibrary(perception::HandBehaviorLibrary library);
  // The library set or loaded with a saved state; nullopt without one.
  const std::optional<perception::HandBehaviorLibrary>& hand_library() const {
    return hand_library_;
  }
  // Tells the policy whether the robot follows its tour (default true).
  void SetTouring(bool touring) { touring_ = touring; }

  const Options& options() const { return options_; }
  const Summary& summary() const { return summary_; }
  // InputError before the robot is localised.
  const estimation::Slammot& slammot() const;
  const TrackBehaviors& behaviors() const { return behaviors_; }
  const cognition::CognitiveMap& cognitive_map() const { return map_; }
  const policy::Policy& policy() const { return *policy_; }
  const policy::ObstacleMap& obstacles() const { return obstacles_; }

 private:
  struct Buffered;
  void Release(double up_to_s);
  void Process(const estimation::LogRecord& record);
  void StartSlammot(const std::optional<estimation::Pose2>& initial_pose);
  // Before localisation (a loaded state): true when `record` started SLAMMOT.
  bool TryRelocalize(const estimation::LogRecord& record);
  void LoadState(const std::string& dir);
  void Decide(double t_s);
  void UpdateObstacles(double t_s);
  void RunPolicy(std::vector<policy::TrackedPerson> people,
                 std::vector<policy::PersonJudgement> judgements,
                 Snapshot* snap);
  void RecordSeenEmpty(double t,
                       const estimation::Pose2& T_map_robot,
                       const std::vector<Eigen::Vector2d>& tracks);
  void CheckScan(const estimation::LaserScan& scan, const std::string& where) const;
  AddResult Enqueue(estimation::LogRecord record, int sensor, const std::string& what);
  AddResult Refuse(const std::string& message);

  Options options_;
  estimation::LogHeader sensors_;
  std::unique_ptr<estimation::Slammot> slammot_;
  TrackBehaviors behaviors_;
  cognition::CognitiveMap map_;
  cognition::ResponseAccumulators accumulators_;
  policy::ObstacleMap obstacles_;
  std::optional<perception::HandBehaviorLibrary> hand_library_;
  std::optional<estimation::SlamMap> loaded_map_;  // a saved state's static map
  std::shared_ptr<const estimation::Relocalizer> relocalizer_;
  std::optional<estimation::OdometryRecord> last_odometry_;  // before localisation
  double last_relocalize_s_ = -1e300;
  // The cognitive map's time is the sensor time plus this: 0, or for a
  // loaded map newer than the first record (a clock that restarted), the
  // difference, so that the map's time never goes back.
  double map_time_offset_s_ = 0.0;
  std::optional<double> saved_map_time_s_;  // a loaded state's saved_at_s
  std::unique_ptr<policy::Policy> policy_;
  bool touring_ = true;
  // Reorder buffer: by time, then sensor (odometry, scan, camera), then
  // arrival.
  std::multimap<std::pair<double, int>, estimation::LogRecord> buffer_;
  double newest_s_ = -1e300;
  double released_s_ = -1e300;
  double last_s_[3] = {-1e300, -1e300, -1e300};  // per sensor: odometry, laser, camera
  bool have_odometry_ = false;
  bool finished_ = false;
  double next_decision_s_ = 0.0;
  bool decided_once_ = false;
  double obstacles_built_s_ = -1e300;
  std::size_t obstacles_keyframes_ = 0, obstacles_solves_ = 0;
  std::size_t policy_log_seen_ = 0;
  std::vector<Snapshot> snapshots_;
  Summary summary_;
  std::unique_ptr<ImageSkeletons> image_;  // Options::image set
  std::optional<estimation::CameraRecord> last_image_frame_;
};

}  // namespace bcm::pipeline

#endif  // BCM_PIPELINE_PIPELINE_H_
