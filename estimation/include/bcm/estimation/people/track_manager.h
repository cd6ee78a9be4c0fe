// Data association and track management for people tracking: which
// detection belongs to which track, when a track is born, confirmed,
// coasts through an occlusion and dies. It sits between people detection
// (person_detection.h, in the robot base frame; ToMapFrame below moves a
// detection into the map frame) and an estimator of the people's states: the
// constant-velocity Kalman baseline (kalman_tracker.h) or the SLAMMOT
// smoother. The manager does not own any state estimate: at each step the
// estimator hands it the predicted position and covariance of every live
// track, and it returns decisions (matches, births, deaths) that the
// estimator applies. See docs/tracking.md.
//
//   TrackManager manager;
//   for (each step at time t) {
//     std::vector<TrackPrediction> predictions;  // one per manager.LiveTracks()
//     std::vector<MapDetection> detections;      // ToMapFrame(d, T_map_base, robot_cov)
//     AssociationResult r = manager.Step(t, predictions, detections);
//     // r.matches: update track id with detection index; r.births: start a
//     // state for the new id; r.deaths: drop these ids.
//   }
//
// Association at a step (global nearest neighbour, two-stage cascade):
//   cost(track, detection) = d^2 = (z - p)^T S^-1 (z - p), S = P_pred + R_det,
//   the squared Mahalanobis distance, allowed if d^2 <= gate_chi2 and
//   |z - p| <= max_gate_distance_m. Stage 1 assigns the confirmed tracks
//   (kConfirmed and kCoasting) to all detections by SolveAssignment (Hungarian,
//   within connected components of the gate graph), minimising the summed d^2
//   plus gate_chi2 per unmatched track (Assignment::kGateCost); stage 2
//   assigns the tentative tracks to the detections left over. So a confirmed
//   track is never out-bid by a tentative one, whatever their costs. Stage 3
//   (re-identification, if reacquire_gate_m > 0): the coasting tracks
//   against the detections still left, by Euclidean distance within
//   reacquire_gate_m, so that a person whose prediction drifted during an
//   occlusion gets their id back instead of a new track.
//
// Life cycle:
//   birth (unmatched detection, conf >= min_birth_confidence, not a camera
//   detection unless allowed, farther than birth_exclusion_m from every live
//   prediction and every birth of this step, fewer than max_tracks live)
//     -> kTentative -- confirm_hits hits within confirm_window_s --> kConfirmed
//        (evidence_confirm_hits hits if the track has person evidence: a
//        detection marked person_evidence, or AddPersonEvidence)
//   kTentative unseen for more than tentative_max_coast_s -> kDead
//   kConfirmed unmatched -> kCoasting; matched again -> kConfirmed (counted as
//   a reacquisition if it was unseen for >= reacquire_min_s)
//   kCoasting unseen for more than confirmed_max_coast_s -> kDead
#ifndef BCM_ESTIMATION_PEOPLE_TRACK_MANAGER_H_
#define BCM_ESTIMATION_PEOPLE_TRACK_MANAGER_H_

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "bcm/estimation/people/person_detection.h"
#include "bcm/estimation/pose2.h"

namespace bcm::estimation {

// A detection moved into the map frame by the caller, the robot pose
// estimate and its uncertainty folded into covariance_map (ToMapFrame).
struct MapDetection {
  PersonDetection detection;                                     // as detected, base frame
  Eigen::Vector2d p_map = Eigen::Vector2d::Zero();               // m, map frame
  Eigen::Matrix2d covariance_map = Eigen::Matrix2d::Identity();  // m^2, SPD
  // Evidence independent of the track's hits that this is a person (the
  // caller's: SLAMMOT sets it for a detection where the laser had seen
  // through before, i.e. someone arrived there, not structure seen anew).
  // A tentative track matched to or born from such a detection is
  // confirmed at Options::evidence_confirm_hits hits.
  bool person_evidence = false;
};

// A live track's predicted position at the step's time, from the caller's
// estimator. covariance_map: symmetric positive semidefinite (m^2).
struct TrackPrediction {
  int id = -1;
  Eigen::Vector2d p_map = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance_map = Eigen::Matrix2d::Zero();
};

enum class TrackStatus {
  kTentative,  // born, not yet confirmed
  kConfirmed,  // confirmed and matched at the last step
  kCoasting,   // confirmed, unmatched at the last step (occluded, missed)
  kDead,       // gone; reported once, at the step it died
};
std::string_view ToString(TrackStatus status);
// Throws InputError for a name that is not one of ToString's.
TrackStatus TrackStatusFromString(std::string_view name);

struct TrackInfo {
  int id = -1;
  TrackStatus status = TrackStatus::kTentative;
  double born_t = 0.0;       // s, the step of the birth
  double last_seen_t = 0.0;  // s, the last step it was matched (or born)
  int hits = 0;              // matched steps, the birth included
  int misses = 0;            // consecutive unmatched steps since last_seen_t
  bool ever_confirmed = false;
  double confirmed_t = 0.0;  // s, the step it was confirmed (if ever_confirmed)
  // Person evidence seen (a person_evidence detection, AddPersonEvidence).
  bool person_evidence = false;
};

struct AssociationResult {
  std::vector<std::pair<int, int>> matches;  // (track id, detection index)
  std::vector<double> match_d2;              // squared Mahalanobis distance of each match
  std::vector<std::pair<int, int>> births;   // (new track id, detection index)
  std::vector<int> deaths;                   // track ids that died at this step
  // Valid detections neither matched nor born (the reason is counted in
  // Summary: outside every gate and birth refused for confidence, camera
  // source, exclusion or max_tracks).
  std::vector<int> unmatched_detections;
  // Invalid detections, not used at all: (detection index, reason).
  std::vector<std::pair<int, std::string>> rejected_detections;
};

class TrackManager {
 public:
  struct Options {
    // Gate on the squared Mahalanobis distance (chi-square, 2 dof); the
    // default is the 99 % quantile. > 0.
    double gate_chi2 = 9.21;
    // The assignment's objective. kGateCost: the least summed d^2 of the
    // pairs plus gate_chi2 for every track left unmatched (the gate is the
    // cost of a miss), so a pair is made only where it lowers that total:
    // two pairs at d^2 = 8 lose to one at 0.5, and a track is not pushed onto
    // its neighbour's person so that the neighbour can take a far detection.
    // kMostPairs: as many pairs inside the gates as possible, then the least
    // summed d^2 (the rule before kGateCost). Measured on the crowd sequences
    // (docs/tracking.md): over 15 logs mean MOTA +0.0023, IDF1 +0.0042 for
    // kGateCost.
    enum class Assignment { kGateCost, kMostPairs };
    Assignment assignment = Assignment::kGateCost;
    // Euclidean cap on a match (m), so that a track coasting with a large
    // covariance does not reach across the room. > 0.
    double max_gate_distance_m = 1.5;
    // A tentative track is confirmed when it has confirm_hits hits within
    // the last confirm_window_s (the current step included). >= 1; >= 0 s.
    // 4 hits rather than 3: on uniform clutter 4 hits let through 8 to 20
    // times fewer false tracks (measured, docs/tracking.md) for a
    // confirmation one scan later at 10 Hz.
    int confirm_hits = 4;
    double confirm_window_s = 1.0;
    // A tentative track with person evidence (MapDetection::person_evidence
    // on one of its detections, or AddPersonEvidence) is confirmed at this
    // many hits within confirm_window_s: the evidence, not the hits, rules
    // out clutter. >= 1; confirm_hits or more turns it off. 2 (measured on
    // the crowd sequences, docs/slammot.md): at 1 (confirmed at birth) MOTA
    // was about the same and IDF1 0.015 lower (more duplicates confirmed),
    // at 3 both lower. Until such a track has confirm_hits hits in all, it
    // dies after tentative_max_coast_s unseen, as a tentative one would
    // (evidence speeds up the confirmation, not the persistence;
    // docs/tracking.md).
    int evidence_confirm_hits = 2;
    // A tentative track dies when unseen for more than this (s): at 10 Hz
    // one missed scan is tolerated. >= 0.
    double tentative_max_coast_s = 0.2;
    // A confirmed track dies when unseen for more than this (s): ids stay
    // stable over occlusions up to this long. >= tentative_max_coast_s.
    double confirmed_max_coast_s = 4.0;
    // A confirmed track matched again after at least this long unseen counts
    // as a reacquisition (an id switch avoided). > 0 s.
    double reacquire_min_s = 0.5;
    // Stage 3 of the association: a coasting track may take a detection no
    // other track took within this distance (m) of its prediction, whatever
    // the Mahalanobis gate says (a prediction that drifted through an
    // occlusion: without it the person gets a new id). >= 0; 0 = off: at
    // 2 m the crowd sequences' mean MOTA was 0.003 lower and IDF1 0.018
    // lower (docs/slammot.md; better on seq_hotel only).
    double reacquire_gate_m = 0.0;
    // Detections below this confidence never start a track. In [0, 1].
    double min_birth_confidence = 0.5;
    // No birth within this distance (m) of a live track's prediction or of
    // another birth at the same step (a second detection of one person). >= 0.
    double birth_exclusion_m = 0.5;
    // At most this many live tracks (tentative included); births beyond are
    // refused and counted (200 people is bad input that must not make an
    // unbounded graph). >= 1.
    int max_tracks = 100;
    // Camera detections (a bearing with a rough range) may match tracks but
    // start tracks only if allowed.
    bool allow_camera_births = false;
    // Detections are rejected (counted) if farther than this from the robot
    // in the base frame (m; > 0) or if their time is more than
    // max_detection_time_offset_s from the step's time (s; >= 0).
    double max_detection_range_m = 30.0;
    double max_detection_time_offset_s = 0.1;

    bool IsValid(std::string* why) const;
  };

  // Counts over all steps since construction.
  struct Summary {
    std::size_t steps = 0;
    std::size_t detections = 0;  // all detections passed in
    std::size_t births = 0;
    std::size_t confirmations = 0;
    // ... of which with fewer than confirm_hits hits, on person evidence.
    std::size_t evidence_confirmations = 0;
    std::size_t deaths = 0;            // deaths of confirmed tracks
    std::size_t tentative_deaths = 0;  // deaths of never-confirmed tracks (clutter)
    std::size_t matches = 0;
    std::size_t coasting_steps = 0;  // (confirmed track, step) pairs without a match
    // A confirmed track matched again after >= reacquire_min_s unseen.
    std::size_t reacquisitions = 0;
    // Valid detections neither matched nor born, and why no birth:
    std::size_t unmatched = 0;
    std::size_t refused_births_max_tracks = 0;
    std::size_t refused_births_low_confidence = 0;
    std::size_t refused_births_camera = 0;
    std::size_t refused_births_exclusion = 0;
    // Invalid detections, in total and by reason: "invalid_detection"
    // (ValidateDetection), "invalid_map_position", "invalid_map_covariance",
    // "out_of_range", "time_offset".
    std::size_t rejected_detections = 0;
    std::map<std::string, std::size_t> rejections_by_reason;
    std::size_t max_live_tracks = 0;  // the most live tracks after any step

    std::string BriefReport() const;
  };

  TrackManager();
  // Throws std::invalid_argument if the options are invalid.
  explicit TrackManager(const Options& options);

  // One step at time t. `predictions` must hold exactly the live tracks
  // (LiveTracks()), each once, with finite positions and finite symmetric
  // positive semidefinite covariances; t must be finite and not before the
  // previous step. Otherwise throws InputError naming the id (or t) before
  // any state changes. Invalid detections are not an error: they are
  // rejected, listed in the result and counted.
  AssociationResult Step(double t,
                         const std::vector<TrackPrediction>& predictions,
                         const std::vector<MapDetection>& detections);

  // Person evidence for live track `id` at time t (a camera skeleton
  // associated with it): the track is marked (TrackInfo::person_evidence),
  // and a tentative one with at least evidence_confirm_hits hits within
  // confirm_window_s of t is confirmed now (at t). Throws InputError, with
  // no change, if id is not a live track or t is not finite.
  void AddPersonEvidence(int id, double t);

  // The live (non-dead) tracks, by increasing id.
  std::vector<TrackInfo> LiveTracks() const;
  // A live track, or a track that died at the last step (status kDead);
  // nullopt for unknown ids and tracks that died earlier (forgotten, so that
  // memory stays bounded over long logs).
  std::optional<TrackInfo> Track(int id) const;
  const Summary& summary() const { return summary_; }
  const Options& options() const { return options_; }
  // The time of the last step (nullopt before the first).
  std::optional<double> last_t() const { return last_t_; }

 private:
  struct Record {
    TrackInfo info;
    std::vector<double> hit_times;  // within confirm_window_s of the last hit
  };
  // One step's association, built stage by stage (Step).
  struct StepAssociation {
    std::vector<const TrackPrediction*> prediction_of;  // the prediction of live_[k]
    std::vector<int> valid;                             // indices of the valid detections
    Eigen::MatrixXd cost;               // gated d^2 of live_[k] and valid[v], kForbidden outside
    std::vector<int> match_of_track;    // of live_[k]: an index into valid, or -1
    std::vector<char> detection_taken;  // of valid[v]
    std::vector<double> match_cost;     // d^2 of each live track's match
  };

  // The stages of Step, in order. Each live track's prediction, after the
  // checks of t and of the predictions (InputError, before any change).
  std::vector<const TrackPrediction*> CheckPredictions(
      double t, const std::vector<TrackPrediction>& predictions) const;
  // The indices of the valid detections; the others are listed in `result`
  // with their reason, and their reason's key for the Summary.
  std::vector<int> ValidDetections(
      double t,
      const std::vector<MapDetection>& detections,
      AssociationResult* result,
      std::vector<std::pair<int, std::string>>* rejected_reason_key) const;
  // a->cost: squared Mahalanobis distance, S = P_pred + R_det, within the gates.
  void GateCosts(const std::vector<MapDetection>& detections, StepAssociation* a) const;
  // Two-stage cascade: confirmed tracks first, then tentative ones.
  void AssignCascade(StepAssociation* a) const;
  // Coasting tracks against the detections left, Euclidean within
  // reacquire_gate_m; a->match_cost of every match.
  void Reacquire(const std::vector<MapDetection>& detections, StepAssociation* a) const;
  // Each live track matched, coasting or dead, into the copies of the
  // summary, the live tracks and the dead ones.
  void DecideLiveTracks(double t,
                        const std::vector<MapDetection>& detections,
                        const StepAssociation& a,
                        Summary* summary,
                        AssociationResult* result,
                        std::vector<Record>* next_live,
                        std::vector<TrackInfo>* died) const;
  // Births from the unmatched valid detections, most confident first;
  // returns the next free track id.
  int BirthTracks(double t,
                  const std::vector<TrackPrediction>& predictions,
                  const std::vector<MapDetection>& detections,
                  const StepAssociation& a,
                  Summary* summary,
                  AssociationResult* result,
                  std::vector<Record>* next_live) const;

  Options options_;
  Summary summary_;
  std::vector<Record> live_;  // by increasing id
  std::vector<TrackInfo> died_last_step_;
  std::optional<double> last_t_;
  int next_id_ = 1;
};

// A base-frame detection into the map frame given the robot pose estimate
// T_map_base and its 3x3 covariance over (x, y, theta), to first order:
//   p_map = R(theta) p_base + t,
//   covariance_map = R C_base R^T + J Sigma J^T,
//   J = d p_map / d(x, y, theta) = [I_2 | R(theta) (-p_base.y, p_base.x)^T].
// The detection is copied as is (an invalid one gives an invalid result that
// TrackManager::Step rejects and counts). Throws InputError if the pose is
// not finite or robot_covariance is not finite, symmetric, positive
// semidefinite.
MapDetection ToMapFrame(const PersonDetection& d,
                        const Pose2& T_map_base,
                        const Eigen::Matrix3d& robot_covariance);

}  // namespace bcm::estimation

#endif  // BCM_ESTIMATION_PEOPLE_TRACK_MANAGER_H_
