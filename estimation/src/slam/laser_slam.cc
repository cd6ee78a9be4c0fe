#include "bcm/estimation/slam/laser_slam.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <Eigen/Eigenvalues>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"

#include "slam/branch_and_bound.h"
#include "slam/correlative_search.h"
#include "slam/free_space_check.h"

namespace bcm::estimation {

std::string LaserSlamSummary::BriefReport() const {
  std::ostringstream out;
  out << scans << " scans, " << keyframes << " keyframes (" << revisits << " revisits with "
      << revisit_constraints << " constraints, " << tracked << " tracked, " << tracking_failed
      << " tracking failures, " << scans_without_odometry << " without odometry); keyframe matches "
      << matches_accepted << " accepted (" << matches_recovered << " by the recovery search), "
      << matches_rejected << " rejected; global search " << global_searches << " ("
      << global_kept_local << " kept the match near the guess, " << global_placed
      << " placed by a peak, " << global_widened << " widened, " << global_ambiguous
      << " ambiguous, " << global_no_peak << " without a peak, " << global_free_space_changed
      << " moved by the free-space check); loop closures " << loops_accepted << " accepted, "
      << loops_rejected << " rejected (" << loops_degenerate << " degenerate) of "
      << loop_candidates << " candidates, " << loops_deferred << " deferrals, " << loops_pending
      << " pending; local anchors " << anchors_accepted << " accepted, " << anchors_rejected
      << " rejected; ";
  if (prior_map_matches + prior_map_misses > 0) {
    out << "in the saved map " << prior_map_matches << " keyframes tied, " << prior_map_misses
        << " not matched; ";
  }
  out << solves << " solves; final " << final_solve.BriefReport();
  return out.str();
}

std::string KeyframeUpdate::BriefReport() const {
  std::ostringstream out;
  out << "scan " << index << ": "
      << (keyframe ? "keyframe" : (revisit ? "revisit of keyframe" : "tracked on keyframe")) << " "
      << keyframe_index << ", " << (matched ? "matched" : "unmatched") << " (score " << match_score
      << (recovered ? ", recovered" : "") << "), loops " << loops_accepted << " of "
      << loop_candidates << " candidates, " << loops_deferred << " deferred";
  for (const auto& [j, score] : loop_scores) out << " [" << j << ": " << score << "]";
  if (solved) out << ", solved: " << solve.BriefReport();
  return out.str();
}

bool LaserSlam::Options::IsValid(std::string* why) const {
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  // One message for a pair of sigmas, both finite and > 0.
  auto positive_pair = [&](OptionCheck& check, const char* a, double va, const char* b, double vb) {
    check.Rule(positive(va) && positive(vb),
               a,
               va,
               std::string("and ") + b + " " + FormatNumber(vb) + " must be finite and > 0");
  };
  OptionCheck check(why);
  check.Nested(filter, "filter.").Nested(matcher, "matcher.").Nested(graph, "graph.");
  check.NonNegative("loop_search_window_m", loop_search_window_m);
  check.InRange("loop_search_window_rad", loop_search_window_rad, 0.0, M_PI, "[0, pi]");
  check.NonNegative("keyframe_min_distance_m", keyframe_min_distance_m);
  check.NonNegative("keyframe_min_angle_rad", keyframe_min_angle_rad);
  check.NonNegative("keyframe_max_interval_s", keyframe_max_interval_s);
  check.NonNegative("tracking_window_m", tracking_window_m);
  check.InRange("tracking_window_rad", tracking_window_rad, 0.0, M_PI, "[0, pi]");
  check.NonNegative("revisit_radius_m", revisit_radius_m);
  check.InRange("revisit_angle_rad", revisit_angle_rad, 0.0, M_PI, "[0, pi]");
  check.NonNegative("revisit_max_correction_m", revisit_max_correction_m);
  check.InRange("revisit_max_correction_rad", revisit_max_correction_rad, 0.0, M_PI, "[0, pi]");
  check.NonNegative("no_odometry_window_m", no_odometry_window_m);
  positive_pair(check,
                "no_odometry_sigma_m",
                no_odometry_sigma_m,
                "no_odometry_sigma_rad",
                no_odometry_sigma_rad);
  check.InRange("no_odometry_window_rad", no_odometry_window_rad, 0.0, M_PI, "[0, pi]");
  check.AtLeast("submap_scans", submap_scans, 1);
  check.NonNegative("global_search_window_m", global_search_window_m);
  check.InRange("global_search_window_rad", global_search_window_rad, 0.0, M_PI, "[0, pi]");
  check.Rule(no_odometry_max_time_scale >= 1.0 && std::isfinite(no_odometry_max_time_scale),
             "no_odometry_max_time_scale",
             no_odometry_max_time_scale,
             "must be finite and >= 1");
  check.Positive("global_search_resolution_m", global_search_resolution_m);
  check.AtLeast("global_search_peaks", global_search_peaks, 2);
  check.Positive("global_search_min_separation_m", global_search_min_separation_m);
  check.InLeftOpenRange(
      "global_search_min_separation_rad", global_search_min_separation_rad, 0.0, M_PI, "(0, pi]");
  check.InLeftOpenRange(
      "global_search_ambiguity_ratio", global_search_ambiguity_ratio, 0.0, 1.0, "(0, 1]");
  check.NonNegative("global_search_refine_window_m", global_search_refine_window_m);
  check.InRange(
      "global_search_refine_window_rad", global_search_refine_window_rad, 0.0, M_PI, "[0, pi]");
  check.AtLeast("global_search_submap_scans", global_search_submap_scans, 0);
  check.AtLeast("global_search_wide_submap_scans", global_search_wide_submap_scans, 0);
  check.NonNegative("global_search_verify_radius_m", global_search_verify_radius_m);
  positive_pair(
      check, "odometry_sigma_m", odometry_sigma_m, "odometry_sigma_rad", odometry_sigma_rad);
  check.NonNegative("odometry_sigma_m_per_m", odometry_sigma_m_per_m);
  check.NonNegative("odometry_sigma_rad_per_rad", odometry_sigma_rad_per_rad);
  check.Rule(match_covariance_scale >= 1.0 && std::isfinite(match_covariance_scale),
             "match_covariance_scale",
             match_covariance_scale,
             "must be finite and >= 1");
  positive_pair(
      check, "min_match_sigma_m", min_match_sigma_m, "min_match_sigma_rad", min_match_sigma_rad);
  positive_pair(check, "match_sigma_m", match_sigma_m, "match_sigma_rad", match_sigma_rad);
  positive_pair(check, "loop_sigma_m", loop_sigma_m, "loop_sigma_rad", loop_sigma_rad);
  check.InRange("min_match_score", min_match_score, 0.0, 1.0, "[0, 1]");
  check.InRange("recovery_below_score", recovery_below_score, 0.0, 1.0, "[0, 1]");
  check.InRange("recovery_min_score", recovery_min_score, 0.0, 1.0, "[0, 1]");
  check.NonNegative("recovery_window_m", recovery_window_m);
  check.InRange("recovery_window_rad", recovery_window_rad, 0.0, M_PI, "[0, pi]");
  check.InRange("min_loop_score", min_loop_score, 0.0, 1.0, "[0, 1]");
  check.InRange("min_loop_normal_spread", min_loop_normal_spread, 0.0, 0.5, "[0, 0.5]");
  check.AtLeast("loop_submap_radius", loop_submap_radius, 0);
  check.Positive("loop_search_radius_m", loop_search_radius_m);
  check.AtLeast("loop_min_index_gap", loop_min_index_gap, 1);
  check.AtLeast("loop_search_every", loop_search_every, 1);
  check.AtLeast("max_loop_candidates", max_loop_candidates, 1);
  check.AtLeast("max_loop_matches_per_scan", max_loop_matches_per_scan, 1);
  check.NonNegative("loop_time_budget_s", loop_time_budget_s);
  check.AtLeast("anchor_gap", anchor_gap, 0);
  check.NonNegative("anchor_window_m", anchor_window_m);
  check.InRange("anchor_window_rad", anchor_window_rad, 0.0, M_PI, "[0, pi]");
  check.AtLeast("anchor_every", anchor_every, 1);
  check.AtLeast("anchors_per_scan", anchors_per_scan, 1);
  check.AtLeast("anchor_submap_scans", anchor_submap_scans, 1);
  check.NonNegative("prior_map_window_m", prior_map_window_m);
  check.InRange("prior_map_window_rad", prior_map_window_rad, 0.0, M_PI, "[0, pi]");
  check.InRange("prior_map_min_score", prior_map_min_score, 0.0, 1.0, "[0, 1]");
  positive_pair(
      check, "prior_map_sigma_m", prior_map_sigma_m, "prior_map_sigma_rad", prior_map_sigma_rad);
  positive_pair(check,
                "prior_map_initial_sigma_m",
                prior_map_initial_sigma_m,
                "prior_map_initial_sigma_rad",
                prior_map_initial_sigma_rad);
  check.AtLeast("solve_every_loops", solve_every_loops, 1);
  check.Positive("online_solve_budget_s", online_solve_budget_s);
  check.AtLeast("online_max_iterations", online_max_iterations, 1);
  check.Positive("online_function_tolerance", online_function_tolerance);
  return check.ok();
}

LaserSlam::LaserSlam() : LaserSlam(Options()) {}

LaserSlam::LaserSlam(Options options) : options_(std::move(options)) {
  ThrowIfInvalid<std::invalid_argument>(options_, "LaserSlam::Options: ");
}

namespace {

// The end of each beam the free-space check does not test for an occupied
// cell (a beam that grazes a wall runs along its cells before it ends on
// it): the relocaliser's default (Relocalizer::Options::free_space_margin_m).
constexpr double kFreeSpaceMarginM = 0.4;

Eigen::Matrix3d Information(double sigma_m, double sigma_rad) {
  return Eigen::Vector3d(
             1.0 / (sigma_m * sigma_m), 1.0 / (sigma_m * sigma_m), 1.0 / (sigma_rad * sigma_rad))
      .asDiagonal();
}

void CheckScan(const SlamScan& scan, const std::string& where) {
  ValidateScan(scan.scan, where);
  if (!scan.T_odom_base.IsFinite()) throw InputError(where + ": odometry is not finite");
}

}  // namespace

// One keyframe (graph node): its scan, the scan's preprocessed points and
// their normal spread.
struct Keyframe {
  LaserScan scan;
  std::vector<Eigen::Vector2d> points;
  double normal_spread = 0.0;  // NormalSpread(points)
};

// How evenly the surface normals of a scan point in the plane: the smaller
// eigenvalue of the mean of n n^T over the points whose neighbours (the two
// before and after, within 0.3 m) lie on a line, n that line's normal. 0:
// every surface parallel (a corridor: a match slides along it), 0.5: normals
// in all directions. 0 when fewer than 10 points have a line.
double NormalSpread(const std::vector<Eigen::Vector2d>& points) {
  constexpr int kHalf = 2;
  constexpr double kReach = 0.3;
  Eigen::Matrix2d sum = Eigen::Matrix2d::Zero();
  int lines = 0;
  const int n = static_cast<int>(points.size());
  for (int i = kHalf; i + kHalf < n; ++i) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    bool near = true;
    for (int k = i - kHalf; k <= i + kHalf; ++k) {
      near = near && (points[k] - points[i]).norm() <= kReach;
      mean += points[k];
    }
    if (!near) continue;
    mean /= 2 * kHalf + 1;
    Eigen::Matrix2d c = Eigen::Matrix2d::Zero();
    for (int k = i - kHalf; k <= i + kHalf; ++k) {
      c += (points[k] - mean) * (points[k] - mean).transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(c);
    if (eig.eigenvalues()(0) > 0.1 * eig.eigenvalues()(1)) continue;  // not a line
    const Eigen::Vector2d normal = eig.eigenvectors().col(0);
    sum += normal * normal.transpose();
    ++lines;
  }
  if (lines < 10) return 0.0;
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(sum / lines).eigenvalues()(0);
}

// A between constraint of the graph, as added.
struct Constraint {
  std::size_t from = 0, to = 0;
  Pose2 T_from_to;
  Eigen::Matrix3d information;
  ConstraintKind kind = ConstraintKind::kOdometry;
};

// A loop-closure candidate waiting for its match: keyframe `from` (older)
// and keyframe `to` (the one whose search found it).
struct LoopCandidate {
  std::size_t from = 0, to = 0;
  bool deferred = false;  // left for a later scan at least once
};

struct OnlineLaserSlam::Impl {
  LaserSlam::Options options;
  ScanMatcher matcher;
  ScanMatcher loop_matcher;
  ScanMatcher recovery_matcher;
  ScanMatcher anchor_matcher;
  ScanMatcher tracking_matcher;
  ScanMatcher no_odometry_matcher;
  ScanMatcher global_refine_matcher;
  PoseGraph graph;
  std::vector<Keyframe> keyframes;
  std::vector<Pose2> T_world_kf;  // per keyframe
  std::vector<std::size_t> keyframe_scans;
  // Per scan: the keyframe its pose hangs on and its pose there.
  std::vector<std::size_t> scan_keyframe;
  std::vector<Pose2> T_kf_scan;
  std::vector<Pose2> T_world_scan;  // per scan, T_world_kf * T_kf_scan
  LaserSlamSummary summary;
  int loops_since_solve = 0;
  std::deque<LoopCandidate> loop_queue;
  std::set<std::pair<std::size_t, std::size_t>> revisit_pairs;  // (lower, higher)
  std::vector<Constraint> constraints;  // every between constraint, in order
  // A saved map the keyframes are tracked in (SetPriorMap), and where this
  // graph's world lies in its frame.
  std::shared_ptr<const Relocalizer> prior_map;
  Pose2 T_map_world;

  // The tracking state: the current keyframe, the last scan's pose in it,
  // and the keyframes of the local submap (the last ones visited, in order).
  std::size_t current = 0;
  std::deque<std::size_t> recent;
  ScanReference reference;  // the submap of `recent` in `current`'s frame
  bool reference_valid = false;
  // Where odometry factors start: the pose in `current` of the scan at
  // which the robot became attached to it, and the odometry there.
  Pose2 T_kf_odometry_start;
  Pose2 odometry_start;
  bool odometry_start_valid = false;
  // The last scan: time, odometry, and the last step (for the
  // constant-velocity guess).
  double last_t = 0.0;
  Pose2 last_odometry;
  bool last_has_odometry = false;
  Pose2 last_step;
  double last_step_dt = 0.0;
  bool any_odometry = false;
  Pose2 latest_T_odom_scan;  // odometry of the latest scan that had it
  std::size_t latest_odometry_scan = 0;

  static ScanMatcher::Options Widened(ScanMatcher::Options o, double window_m, double window_rad) {
    o.search_window_m = window_m;
    o.search_window_rad = window_rad;
    // The guess of a loop closure or a recovery is not to be trusted.
    o.translation_delta_cost = 0.0;
    o.rotation_delta_cost = 0.0;
    return o;
  }
  // The consecutive matcher's prior in another window.
  static ScanMatcher::Options Windowed(ScanMatcher::Options o, double window_m, double window_rad) {
    o.search_window_m = window_m;
    o.search_window_rad = window_rad;
    return o;
  }

  explicit Impl(LaserSlam::Options o)
      : options(std::move(o)),
        matcher(options.matcher),
        loop_matcher(
            Widened(options.matcher, options.loop_search_window_m, options.loop_search_window_rad)),
        recovery_matcher(
            Widened(options.matcher, options.recovery_window_m, options.recovery_window_rad)),
        // The guess of an anchor is the chain it is to correct, over a few
        // scans: good to a few cm and degrees, so a narrow window suffices.
        anchor_matcher(
            Windowed(options.matcher, options.anchor_window_m, options.anchor_window_rad)),
        tracking_matcher(
            Windowed(options.matcher, options.tracking_window_m, options.tracking_window_rad)),
        no_odometry_matcher(Windowed(
            options.matcher, options.no_odometry_window_m, options.no_odometry_window_rad)),
        global_refine_matcher(Widened(options.matcher,
                                      options.global_search_refine_window_m,
                                      options.global_search_refine_window_rad)),
        graph(options.graph) {}

  // A between constraint into the graph, and into the record a saved map
  // keeps.
  void AddConstraint(std::size_t from,
                     std::size_t to,
                     const Pose2& T_from_to,
                     const Eigen::Matrix3d& information,
                     ConstraintKind kind) {
    graph.AddBetween(from, to, T_from_to, information, kind);
    constraints.push_back({from, to, T_from_to, information, kind});
  }

  Eigen::Matrix3d OdometryInformation(const Pose2& odometry) const {
    const LaserSlam::Options& o = options;
    return Information(
        o.odometry_sigma_m + o.odometry_sigma_m_per_m * odometry.translation().norm(),
        o.odometry_sigma_rad + o.odometry_sigma_rad_per_rad * std::abs(odometry.theta()));
  }

  // The information of a relative-pose constraint from a match of T_ref_scan:
  // the matcher's covariance (of T_ref_scan's x, y, theta in the reference
  // frame) moved into the chart of the between residual, whose translation
  // error is in the frame of the measured scan pose (se2_ceres.h): with
  // A = diag(R_z^T, 1), Cov_e = A Cov A^T.
  Eigen::Matrix3d MatchInformation(const ScanMatchSummary& m,
                                   double fixed_sigma_m,
                                   double fixed_sigma_rad) const {
    const LaserSlam::Options& o = options;
    if (!o.match_information_from_matcher || !m.covariance_from_hessian) {
      return Information(fixed_sigma_m, fixed_sigma_rad);
    }
    Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
    A.topLeftCorner<2, 2>() = m.T_ref_scan.rotation().transpose();
    // In whitened units of the floor, so that the floor is isotropic.
    const Eigen::Vector3d floor(o.min_match_sigma_m, o.min_match_sigma_m, o.min_match_sigma_rad);
    const Eigen::Matrix3d W = floor.cwiseInverse().asDiagonal();
    const Eigen::Matrix3d c = W * (o.match_covariance_scale * A * m.covariance * A.transpose()) * W;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (c + c.transpose()));
    const Eigen::Vector3d lambda = eig.eigenvalues().cwiseMax(1.0);
    const Eigen::Matrix3d V = eig.eigenvectors();
    const Eigen::Matrix3d info_w = V * lambda.cwiseInverse().asDiagonal() * V.transpose();
    const Eigen::Matrix3d info = W * info_w * W;
    return 0.5 * (info + info.transpose());
  }

  // A loop-type match of a scan whose normal spread is `spread`: accepted
  // at min_loop_score unless the scan is degenerate (NormalSpread below
  // min_loop_normal_spread: it fixes the pose in one direction only).
  bool LoopAccepted(const ScanMatchSummary& m, double spread) {
    const LaserSlam::Options& o = options;
    if (!m.ok || m.score < o.min_loop_score) return false;
    if (spread < o.min_loop_normal_spread) {
      ++summary.loops_degenerate;
      return false;
    }
    return true;
  }

  void RefreshScanPoses() {
    for (std::size_t k = 0; k < T_world_scan.size(); ++k) {
      T_world_scan[k] = T_world_kf[scan_keyframe[k]] * T_kf_scan[k];
    }
  }

  void Solve(const PoseGraph::SolveBudget& budget, PoseGraph::Summary* out) {
    *out = graph.Solve(budget);
    summary.final_solve = *out;
    ++summary.solves;
    for (std::size_t k = 0; k < T_world_kf.size(); ++k) T_world_kf[k] = graph.pose(k);
    RefreshScanPoses();
    reference_valid = false;  // the submap's geometry moved
  }

  // The points of keyframes `members` in the frame of keyframe `frame`.
  std::vector<Eigen::Vector2d> Submap(std::size_t frame,
                                      const std::deque<std::size_t>& members) const {
    std::vector<Eigen::Vector2d> out;
    const Pose2 T_frame_world = T_world_kf[frame].inverse();
    for (std::size_t k : members) {
      const Pose2 T_frame_k = T_frame_world * T_world_kf[k];
      for (const auto& p : keyframes[k].points) out.push_back(T_frame_k * p);
    }
    return out;
  }
  // Keyframes [first, last] in the frame of `frame`.
  std::vector<Eigen::Vector2d> Submap(std::size_t frame,
                                      std::size_t first,
                                      std::size_t last) const {
    std::deque<std::size_t> members;
    for (std::size_t k = first; k <= last; ++k) members.push_back(k);
    return Submap(frame, members);
  }

  // The motion guess of the new scan in the current keyframe's frame:
  // odometry when this scan and the last have it, else constant velocity
  // (the last step scaled to the time since the last scan; the last step
  // as it was where the clock did not advance, as in logs whose clock
  // steps back).
  Pose2 Predict(const SlamScan& scan) const {
    const Pose2 T_kf_last = T_kf_scan.back();
    if (scan.has_odometry && last_has_odometry) {
      return T_kf_last * last_odometry.between(scan.T_odom_base);
    }
    const double dt = scan.scan.t - last_t;
    if (last_step_dt > 0.0 && dt > 0.0) {
      const double u = std::min(dt / last_step_dt, options.no_odometry_max_time_scale);
      return T_kf_last * Pose2(u * last_step.x(), u * last_step.y(), u * last_step.theta());
    }
    return T_kf_last * last_step;
  }

  bool KeyframeDue(const Pose2& T_kf_guess, double t) const {
    const LaserSlam::Options& o = options;
    if (T_kf_guess.translation().norm() >= o.keyframe_min_distance_m) return true;
    if (std::abs(T_kf_guess.theta()) >= o.keyframe_min_angle_rad) return true;
    const double since = t - keyframes[current].scan.t;
    return o.keyframe_max_interval_s > 0.0 && since >= o.keyframe_max_interval_s;
  }

  // Makes keyframe kf the current one, the scan at T_kf_scan_now in it.
  // A new keyframe joins the recent ones; a revisited one brings its own
  // neighbours (the submap_scans keyframes around it by index, one chain
  // of consistent poses) instead of mixing the chain that arrived there,
  // whose drift the solve has not yet taken out, with the older map.
  void Attach(std::size_t kf, const Pose2& T_kf_scan_now, const SlamScan& scan, bool revisit) {
    current = kf;
    const auto size = static_cast<std::size_t>(options.submap_scans);
    if (revisit) {
      recent.clear();
      const std::size_t lo = kf >= size / 2 ? kf - size / 2 : 0;
      for (std::size_t k = lo; k < keyframes.size() && recent.size() + 1 < size; ++k) {
        if (k != kf) recent.push_back(k);
      }
    }
    recent.erase(std::remove(recent.begin(), recent.end(), kf), recent.end());
    recent.push_back(kf);
    while (recent.size() > size) recent.pop_front();
    reference_valid = false;
    T_kf_odometry_start = T_kf_scan_now;
    odometry_start = scan.T_odom_base;
    odometry_start_valid = scan.has_odometry;
  }

  // The submap the next scan is matched against: the last submap_scans
  // keyframes the robot was at, the current one last.
  const std::deque<std::size_t>& SubmapMembers() const { return recent; }

  // A new keyframe's match against the submap, from the guess; the
  // recovery search when that match is weak. Without odometry, the global
  // search instead (GlobalMatch) when it is on.
  ScanMatchSummary MatchKeyframe(const SlamScan& scan,
                                 const std::vector<Eigen::Vector2d>& points,
                                 const Pose2& guess,
                                 bool odometry,
                                 KeyframeUpdate* u) {
    const LaserSlam::Options& o = options;
    if (!odometry && o.global_search_window_m > 0.0) return GlobalMatch(scan, points, guess);
    const std::vector<Eigen::Vector2d> submap = Submap(current, SubmapMembers());
    ScanMatchSummary m = (odometry ? matcher : no_odometry_matcher).Match(submap, points, guess);
    if (o.recovery_below_score > 0.0 && (!m.ok || m.score < o.recovery_below_score)) {
      const ScanMatchSummary wide = recovery_matcher.Match(submap, points, guess);
      if (wide.ok && wide.score >= o.recovery_min_score && (!m.ok || wide.score > m.score)) {
        m = wide;
        u->recovered = true;
      }
    }
    return m;
  }

  // The peaks of the global search (Options::global_search_*) of the scan
  // (`search_points` thinned, `points` to refine) around the guess in the
  // submap points (in the current keyframe's frame): refined, best
  // first, each at least the minimum separation from every better one.
  std::vector<ScanMatchSummary> SearchPeaks(const std::vector<Eigen::Vector2d>& submap,
                                            const std::vector<Eigen::Vector2d>& search_points,
                                            const std::vector<Eigen::Vector2d>& points,
                                            const Pose2& guess) const {
    const LaserSlam::Options& o = options;
    if (submap.empty() || search_points.empty()) return {};
    const double r = o.global_search_resolution_m;
    const internal::LikelihoodGrid field = internal::BuildLikelihoodGrid(submap, r, r);
    // Top blocks about as wide as the window.
    const int cells = static_cast<int>(std::ceil(2.0 * o.global_search_window_m / r));
    int depth = 0;
    while (depth < 8 && (1 << depth) < cells) ++depth;
    const std::vector<internal::MaxPyramidLevel> levels = internal::BuildMaxPyramid(field, depth);
    internal::BranchAndBoundOptions b;
    b.min_score = o.min_match_score;
    // Below this fraction of the optimum no peak can be a rival.
    b.second_peak_floor_ratio = 0.8 * o.global_search_ambiguity_ratio;
    b.peaks = o.global_search_peaks;
    b.min_separation_m = o.global_search_min_separation_m;
    b.min_separation_rad = o.global_search_min_separation_rad;
    internal::BranchAndBoundSearch search(levels, field, search_points, b);
    internal::CellWindow window =
        internal::WindowAround(field, guess.translation(), o.global_search_window_m);
    window.center_rad = guess.theta();
    window.half_width_rad = o.global_search_window_rad;
    const internal::BranchAndBoundResult found = search.Run(window);
    std::vector<ScanMatchSummary> refined;
    for (const internal::BranchAndBoundNode& peak : found.peaks) {
      const ScanMatchSummary m = global_refine_matcher.Match(submap, points, search.PoseOf(peak));
      if (m.ok) refined.push_back(m);
    }
    std::stable_sort(refined.begin(), refined.end(), [](const auto& a, const auto& c) {
      return a.score > c.score;
    });
    std::vector<ScanMatchSummary> peaks;
    for (const ScanMatchSummary& m : refined) {
      const bool apart = std::all_of(peaks.begin(), peaks.end(), [&](const ScanMatchSummary& p) {
        const Pose2 d = p.T_ref_scan.between(m.T_ref_scan);
        return d.translation().norm() >= o.global_search_min_separation_m ||
               std::abs(d.theta()) >= o.global_search_min_separation_rad;
      });
      if (apart) peaks.push_back(m);
    }
    return peaks;
  }

  bool Ambiguous(const std::vector<ScanMatchSummary>& peaks) const {
    return peaks.size() > 1 &&
           peaks[1].score >= options.global_search_ambiguity_ratio * peaks[0].score;
  }

  // The submap's keyframes and the last `count` ones added (by index: one
  // chain of consecutive matches).
  std::deque<std::size_t> WithLatest(int count) const {
    std::deque<std::size_t> members = recent;
    const auto c = static_cast<std::size_t>(count);
    const std::size_t n = keyframes.size();
    for (std::size_t k = n > c ? n - c : 0; k < n; ++k) {
      if (std::find(members.begin(), members.end(), k) == members.end()) members.push_back(k);
    }
    return members;
  }

  // A keyframe without odometry (Options::global_search_*): the match near
  // the constant-velocity guess, unless a peak of the search around it
  // scores clearly better; then the best peak, or, when it has a rival, the
  // best of the search on the wider submap, or the peak nearest the search's
  // centre when that one is ambiguous too. The match near the guess when the
  // search finds no peak.
  ScanMatchSummary GlobalMatch(const SlamScan& scan,
                               const std::vector<Eigen::Vector2d>& points,
                               const Pose2& guess) {
    const LaserSlam::Options& o = options;
    ++summary.global_searches;
    ScanFilterOptions coarse = o.filter;
    coarse.voxel_size_m = std::max(coarse.voxel_size_m, o.global_search_resolution_m);
    const std::vector<Eigen::Vector2d> search_points = PreprocessScan(scan.scan, coarse).points;
    // The search's centre: the guess's translation at the last scan's
    // heading (the sparse logs' turns between scans are no steady rate).
    const Pose2 center(guess.x(), guess.y(), T_kf_scan.back().theta());
    const std::vector<Eigen::Vector2d> submap =
        Submap(current, WithLatest(o.global_search_submap_scans));
    // The match near the guess (the consecutive matcher's window and prior)
    // stands unless the search finds a place scoring clearly better.
    const ScanMatchSummary local = matcher.Match(submap, points, guess);
    std::vector<ScanMatchSummary> peaks = SearchPeaks(submap, search_points, points, center);
    if (local.ok &&
        (peaks.empty() || local.score >= o.global_search_ambiguity_ratio * peaks[0].score)) {
      ++summary.global_kept_local;
      return local;
    }
    if (Ambiguous(peaks)) {
      ++summary.global_widened;
      peaks = SearchPeaks(Submap(current, WithLatest(o.global_search_wide_submap_scans)),
                          search_points,
                          points,
                          center);
    }
    if (peaks.empty()) {
      ++summary.global_no_peak;
      return local;
    }
    ++summary.global_placed;
    ScanMatchSummary chosen = peaks.front();
    if (Ambiguous(peaks)) {
      ++summary.global_ambiguous;
      chosen = NearestGuess(peaks, center);
    }
    return FreeSpaceChoice(chosen, local, peaks, points, center);
  }

  // A placement by a peak, checked against the free space of the keyframes
  // within global_search_verify_radius_m of the search's centre (by
  // distance, not by index: the places passed before too): of it, the match
  // near the guess and the peaks, the one whose score less its free-space
  // fractions (beams through a wall that map saw, points where its rays
  // passed) is highest.
  ScanMatchSummary FreeSpaceChoice(const ScanMatchSummary& chosen,
                                   const ScanMatchSummary& local,
                                   const std::vector<ScanMatchSummary>& peaks,
                                   const std::vector<Eigen::Vector2d>& points,
                                   const Pose2& center) {
    const LaserSlam::Options& o = options;
    if (o.global_search_verify_radius_m <= 0.0) return chosen;
    const Pose2 T_current_world = T_world_kf[current].inverse();
    std::vector<LaserScan> scans;
    std::vector<Pose2> poses;
    for (std::size_t k = 0; k < keyframes.size(); ++k) {
      const Pose2 T_current_k = T_current_world * T_world_kf[k];
      if ((T_current_k.translation() - center.translation()).norm() <=
          o.global_search_verify_radius_m) {
        scans.push_back(keyframes[k].scan);
        poses.push_back(T_current_k);
      }
    }
    if (scans.empty()) return chosen;
    OccupancyGrid::Options g;
    g.resolution_m = o.global_search_resolution_m;
    g.max_range_m = o.filter.max_range_m;
    OccupancyGrid grid(g);
    (void)grid.Build(scans, poses);
    const auto verified = [&](const ScanMatchSummary& m) {
      const internal::FreeSpace f =
          internal::CheckFreeSpace(grid, points, m.T_ref_scan, kFreeSpaceMarginM);
      return m.score - f.see_through - f.unexpected;
    };
    const ScanMatchSummary* best = &chosen;
    double best_verified = verified(chosen);
    const auto consider = [&](const ScanMatchSummary& m) {
      const double v = verified(m);
      if (v > best_verified) {
        best = &m;
        best_verified = v;
      }
    };
    for (const ScanMatchSummary& m : peaks) consider(m);
    if (local.ok) consider(local);
    // Whichever scores best by the check, also among near-equal ones: a
    // margin (the ambiguity ratio) lost Radish intel (0.207 m against 0.085).
    if (best == &chosen) return chosen;
    ++summary.global_free_space_changed;
    return *best;
  }

  // Of the peaks within the ambiguity ratio of the best, the one nearest the
  // guess (the search's centre), in units of no_odometry_sigma_*.
  ScanMatchSummary NearestGuess(const std::vector<ScanMatchSummary>& peaks,
                                const Pose2& guess) const {
    const LaserSlam::Options& o = options;
    const auto distance = [&](const ScanMatchSummary& m) {
      const Pose2 d = guess.between(m.T_ref_scan);
      return std::pow(d.translation().norm() / o.no_odometry_sigma_m, 2) +
             std::pow(d.theta() / o.no_odometry_sigma_rad, 2);
    };
    std::size_t best = 0;
    for (std::size_t k = 1; k < peaks.size(); ++k) {
      if (peaks[k].score >= o.global_search_ambiguity_ratio * peaks[0].score &&
          distance(peaks[k]) < distance(peaks[best])) {
        best = k;
      }
    }
    return peaks[best];
  }

  // The scan as a new keyframe n, placed by its match (or the guess), with
  // its odometry and scan-match factors to the current keyframe.
  // `m` is the scan's match against the submap (MatchKeyframe).
  void AddKeyframe(const SlamScan& scan,
                   std::vector<Eigen::Vector2d> points,
                   const Pose2& guess,
                   const ScanMatchSummary& m,
                   KeyframeUpdate* u) {
    const LaserSlam::Options& o = options;
    const std::size_t n = keyframes.size();
    const std::size_t a = current;
    const bool odometry = scan.has_odometry && odometry_start_valid;
    u->matched = m.ok && m.score >= o.min_match_score;
    u->match_score = m.ok ? m.score : 0.0;
    const Pose2 T_a_n = u->matched ? m.T_ref_scan : guess;
    T_world_kf.push_back(T_world_kf[a] * T_a_n);
    graph.AddPose(n, T_world_kf[n]);
    // A step the recovery search placed has odometry known to be wrong beyond
    // the normal window (a slip or a heading jump): it gets no odometry factor.
    if (odometry && !(u->matched && u->recovered)) {
      const Pose2 step = odometry_start.between(scan.T_odom_base);
      const Pose2 T_a_n_odometry = T_kf_odometry_start * step;
      AddConstraint(a, n, T_a_n_odometry, OdometryInformation(step), ConstraintKind::kOdometry);
    } else if (!odometry && !u->matched) {
      // No odometry and no match: the motion guess, loosely, so that the
      // graph stays one piece.
      AddConstraint(a,
                    n,
                    guess,
                    Information(o.no_odometry_sigma_m, o.no_odometry_sigma_rad),
                    ConstraintKind::kOdometry);
    }
    if (u->matched) {
      u->match_information = MatchInformation(m, o.match_sigma_m, o.match_sigma_rad);
      AddConstraint(a, n, m.T_ref_scan, u->match_information, ConstraintKind::kScanMatch);
      ++summary.matches_accepted;
      if (u->recovered) ++summary.matches_recovered;
    } else {
      u->recovered = false;
      ++summary.matches_rejected;
    }
    const double spread = NormalSpread(points);
    keyframes.push_back({scan.scan, std::move(points), spread});
    keyframe_scans.push_back(T_world_scan.size());
    ++summary.keyframes;
    u->keyframe = true;
    Attach(n, Pose2(), scan, false);
    AddAnchors(n);
    QueueLoopCandidates(n);
    if (prior_map) TieToPriorMap(n);
  }

  // A keyframe is due, matched at m_current in the current submap: the
  // nearest other keyframe within the revisit radius,
  // if the scan matches there where the estimate has it. Returns true (and
  // attaches to it, with a loop closure from the current keyframe) or false.
  bool Revisit(const SlamScan& scan,
               const std::vector<Eigen::Vector2d>& points,
               const ScanMatchSummary& m_current,
               KeyframeUpdate* u) {
    const LaserSlam::Options& o = options;
    if (o.revisit_radius_m <= 0.0) return false;
    // Only from a scan placed by its match in the current submap: the
    // relation to the older keyframe goes through that pose.
    if (!m_current.ok || m_current.score < o.min_match_score || u->recovered) return false;
    const Pose2 guess = m_current.T_ref_scan;
    const Pose2 T_world_guess = T_world_kf[current] * guess;
    std::size_t best = keyframes.size();
    double best_d = o.revisit_radius_m;
    for (std::size_t j = 0; j < keyframes.size(); ++j) {
      if (j == current) continue;
      const Pose2 d = T_world_kf[j].between(T_world_guess);
      if (d.translation().norm() <= best_d && std::abs(d.theta()) <= o.revisit_angle_rad) {
        best = j;
        best_d = d.translation().norm();
      }
    }
    if (best == keyframes.size()) return false;
    const std::size_t j = best;
    const std::size_t lo = j >= 2 ? j - 2 : 0;
    const std::size_t hi = std::min(j + 2, keyframes.size() - 1);
    const Pose2 T_j_guess = T_world_kf[j].between(T_world_guess);
    const ScanMatchSummary m = anchor_matcher.Match(Submap(j, lo, hi), points, T_j_guess);
    // Only where the estimate and the older keyframe already agree: a
    // larger correction is drift, for the loop search and the solve.
    const Pose2 correction = T_j_guess.between(m.T_ref_scan);
    if (!m.ok || correction.translation().norm() > o.revisit_max_correction_m ||
        std::abs(correction.theta()) > o.revisit_max_correction_rad) {
      return false;
    }
    if (!LoopAccepted(m, NormalSpread(points))) return false;
    // The current keyframe -> j, through the scan: its pose in the current
    // keyframe's submap and in j's (the two matches).
    // One such constraint per pair of keyframes: a robot going round a
    // mapped room passes the same pairs again and again, and more of the
    // same (correlated) matches would only grow the graph with time.
    const auto pair = std::minmax(current, j);
    if (revisit_pairs.insert({pair.first, pair.second}).second) {
      const Pose2 T_current_j = guess * m.T_ref_scan.inverse();
      AddConstraint(current,
                    j,
                    T_current_j,
                    MatchInformation(m, o.loop_sigma_m, o.loop_sigma_rad),
                    ConstraintKind::kLoopClosure);
      ++summary.revisit_constraints;
      ++loops_since_solve;
    }
    ++summary.revisits;
    u->revisit = true;
    u->matched = true;
    u->match_score = m.score;
    T_kf_scan.push_back(m.T_ref_scan);
    Attach(j, m.T_ref_scan, scan, true);
    return true;
  }

  // Local anchors (Options::anchor_*); they do not count toward
  // solve_every_loops: the final solve takes them in.
  void AddAnchors(std::size_t i) {
    const LaserSlam::Options& o = options;
    const bool anchor_now = o.anchor_gap > 0 && i % o.anchor_every == 0;
    for (int a = 1; anchor_now && a <= o.anchors_per_scan; ++a) {
      const auto back = static_cast<std::size_t>(a) * o.anchor_gap;
      if (i < back) break;
      const std::size_t j = i - back;
      const auto count = static_cast<std::size_t>(o.anchor_submap_scans);
      const std::size_t lo = j + 1 > count ? j + 1 - count : 0;
      const ScanMatchSummary am = anchor_matcher.Match(
          Submap(j, lo, j), keyframes[i].points, T_world_kf[j].between(T_world_kf[i]));
      if (am.ok && am.score >= o.min_loop_score) {
        AddConstraint(j,
                      i,
                      am.T_ref_scan,
                      MatchInformation(am, o.loop_sigma_m, o.loop_sigma_rad),
                      ConstraintKind::kLoopClosure);
        ++summary.anchors_accepted;
      } else {
        ++summary.anchors_rejected;
      }
    }
  }

  // Loop-closure candidates of keyframe i: nearest first, at most one per
  // stretch of loop_min_index_gap keyframes, at most max_loop_candidates;
  // queued for matching.
  void QueueLoopCandidates(std::size_t i) {
    const LaserSlam::Options& o = options;
    const auto gap = static_cast<std::size_t>(o.loop_min_index_gap);
    if (i % o.loop_search_every != 0 || i < gap) return;
    std::vector<std::pair<double, std::size_t>> near;
    for (std::size_t j = 0; j + gap <= i; ++j) {
      const double d = (T_world_kf[j].translation() - T_world_kf[i].translation()).norm();
      if (d <= o.loop_search_radius_m) near.emplace_back(d, j);
    }
    std::sort(near.begin(), near.end());
    std::vector<std::size_t> chosen;
    for (const auto& [d, j] : near) {
      if (static_cast<int>(chosen.size()) >= o.max_loop_candidates) break;
      const bool separate = std::all_of(chosen.begin(), chosen.end(), [&](std::size_t c) {
        return (c > j ? c - j : j - c) >= gap;
      });
      if (separate) chosen.push_back(j);
    }
    for (std::size_t j : chosen) loop_queue.push_back({j, i});
  }

  // Matches queued candidates within the per-scan bound.
  void MatchLoopCandidates(KeyframeUpdate* u) {
    const LaserSlam::Options& o = options;
    const auto gap = static_cast<std::size_t>(o.loop_min_index_gap);
    const auto start = std::chrono::steady_clock::now();
    int matched = 0;
    while (!loop_queue.empty() && matched < o.max_loop_matches_per_scan) {
      if (o.loop_time_budget_s > 0.0 && matched > 0 &&
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >=
              o.loop_time_budget_s) {
        break;
      }
      const LoopCandidate c = loop_queue.front();
      loop_queue.pop_front();
      ++matched;
      const std::size_t j = c.from, i = c.to;
      ++u->loop_candidates;
      ++summary.loop_candidates;
      const auto half = static_cast<std::size_t>(o.loop_submap_radius);
      const std::size_t lo = j >= half ? j - half : 0;
      const std::size_t hi = std::min(j + half, i - gap);
      const ScanMatchSummary lm = loop_matcher.Match(
          Submap(j, lo, hi), keyframes[i].points, T_world_kf[j].between(T_world_kf[i]));
      u->loop_scores.emplace_back(j, lm.ok ? lm.score : 0.0);
      if (LoopAccepted(lm, keyframes[i].normal_spread)) {
        AddConstraint(j,
                      i,
                      lm.T_ref_scan,
                      MatchInformation(lm, o.loop_sigma_m, o.loop_sigma_rad),
                      ConstraintKind::kLoopClosure);
        ++u->loops_accepted;
        ++summary.loops_accepted;
        ++loops_since_solve;
      } else {
        ++summary.loops_rejected;
      }
    }
    u->loops_deferred = loop_queue.size();
    for (LoopCandidate& c : loop_queue) {
      if (!c.deferred) ++summary.loops_deferred;
      c.deferred = true;
    }
    summary.loops_pending = loop_queue.size();
  }

  // Keyframe n tracked in the saved map near its estimate there: a prior
  // on the pose found (Options::prior_map_*), or a counted miss.
  void TieToPriorMap(std::size_t n) {
    const LaserSlam::Options& o = options;
    const LocalizationResult r = prior_map->Track(keyframes[n].scan,
                                                  T_map_world * T_world_kf[n],
                                                  o.prior_map_window_m,
                                                  o.prior_map_window_rad);
    if (!r.ok || r.score < o.prior_map_min_score) {
      ++summary.prior_map_misses;
      return;
    }
    graph.AddPrior(static_cast<std::int64_t>(n),
                   T_map_world.inverse() * r.T_world_scan,
                   Information(o.prior_map_sigma_m, o.prior_map_sigma_rad));
    ++summary.prior_map_matches;
    ++loops_since_solve;
  }

  // The online solve, every solve_every_loops accepted loop closures.
  void SolveIfDue(KeyframeUpdate* u) {
    const LaserSlam::Options& o = options;
    if (loops_since_solve < o.solve_every_loops) return;
    PoseGraph::SolveBudget budget;
    budget.max_solver_time_s = o.online_solve_budget_s;
    budget.max_iterations = o.online_max_iterations;
    budget.function_tolerance = o.online_function_tolerance;
    Solve(budget, &u->solve);
    u->solved = true;
    loops_since_solve = 0;
  }

  // A scan between keyframes against the prepared submap; false if the
  // match fails (the scan is then made a keyframe).
  bool Track(const std::vector<Eigen::Vector2d>& points, const Pose2& guess, KeyframeUpdate* u) {
    const LaserSlam::Options& o = options;
    if (!reference_valid) {
      reference = tracking_matcher.Prepare(Submap(current, SubmapMembers()));
      reference_valid = true;
    }
    // With or without odometry: a scan 0.1 s after the last is near the
    // guess; where it is not, the match fails and the scan becomes a
    // keyframe, matched in the wide window.
    const ScanMatchSummary m = tracking_matcher.Match(reference, points, guess);
    if (!m.ok || m.score < o.min_match_score) return false;
    u->matched = true;
    u->match_score = m.score;
    T_kf_scan.push_back(m.T_ref_scan);
    ++summary.tracked;
    return true;
  }

  void Record(const SlamScan& scan, std::size_t i) {
    if (T_kf_scan.size() == i) T_kf_scan.push_back(Pose2());  // a new keyframe: its origin
    scan_keyframe.push_back(current);
    T_world_scan.push_back(T_world_kf[current] * T_kf_scan.back());
    if (i > 0) {
      last_step = T_world_scan[i - 1].between(T_world_scan[i]);
      last_step_dt = scan.scan.t - last_t;
    }
    last_t = scan.scan.t;
    last_odometry = scan.T_odom_base;
    last_has_odometry = scan.has_odometry;
    if (scan.has_odometry) {
      any_odometry = true;
      latest_T_odom_scan = scan.T_odom_base;
      latest_odometry_scan = i;
    } else {
      ++summary.scans_without_odometry;
    }
  }
};

OnlineLaserSlam::OnlineLaserSlam() : OnlineLaserSlam(LaserSlam::Options()) {}

OnlineLaserSlam::OnlineLaserSlam(LaserSlam::Options options) {
  ThrowIfInvalid<std::invalid_argument>(options, "LaserSlam::Options: ");
  impl_ = std::make_unique<Impl>(std::move(options));
}

OnlineLaserSlam::~OnlineLaserSlam() = default;
OnlineLaserSlam::OnlineLaserSlam(OnlineLaserSlam&&) noexcept = default;
OnlineLaserSlam& OnlineLaserSlam::operator=(OnlineLaserSlam&&) noexcept = default;

KeyframeUpdate OnlineLaserSlam::AddScan(const SlamScan& scan) {
  Impl& s = *impl_;
  const std::size_t i = s.T_world_scan.size();
  CheckScan(scan, "OnlineLaserSlam::AddScan: scan " + std::to_string(i));
  PreprocessedScan pre = PreprocessScan(scan.scan, s.options.filter);

  KeyframeUpdate u;
  u.index = i;
  ++s.summary.scans;
  if (i == 0) {
    const double spread = NormalSpread(pre.points);
    s.keyframes.push_back({scan.scan, std::move(pre.points), spread});
    s.keyframe_scans.push_back(0);
    ++s.summary.keyframes;
    s.T_world_kf.push_back(Pose2());
    s.graph.AddPose(0, Pose2());
    // The gauge; in a saved map, the caller's pose there, as uncertain as
    // a relocalisation, and the saved map's match.
    if (s.prior_map) {
      s.graph.AddPrior(
          0,
          Pose2(),
          Information(s.options.prior_map_initial_sigma_m, s.options.prior_map_initial_sigma_rad));
    } else {
      s.graph.AddPrior(0, Pose2(), Information(1e-3, 1e-3));
    }
    s.Attach(0, Pose2(), scan, false);
    if (s.prior_map) s.TieToPriorMap(0);
    s.Record(scan, i);
    u.keyframe = true;
    u.T_world_scan = Pose2();
    return u;
  }
  const Pose2 guess = s.Predict(scan);
  const bool odometry = scan.has_odometry && s.last_has_odometry;
  bool keyframe = s.KeyframeDue(guess, scan.scan.t);
  if (!keyframe && !s.Track(pre.points, guess, &u)) {
    ++s.summary.tracking_failed;
    keyframe = true;
  }
  if (keyframe) {
    const ScanMatchSummary m = s.MatchKeyframe(scan, pre.points, guess, odometry, &u);
    if (!s.Revisit(scan, pre.points, m, &u)) {
      s.AddKeyframe(scan, std::move(pre.points), guess, m, &u);
    }
  }
  s.Record(scan, i);
  u.keyframe_index = s.current;
  s.MatchLoopCandidates(&u);
  s.SolveIfDue(&u);
  u.T_world_scan = s.T_world_scan[i];
  return u;
}

void OnlineLaserSlam::SetPriorMap(std::shared_ptr<const Relocalizer> map,
                                  const Pose2& T_map_world) {
  Impl& s = *impl_;
  if (!s.T_world_scan.empty()) {
    throw InputError("OnlineLaserSlam::SetPriorMap: " + std::to_string(s.T_world_scan.size()) +
                     " scans were added already; a saved map is set before the first scan");
  }
  if (!map) throw InputError("OnlineLaserSlam::SetPriorMap: the map is null");
  if (!T_map_world.IsFinite()) {
    throw InputError("OnlineLaserSlam::SetPriorMap: T_map_world is not finite");
  }
  s.prior_map = std::move(map);
  s.T_map_world = T_map_world;
}

LaserSlamResult OnlineLaserSlam::Finish() {
  Impl& s = *impl_;
  if (s.T_world_scan.empty()) throw InputError("OnlineLaserSlam::Finish: no scan was added");
  // The candidates still waiting are matched now: Finish is the batch result.
  while (!s.loop_queue.empty()) {
    KeyframeUpdate u;
    s.MatchLoopCandidates(&u);
  }
  PoseGraph::Summary solve;
  PoseGraph::SolveBudget budget;
  budget.max_solver_time_s = s.options.graph.max_solver_time_s;
  budget.max_iterations = s.options.graph.max_iterations;
  budget.function_tolerance = s.options.graph.function_tolerance;
  s.Solve(budget, &solve);
  s.loops_since_solve = 0;
  LaserSlamResult r;
  r.T_world_scan = s.T_world_scan;
  r.keyframe_scans = s.keyframe_scans;
  r.summary = s.summary;
  return r;
}

std::size_t OnlineLaserSlam::num_scans() const { return impl_->T_world_scan.size(); }
std::size_t OnlineLaserSlam::num_keyframes() const { return impl_->keyframes.size(); }

Pose2 OnlineLaserSlam::CurrentPose() const {
  if (impl_->T_world_scan.empty()) {
    throw InputError("OnlineLaserSlam::CurrentPose: no scan was added");
  }
  return impl_->T_world_scan.back();
}

Pose2 OnlineLaserSlam::MapToOdom() const {
  if (!impl_->any_odometry) {
    throw InputError("OnlineLaserSlam::MapToOdom: no scan with odometry was added");
  }
  const Impl& s = *impl_;
  return s.T_world_scan[s.latest_odometry_scan] * s.latest_T_odom_scan.inverse();
}

const std::vector<Pose2>& OnlineLaserSlam::poses() const { return impl_->T_world_scan; }
const std::vector<std::size_t>& OnlineLaserSlam::keyframe_scans() const {
  return impl_->keyframe_scans;
}
const LaserSlamSummary& OnlineLaserSlam::summary() const { return impl_->summary; }
const LaserSlam::Options& OnlineLaserSlam::options() const { return impl_->options; }

OccupancyGridSummary OnlineLaserSlam::BuildMap(OccupancyGrid* grid) const {
  if (impl_->keyframes.empty()) throw InputError("OnlineLaserSlam::BuildMap: no scan was added");
  if (grid == nullptr) throw InputError("OnlineLaserSlam::BuildMap: grid is null");
  std::vector<LaserScan> scans;
  scans.reserve(impl_->keyframes.size());
  for (const Keyframe& k : impl_->keyframes) scans.push_back(k.scan);
  return grid->Build(scans, impl_->T_world_kf);
}

SlamMap OnlineLaserSlam::ExportMap(const std::string& source) const {
  const Impl& s = *impl_;
  if (s.keyframes.empty()) throw InputError("OnlineLaserSlam::ExportMap: no scan was added");
  SlamMap map;
  map.sensor = SensorOf(s.keyframes.front().scan);
  map.source = source;
  const int per_submap = s.options.submap_scans;
  for (std::size_t k = 0; k < s.keyframes.size(); ++k) {
    map.keyframes.push_back(
        {s.T_world_kf[k], s.keyframes[k].scan, static_cast<int>(k) / per_submap});
  }
  for (const Constraint& c : s.constraints) {
    map.constraints.push_back({static_cast<std::int64_t>(c.from),
                               static_cast<std::int64_t>(c.to),
                               c.T_from_to,
                               c.information,
                               c.kind});
  }
  ValidateSlamMap(map, "OnlineLaserSlam::ExportMap");
  return map;
}

LaserSlamResult LaserSlam::Run(const std::vector<SlamScan>& scans, const Progress& progress) const {
  if (scans.empty()) throw InputError("LaserSlam::Run: no scans");
  for (std::size_t i = 0; i < scans.size(); ++i) {
    CheckScan(scans[i], "LaserSlam::Run: scan " + std::to_string(i));
  }
  OnlineLaserSlam slam(options_);
  for (std::size_t i = 0; i < scans.size(); ++i) {
    if (progress && i > 0) progress(i, scans.size());
    (void)slam.AddScan(scans[i]);
  }
  LaserSlamResult r = slam.Finish();
  if (progress) progress(scans.size(), scans.size());
  return r;
}

}  // namespace bcm::estimation
