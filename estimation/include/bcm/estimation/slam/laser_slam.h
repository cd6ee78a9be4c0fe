// 2D laser SLAM over a log, batch or online: the front end (scan
// preprocessing, scan-to-submap matching for consecutive scans, loop-closure
// search in a radius around the current estimate verified by the matcher)
// feeding the pose graph back end (pose_graph.h), solved again whenever loops
// close and once at the end. It sits between the log readers (carmen_reader.h:
// scans with raw odometry) and the outputs (trajectory, map, evaluation).
//
// Input is deliberately only the ranges and the raw odometry of each scan:
// the reference pose of a CARMEN FLASER line never enters (it is the answer).
//
// Batch:
//   std::vector<SlamScan> input;
//   for (const CarmenScan& s : log.scans) input.push_back({s.scan, s.T_odom_base});
//   LaserSlamResult r = LaserSlam().Run(input);
//   // r.T_world_scan[i]: the pose of scan i; r.summary.BriefReport()
// Online (the batch Run is exactly this loop):
//   OnlineLaserSlam slam;
//   for (const SlamScan& s : input) {
//     const KeyframeUpdate u = slam.AddScan(s);  // solves when loops close
//     Pose2 now = slam.CurrentPose();
//   }
//   LaserSlamResult r = slam.Finish();  // the final full solve
//
// Keyframes are the nodes (Options::keyframe_*: a scan after 0.2 m or 0.2
// rad of travel; the sparse Radish logs have nearly every scan one); the
// scans between are tracked against the current submap, and a keyframe due
// where an older one is (Options::revisit_*) takes that one up again
// instead of adding a node, so a robot in a mapped room adds none.
// Constraints: odometry between consecutive keyframes (Options::odometry_*:
// a base sigma, plus a part growing with the motion, zero by default); the
// match of a keyframe against the submap of the last submap_scans keyframes
// the robot was at, when it scores at least min_match_score, with the
// information the matcher measured (its Laplace covariance, scaled and
// floored, Options::match_*; the fixed match_sigma_* when that Hessian is
// not positive definite); and loop closures: a keyframe against a submap
// around an older one within loop_search_radius_m of the current estimate,
// accepted if the match scores at least min_loop_score and the scan is not
// degenerate (Options::min_loop_normal_spread), under the robust loss of
// PoseGraph::Options; at most max_loop_matches_per_scan matched per scan,
// the rest deferred. A consecutive match scoring below recovery_below_score
// is searched again in a wide window (odometry that slipped); a step so
// recovered gets no odometry factor. Local anchors (Options::anchor_*): a
// keyframe also matched against the submaps ending anchor_gap, 2
// anchor_gap, ... keyframes back, added like loop closures. Without
// odometry (SlamScan::has_odometry) the guess is the constant velocity, and
// a keyframe is placed by a branch-and-bound search around it with an
// ambiguity check and a check of a placement by a peak against the free
// space of the keyframes around (Options::global_search_*).
//
// Measured with the defaults (docs/results/2026-12-25-one-map.md): Intel
// (intel_910_flaser_abs_time.log, 97 relations) 0.0204 m / 0.430 deg
// (GMapping reference 0.0360 m / 0.558 deg, raw odometry 3.25 m / 17.1
// deg), 870 keyframes of 910 scans, 5.8 s of CPU; a simulated 600 s, 10 Hz
// exhibition log 0.0081 m ATE at 76x real time (74 keyframes of 6001
// scans), on the 2-core machine.
#ifndef BCM_ESTIMATION_SLAM_LASER_SLAM_H_
#define BCM_ESTIMATION_SLAM_LASER_SLAM_H_

#include <cstddef>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "bcm/estimation/log/laser_scan.h"
#include "bcm/estimation/pose2.h"
#include "bcm/estimation/slam/occupancy_grid.h"
#include "bcm/estimation/slam/pose_graph.h"
#include "bcm/estimation/slam/relocalizer.h"
#include "bcm/estimation/slam/scan_matcher.h"
#include "bcm/estimation/slam/slam_map.h"

namespace bcm::estimation {

struct SlamScan {
  LaserScan scan;
  Pose2 T_odom_base;  // raw odometry at the scan
  // False: no odometry at this scan (T_odom_base is ignored); the motion
  // guess is then the constant velocity of the last tracked scans, searched
  // in the wider Options::no_odometry_window_*, with no odometry factor.
  bool has_odometry = true;
};

struct LaserSlamSummary {
  std::size_t scans = 0;
  std::size_t keyframes = 0;  // graph nodes (Options::keyframe_*)
  // Keyframes due but not added: the robot was at another keyframe and its
  // scan matched there (Options::revisit_*). The first revisit between two
  // keyframes adds a loop-closure constraint between them (counted in
  // revisit_constraints, not in loops_accepted; it counts toward
  // solve_every_loops), later ones between the same two add nothing, so
  // that the graph stops growing once the robot only drives where it was.
  std::size_t revisits = 0;
  std::size_t revisit_constraints = 0;
  std::size_t tracked = 0;                 // scans between keyframes matched to the submap
  std::size_t tracking_failed = 0;         // ... whose match failed: made keyframes instead
  std::size_t scans_without_odometry = 0;  // SlamScan::has_odometry false
  // Loop-closure candidates left for a later scan by the per-scan bound
  // (Options::max_loop_matches_per_scan, loop_time_budget_s), each counted
  // once, and those still waiting now (Finish matches them all).
  std::size_t loops_deferred = 0;
  std::size_t loops_pending = 0;
  std::size_t matches_accepted = 0;   // consecutive scan-to-submap matches used
  std::size_t matches_rejected = 0;   // ... below min_match_score (odometry only)
  std::size_t matches_recovered = 0;  // ... accepted from the wide recovery search
  // Laser only (Options::global_search_*): keyframes searched, and of
  // them those where the match near the guess stood (no peak scored clearly
  // better) and those placed by a peak of the search (with no rival, or the
  // nearest of ambiguous ones);
  std::size_t global_searches = 0, global_kept_local = 0, global_placed = 0;
  // those searched again on the wider submap (the first search's best had a
  // rival) and those still ambiguous there (the peak nearest the search's
  // centre taken); those where no pose reached min_match_score in the
  // search field (the match near the guess taken).
  std::size_t global_widened = 0, global_ambiguous = 0, global_no_peak = 0;
  // Placements by a peak that the free-space check moved to another
  // candidate (Options::global_search_verify_radius_m).
  std::size_t global_free_space_changed = 0;
  std::size_t loop_candidates = 0;  // candidates matched
  std::size_t loops_accepted = 0;
  std::size_t loops_rejected = 0;  // matched but below min_loop_score
  // ... of them scoring enough but degenerate (Options::min_loop_normal_spread).
  std::size_t loops_degenerate = 0;
  // Keyframes tracked in a saved map (OnlineLaserSlam::SetPriorMap) and
  // tied to it by a prior, and those whose match scored too low.
  std::size_t prior_map_matches = 0, prior_map_misses = 0;
  std::size_t anchors_accepted = 0;  // local anchor constraints (Options::anchor_gap)
  std::size_t anchors_rejected = 0;  // ... matched, below min_loop_score
  std::size_t solves = 0;
  PoseGraph::Summary final_solve;
  std::string BriefReport() const;
};

struct LaserSlamResult {
  std::vector<Pose2> T_world_scan;  // one per input scan; scan 0 at the origin
  // The input index of each keyframe (graph node), in node order.
  std::vector<std::size_t> keyframe_scans;
  LaserSlamSummary summary;
};

class LaserSlam {
 public:
  struct Options {
    ScanFilterOptions filter;
    // Consecutive matches: the matcher with a prior toward the odometry
    // (translation_delta_cost 0.3 / m^2), which decides the directions a
    // corridor leaves flat. Radish aces, sampled relations: 0.137 m without,
    // 0.084 m with (with the matcher's information below).
    ScanMatcher::Options matcher = [] {
      ScanMatcher::Options m;
      m.translation_delta_cost = 0.3;
      return m;
    }();
    // Loop closure matches: the same matcher with a wider window.
    double loop_search_window_m = 1.0;     // >= 0
    double loop_search_window_rad = 0.35;  // in [0, pi]
    // Keyframes: a scan becomes a graph node when, since the current
    // keyframe, the robot has moved at least keyframe_min_distance_m or
    // turned keyframe_min_angle_rad (by the motion guess), or
    // keyframe_max_interval_s has passed (0 = no time rule), or its tracking
    // match failed. A scan between keyframes is matched against the current
    // submap (prepared once per keyframe, ScanReference) in the window
    // tracking_window_*, with the matcher's prior, and is not a node: its
    // pose is the keyframe's times the match. 0 and 0, with
    // revisit_radius_m 0, make every scan a keyframe. All >= 0; the window angle in [0, pi].
    double keyframe_min_distance_m = 0.2;
    double keyframe_min_angle_rad = 0.2;
    double keyframe_max_interval_s = 0.0;
    double tracking_window_m = 0.15;
    double tracking_window_rad = 0.15;
    // Revisits: a keyframe due within revisit_radius_m (and
    // revisit_angle_rad of heading) of another keyframe is not added if its
    // scan, as matched in the current submap, also matches there (the local
    // anchors' window, at min_loop_score) and the match moves it at most
    // revisit_max_correction_* from where the estimate has it: that keyframe
    // becomes the current one, with its own neighbours as the submap, and
    // the relation between the two keyframes is added as a loop closure. A
    // robot driving through a mapped room then adds no nodes. Where the
    // estimate and the older keyframe disagree more, the difference is
    // drift, left to the loop search and the solve (a revisit would bake it
    // into the chain). Radius 0 = off; all >= 0, angles in [0, pi].
    double revisit_radius_m = 0.15;
    double revisit_angle_rad = 0.2;
    double revisit_max_correction_m = 0.05;
    double revisit_max_correction_rad = 0.03;
    // No odometry (SlamScan::has_odometry false): the window of a keyframe's
    // match around the constant-velocity guess (with the matcher's prior
    // toward it; tracked scans keep the tracking window). Wide, for sparse logs (the Radish ones
    // step 0.7-1 m and up to 60 degrees between scans: +-0.5 m / 0.5 rad lost seattle, 1.66 m
    // against 0.051 m at these values). >= 0, angle in [0, pi].
    double no_odometry_window_m = 1.5;
    double no_odometry_window_rad = M_PI;
    // The constant-velocity guess scales the last step to the time since
    // the last scan by at most this factor (>= 1): the Radish logs have gaps
    // of several scan periods that are no faster motion (at 1.5 every one of
    // the 9007 steps of the seven shared logs' references is within 2 m of
    // the guess in x and y; unbounded, 37 are not).
    double no_odometry_max_time_scale = 1.5;
    // Laser only, the global search per keyframe (on when
    // global_search_window_m > 0; it replaces the wide window above). The
    // keyframe is matched near the constant-velocity guess (the consecutive
    // matcher: its window and prior) and searched by branch and bound (the
    // relocaliser's, Cartographer's fast correlative matcher, on a
    // max-pyramid of the submap's likelihood field of cell and sigma
    // global_search_resolution_m) over the translations within
    // global_search_window_m of the guess and the headings within
    // global_search_window_rad of the last scan's (no turn: the turns of the
    // sparse logs between scans are no steady rate: none of the 9007 steps of
    // the seven shared logs' references turns more than 1.6 rad, 34 turn
    // more than 1.2 rad off the constant rate), for the global_search_peaks best poses at
    // least global_search_min_separation_m or _rad apart, each refined by the
    // matcher (window global_search_refine_window_*, no prior). The match
    // near the guess stands unless the best peak scores more than 1 /
    // global_search_ambiguity_ratio times it. The best peak is taken unless a
    // rival scores at least the ratio times it; then the search runs again on
    // the wider submap (global_search_wide_submap_scans: more of the place to
    // tell the peaks apart), and if still ambiguous, of the peaks within the
    // ratio, the one nearest the search's centre (in no_odometry_sigma_*
    // units) is taken; a placement by a peak is then checked against the
    // free space of the map around it (global_search_verify_radius_m). 8
    // peaks, not 4: the true pose of a scan turned into an unseen corner may
    // be none of the best 4 (Radish seattle, its scan 97). The
    // submaps: the local one (submap_scans) and the last
    // global_search_submap_scans (first search) or
    // global_search_wide_submap_scans (the wider) keyframes added. Counted in
    // LaserSlamSummary::global_*. Window >= 0 (0 = off) and in [0, pi];
    // resolution > 0; peaks >= 2; separation > 0 and in (0, pi]; ratio in
    // (0, 1]; refine window >= 0 and in [0, pi]; submaps >= 0.
    double global_search_window_m = 2.0;
    double global_search_window_rad = 1.6;
    double global_search_resolution_m = 0.1;
    int global_search_peaks = 8;
    double global_search_min_separation_m = 0.5;
    double global_search_min_separation_rad = 0.35;
    double global_search_ambiguity_ratio = 0.9;
    double global_search_refine_window_m = 0.2;
    double global_search_refine_window_rad = 0.1;
    int global_search_submap_scans = 0;
    int global_search_wide_submap_scans = 90;
    // A placement by a peak (not the match near the guess) is checked
    // against the free space (an occupancy grid of global_search_resolution_m
    // cells, rays up to filter.max_range_m) of the keyframes within this
    // radius of the search's centre, by distance: of the placement, the match
    // near the guess and every peak, the one whose score less the fraction
    // of its beams that cross a wall of that map and of its points that end
    // where the map's rays passed (the relocaliser's check) is highest is
    // taken, also among near-equal ones (with the ambiguity ratio as a margin
    // Radish intel lost: 0.207 m against 0.085). A corner turned into a place the
    // submap has not seen: the corridor's fits turned by 90 degrees score higher than the truth,
    // but see through the walls the robot has just passed. Counted in
    // LaserSlamSummary::global_free_space_changed. >= 0; 0 = off.
    double global_search_verify_radius_m = 10.0;
    // A keyframe with neither odometry nor an accepted match is tied to the
    // previous one by the guess with these standard deviations (m, rad), so
    // that the graph stays one piece. > 0.
    double no_odometry_sigma_m = 0.5;
    double no_odometry_sigma_rad = 0.5;
    // Keyframes in the local submap (the last ones the robot was at). >= 1.
    int submap_scans = 10;
    // Odometry constraint standard deviations: sigma = base + per unit of
    // motion, (m) + (m/m) * distance and (rad) + (rad/rad) * |rotation|. > 0 and >= 0.
    double odometry_sigma_m = 0.1;
    double odometry_sigma_rad = 0.05;
    double odometry_sigma_m_per_m = 0.0;
    double odometry_sigma_rad_per_rad = 0.0;
    // Scan-match and loop-closure information: if match_information_from_matcher,
    // the matcher's covariance times match_covariance_scale (>= 1: the Laplace
    // covariance is optimistic, the residuals are not independent), with each
    // direction's standard deviation at least min_match_sigma_m /
    // min_match_sigma_rad (> 0); otherwise the fixed sigmas below.
    bool match_information_from_matcher = true;
    double match_covariance_scale = 1.0;
    double min_match_sigma_m = 0.005;
    double min_match_sigma_rad = 0.001;
    // Fixed scan-match constraint standard deviations (m, rad). > 0.
    double match_sigma_m = 0.03;
    double match_sigma_rad = 0.01;
    // Fixed loop closure constraint standard deviations (m, rad). > 0.
    double loop_sigma_m = 0.05;
    double loop_sigma_rad = 0.02;
    // Match score (mean field value, [0, 1]) to accept a consecutive match.
    double min_match_score = 0.3;
    // A consecutive match scoring below recovery_below_score is searched
    // again with the wide window below (odometry that slipped: e.g. an
    // 80 degree heading jump in the Radish seattle log), and the better of
    // the two is kept. In [0, 1]; 0 = never.
    double recovery_below_score = 0.45;
    double recovery_window_m = 1.0;     // >= 0
    double recovery_window_rad = M_PI;  // in [0, pi]
    // The recovery result is used only if it scores at least this (in
    // [0, 1]): a wide search also finds the symmetric fits of corridors
    // (turned 90 or 180 degrees) at middling scores.
    double recovery_min_score = 0.6;
    // Score to accept a loop closure. In [0, 1].
    double min_loop_score = 0.55;
    // A loop closure (or revisit) of a scan whose surfaces are nearly all
    // parallel (a corridor: the match slides along it, and its Laplace
    // covariance does not say so, the field's ripple holds it) is
    // degenerate: rejected and counted. The measure is the spread of the
    // scan's surface normals, the smaller eigenvalue of their mean n n^T
    // (0: all parallel, 0.5: every direction). In [0, 0.5]; 0 = off.
    double min_loop_normal_spread = 0.05;
    // A loop candidate j is matched against the submap of keyframes j -
    // loop_submap_radius .. j + loop_submap_radius (none within
    // loop_min_index_gap of the scan). The laser sees 180 degrees: a place
    // passed before in the other direction was seen from its other side, and
    // a few keyframes of that pass cover too little of what the scan sees
    // for its true match to reach min_loop_score (Intel scans 735-752: no
    // loop closure, the stretch 0.1-0.2 m off the other passes; radius 2,
    // 5 keyframes, before). >= 0.
    int loop_submap_radius = 4;
    // Loop candidates: older scans at least loop_min_index_gap scans back,
    // within loop_search_radius_m of the current estimate (m). > 0, >= 1.
    double loop_search_radius_m = 2.0;
    int loop_min_index_gap = 30;
    // Search loops every loop_search_every scans, at most
    // max_loop_candidates per search (nearest first, one per stretch of
    // loop_min_index_gap scans). >= 1.
    int loop_search_every = 2;
    int max_loop_candidates = 3;
    // The per-scan bound of the loop search: candidates wait in a queue and
    // each scan (keyframe or not) matches at most max_loop_matches_per_scan
    // of them, oldest first, stopping early once loop_time_budget_s of wall
    // time has gone (0 = no time bound, the default: results then do not
    // depend on the machine); the rest wait for the next scan. >= 1, >= 0.
    int max_loop_matches_per_scan = 3;
    double loop_time_budget_s = 0.0;
    // Local anchors: every anchor_every-th scan i is also matched against
    // the submap of the anchor_submap_scans scans ending at j = i - k *
    // anchor_gap, for k = 1 .. anchors_per_scan (in j's frame, at the
    // current estimates; the consecutive matcher with its prior, guessing
    // the current T_j_i, in the window anchor_window_m / _rad); accepted at
    // min_loop_score and added like a loop closure (robust loss, the
    // matcher's information; not counted toward solve_every_loops). They
    // tie a scan to an older part of the local map, so that heading errors
    // of the consecutive chain, whose steps each see only the previous
    // submap, do not add up between loop closures. Radish, mean over the
    // five target logs and three prior weights (docs/slam.md): off 0.0676
    // m; gap 5 x 2 every 2nd scan 0.0659 (window 0.5 m / 0.35 rad) and
    // 0.0661 (0.3 m / 0.2 rad, less CPU); gap 4 x 3 every scan 0.0637, at
    // 2.4x the CPU of no anchors on Intel. anchor_gap >= 0 (0 = off), the
    // others >= 1; window >= 0 (m) and in [0, pi] (rad).
    int anchor_gap = 5;
    int anchors_per_scan = 2;
    int anchor_every = 2;
    int anchor_submap_scans = 10;
    double anchor_window_m = 0.3;
    double anchor_window_rad = 0.2;
    // Solve after this many new loop closures. >= 1.
    int solve_every_loops = 5;
    // Budget of each online solve, the one closing loops trigger (warm
    // started, so a few iterations suffice): wall time (s, > 0), iterations
    // (>= 1) and function tolerance (> 0). The final solve of Finish runs to
    // graph's max_iterations / function_tolerance / max_solver_time_s.
    double online_solve_budget_s = 1.0;
    int online_max_iterations = 20;
    double online_function_tolerance = 1e-6;
    // Localisation in a saved map while mapping (OnlineLaserSlam::
    // SetPriorMap): each new keyframe is tracked in the saved map
    // (Relocalizer::Track, the window prior_map_window_* around the
    // keyframe's estimate there) and, when the match scores at least
    // prior_map_min_score, tied to the pose found by a prior with the
    // standard deviations prior_map_sigma_* (counted toward
    // solve_every_loops, so the graph is solved onto the saved map as it is
    // by loop closures). The first keyframe's prior, at the pose the caller
    // gives (a relocalisation), has prior_map_initial_sigma_*, not the
    // gauge's 1e-3. Windows >= 0 (rad in [0, pi]); score in [0, 1]; sigmas > 0.
    double prior_map_window_m = 0.3;
    double prior_map_window_rad = 0.1;
    double prior_map_min_score = 0.6;
    double prior_map_sigma_m = 0.05;
    double prior_map_sigma_rad = 0.02;
    double prior_map_initial_sigma_m = 0.1;
    double prior_map_initial_sigma_rad = 0.05;
    // The back end; Cauchy on loop closures (on Intel: Huber 0.037 m /
    // 0.50 deg, Cauchy 0.032 m / 0.45 deg with 5-scan submaps).
    PoseGraph::Options graph = [] {
      PoseGraph::Options g;
      g.loop_closure_loss = RobustLoss::kCauchy;
      return g;
    }();

    bool IsValid(std::string* why) const;
  };

  LaserSlam();
  // Throws std::invalid_argument if the options are invalid.
  explicit LaserSlam(Options options);

  // Runs SLAM over the scans in order: OnlineLaserSlam::AddScan for each,
  // then Finish. Throws InputError (before any work) for an empty input, an
  // invalid scan (ValidateScan) or non-finite odometry, naming the scan index.
  // `progress`, if set, is called after each scan with (scans done, total)
  // (for a progress line in tools; the library never prints).
  using Progress = std::function<void(std::size_t done, std::size_t total)>;
  LaserSlamResult Run(const std::vector<SlamScan>& scans, const Progress& progress = {}) const;

  const Options& options() const { return options_; }

 private:
  Options options_;
};

// What one OnlineLaserSlam::AddScan did.
struct KeyframeUpdate {
  std::size_t index = 0;           // the scan's index (0, 1, ...)
  bool keyframe = false;           // the scan became a graph node
  bool revisit = false;            // a keyframe was due; an older one was taken instead
  std::size_t keyframe_index = 0;  // the node the scan's pose hangs on
  bool matched = false;            // its match (keyframe or tracking) was used
  bool recovered = false;          // ... from the wide recovery search
  double match_score = 0.0;        // its score (0 for the first scan)
  // The information of the scan-match constraint as added (zero if none).
  Eigen::Matrix3d match_information = Eigen::Matrix3d::Zero();
  std::size_t loop_candidates = 0;  // matched in this update
  std::size_t loops_accepted = 0;
  std::size_t loops_deferred = 0;  // left in the queue by the per-scan bound
  // Per candidate matched: the older keyframe and the match score.
  std::vector<std::pair<std::size_t, double>> loop_scores;
  bool solved = false;       // a graph solve ran (loops closed)
  PoseGraph::Summary solve;  // that solve, when solved
  Pose2 T_world_scan;        // the scan's pose after the update
  std::string BriefReport() const;
};

// Incremental laser SLAM: one keyframe at a time, the graph solved when
// enough loops have closed (within Options::online_solve_budget_s), the
// current pose and map available between scans. LaserSlam::Run is this
// class run to the end, so the two give the same result.
class OnlineLaserSlam {
 public:
  OnlineLaserSlam();
  // Throws std::invalid_argument if the options are invalid.
  explicit OnlineLaserSlam(LaserSlam::Options options);
  ~OnlineLaserSlam();
  OnlineLaserSlam(OnlineLaserSlam&&) noexcept;
  OnlineLaserSlam& operator=(OnlineLaserSlam&&) noexcept;
  OnlineLaserSlam(const OnlineLaserSlam&) = delete;
  OnlineLaserSlam& operator=(const OnlineLaserSlam&) = delete;

  // Adds the next scan with the raw odometry at it: matches it, searches
  // loops, solves when they close. Throws InputError, with nothing changed,
  // for an invalid scan (ValidateScan) or non-finite odometry.
  [[nodiscard]] KeyframeUpdate AddScan(const SlamScan& scan);

  // Maps in a saved map from now on (Options::prior_map_*): `map` is the
  // saved map's relocaliser, T_map_world where this graph's world (the
  // first scan's laser frame) lies in the saved map's frame. Before the
  // first scan only; InputError otherwise, or for a null map or a
  // non-finite pose. The poses stay in this graph's world.
  void SetPriorMap(std::shared_ptr<const Relocalizer> map, const Pose2& T_map_world);

  // Solves the whole graph (graph.max_solver_time_s) and returns every
  // pose with the summary. More scans may follow. Throws InputError if no
  // scan was added.
  LaserSlamResult Finish();

  std::size_t num_scans() const;
  std::size_t num_keyframes() const;
  // The latest scan's pose; throws InputError if no scan was added.
  Pose2 CurrentPose() const;
  // The map -> odom correction at the latest scan with odometry:
  // CurrentPose() * T_odom_laser^-1, so that map -> odom -> laser is the
  // estimate. Between solves it changes only by the scan matches; a solve
  // moves it at once (the odometry frame stays continuous, as ROS robots
  // expect). Throws InputError if no scan with odometry was added.
  Pose2 MapToOdom() const;
  // Every scan's current pose estimate, in order.
  const std::vector<Pose2>& poses() const;
  // The input index of each keyframe, in node order.
  const std::vector<std::size_t>& keyframe_scans() const;
  const LaserSlamSummary& summary() const;
  // Builds `grid` from the keyframe scans at their current poses
  // (OccupancyGrid::Build). Throws InputError if no scan was added.
  OccupancyGridSummary BuildMap(OccupancyGrid* grid) const;
  // The map as it stands, to save (SaveSlamMap) and localise in later
  // (Relocalizer): every keyframe's scan at its current pose, its submap
  // (keyframe index / submap_scans), every between constraint of the graph
  // as added, and `source`. Throws InputError if no scan was added, or if
  // the keyframe scans do not share one geometry (ValidateSlamMap).
  SlamMap ExportMap(const std::string& source) const;

  const LaserSlam::Options& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bcm::estimation

#endif  // BCM_ESTIMATION_SLAM_LASER_SLAM_H_
