#include "bcm/estimation/slam/laser_slam.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <Eigen/Eigenvalues>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"

namespace bcm::estimation {

std::string LaserSlamSummary::BriefReport() const {
  std::ostringstream out;
  out << scans << " scans; matches " << matches_accepted << " accepted (" << matches_recovered
      << " by the recovery search), " << matches_rejected << " rejected; loop closures "
      << loops_accepted << " accepted, " << loops_rejected << " rejected of " << loop_candidates
      << " candidates; local anchors " << anchors_accepted << " accepted, " << anchors_rejected
      << " rejected; " << solves << " solves; final " << final_solve.BriefReport();
  return out.str();
}

std::string KeyframeUpdate::BriefReport() const {
  std::ostringstream out;
  out << "scan " << index << ": " << (matched ? "matched" : "odometry only") << " (score "
      << match_score << (recovered ? ", recovered" : "") << "), loops " << loops_accepted << " of "
      << loop_candidates << " candidates";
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
  check.AtLeast("submap_scans", submap_scans, 1);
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
  check.Positive("loop_search_radius_m", loop_search_radius_m);
  check.AtLeast("loop_min_index_gap", loop_min_index_gap, 1);
  check.AtLeast("loop_search_every", loop_search_every, 1);
  check.AtLeast("max_loop_candidates", max_loop_candidates, 1);
  check.AtLeast("anchor_gap", anchor_gap, 0);
  check.NonNegative("anchor_window_m", anchor_window_m);
  check.InRange("anchor_window_rad", anchor_window_rad, 0.0, M_PI, "[0, pi]");
  check.AtLeast("anchor_every", anchor_every, 1);
  check.AtLeast("anchors_per_scan", anchors_per_scan, 1);
  check.AtLeast("anchor_submap_scans", anchor_submap_scans, 1);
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

Eigen::Matrix3d Information(double sigma_m, double sigma_rad) {
  return Eigen::Vector3d(
             1.0 / (sigma_m * sigma_m), 1.0 / (sigma_m * sigma_m), 1.0 / (sigma_rad * sigma_rad))
      .asDiagonal();
}

// The points of scans [first, last] in the frame of scan `frame`.
std::vector<Eigen::Vector2d> Submap(const std::vector<std::vector<Eigen::Vector2d>>& points,
                                    const std::vector<Pose2>& T_world_scan,
                                    std::size_t frame,
                                    std::size_t first,
                                    std::size_t last) {
  std::vector<Eigen::Vector2d> out;
  const Pose2 T_frame_world = T_world_scan[frame].inverse();
  for (std::size_t k = first; k <= last; ++k) {
    const Pose2 T_frame_k = T_frame_world * T_world_scan[k];
    for (const auto& p : points[k]) out.push_back(T_frame_k * p);
  }
  return out;
}

void CheckScan(const SlamScan& scan, const std::string& where) {
  ValidateScan(scan.scan, where);
  if (!scan.T_odom_base.IsFinite()) throw InputError(where + ": odometry is not finite");
}

}  // namespace

struct OnlineLaserSlam::Impl {
  LaserSlam::Options options;
  ScanMatcher matcher;
  ScanMatcher loop_matcher;
  ScanMatcher recovery_matcher;
  ScanMatcher anchor_matcher;
  PoseGraph graph;
  std::vector<LaserScan> scans;
  std::vector<Pose2> odometry;  // T_odom_base per scan
  std::vector<std::vector<Eigen::Vector2d>> points;
  std::vector<Pose2> T_world_scan;
  LaserSlamSummary summary;
  int loops_since_solve = 0;

  static ScanMatcher::Options Widened(ScanMatcher::Options o, double window_m, double window_rad) {
    o.search_window_m = window_m;
    o.search_window_rad = window_rad;
    // The guess of a loop closure or a recovery is not to be trusted.
    o.translation_delta_cost = 0.0;
    o.rotation_delta_cost = 0.0;
    return o;
  }

  explicit Impl(LaserSlam::Options o)
      : options(std::move(o)),
        matcher(options.matcher),
        loop_matcher(
            Widened(options.matcher, options.loop_search_window_m, options.loop_search_window_rad)),
        recovery_matcher(
            Widened(options.matcher, options.recovery_window_m, options.recovery_window_rad)),
        anchor_matcher([&] {
          // The guess of an anchor is the chain it is to correct, over a few
          // scans: good to a few cm and degrees, so a narrow window suffices.
          ScanMatcher::Options m = options.matcher;
          m.search_window_m = options.anchor_window_m;
          m.search_window_rad = options.anchor_window_rad;
          return m;
        }()),
        graph(options.graph) {}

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

  void Solve(const PoseGraph::SolveBudget& budget, LaserSlamSummary* s, PoseGraph::Summary* out) {
    *out = graph.Solve(budget);
    s->final_solve = *out;
    ++s->solves;
    for (std::size_t k = 0; k < T_world_scan.size(); ++k) T_world_scan[k] = graph.pose(k);
  }

  // Scan i (> 0) against the submap of the scans before it, from odometry;
  // the recovery search when that match is weak.
  ScanMatchSummary MatchStep(std::size_t i, const Pose2& step_odometry, KeyframeUpdate* u) const {
    const LaserSlam::Options& o = options;
    const std::size_t first = i > static_cast<std::size_t>(o.submap_scans) ? i - o.submap_scans : 0;
    const std::vector<Eigen::Vector2d> submap = Submap(points, T_world_scan, i - 1, first, i - 1);
    ScanMatchSummary m = matcher.Match(submap, points[i], step_odometry);
    if (o.recovery_below_score > 0.0 && (!m.ok || m.score < o.recovery_below_score)) {
      const ScanMatchSummary wide = recovery_matcher.Match(submap, points[i], step_odometry);
      if (wide.ok && wide.score >= o.recovery_min_score && (!m.ok || wide.score > m.score)) {
        m = wide;
        u->recovered = true;
      }
    }
    return m;
  }

  // Pose i (> 0) placed by its match, or by odometry if the match is
  // rejected, with its odometry and scan-match factors.
  void AddStep(std::size_t i, KeyframeUpdate* u) {
    const LaserSlam::Options& o = options;
    const Pose2 step_odometry = odometry[i - 1].between(odometry[i]);
    const ScanMatchSummary m = MatchStep(i, step_odometry, u);
    u->matched = m.ok && m.score >= o.min_match_score;
    u->match_score = m.ok ? m.score : 0.0;
    T_world_scan.push_back(T_world_scan[i - 1] * (u->matched ? m.T_ref_scan : step_odometry));
    graph.AddPose(i, T_world_scan[i]);
    // A step the recovery search placed has odometry known to be wrong beyond
    // the normal window (a slip or a heading jump): it gets no odometry factor.
    if (!(u->matched && u->recovered)) {
      graph.AddBetween(
          i - 1, i, step_odometry, OdometryInformation(step_odometry), ConstraintKind::kOdometry);
    }
    if (u->matched) {
      u->match_information = MatchInformation(m, o.match_sigma_m, o.match_sigma_rad);
      graph.AddBetween(i - 1, i, m.T_ref_scan, u->match_information, ConstraintKind::kScanMatch);
      ++summary.matches_accepted;
      if (u->recovered) ++summary.matches_recovered;
    } else {
      u->recovered = false;
      ++summary.matches_rejected;
    }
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
      const ScanMatchSummary am = anchor_matcher.Match(Submap(points, T_world_scan, j, lo, j),
                                                       points[i],
                                                       T_world_scan[j].between(T_world_scan[i]));
      if (am.ok && am.score >= o.min_loop_score) {
        graph.AddBetween(j,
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

  // Loop-closure candidates of scan i: nearest first, at most one per
  // stretch of loop_min_index_gap scans, at most max_loop_candidates.
  std::vector<std::size_t> LoopCandidates(std::size_t i) const {
    const LaserSlam::Options& o = options;
    const auto gap = static_cast<std::size_t>(o.loop_min_index_gap);
    std::vector<std::pair<double, std::size_t>> near;
    for (std::size_t j = 0; j + gap <= i; ++j) {
      const double d = (T_world_scan[j].translation() - T_world_scan[i].translation()).norm();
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
    return chosen;
  }

  void AddLoopClosures(std::size_t i, KeyframeUpdate* u) {
    const LaserSlam::Options& o = options;
    const auto gap = static_cast<std::size_t>(o.loop_min_index_gap);
    if (i % o.loop_search_every != 0 || i < gap) return;
    for (std::size_t j : LoopCandidates(i)) {
      ++u->loop_candidates;
      ++summary.loop_candidates;
      const std::size_t lo = j >= 2 ? j - 2 : 0;
      const std::size_t hi = std::min(j + 2, i - gap);
      const ScanMatchSummary lm = loop_matcher.Match(Submap(points, T_world_scan, j, lo, hi),
                                                     points[i],
                                                     T_world_scan[j].between(T_world_scan[i]));
      u->loop_scores.emplace_back(j, lm.ok ? lm.score : 0.0);
      if (lm.ok && lm.score >= o.min_loop_score) {
        graph.AddBetween(j,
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
  }

  // The online solve, every solve_every_loops accepted loop closures.
  void SolveIfDue(KeyframeUpdate* u) {
    const LaserSlam::Options& o = options;
    if (loops_since_solve < o.solve_every_loops) return;
    PoseGraph::SolveBudget budget;
    budget.max_solver_time_s = o.online_solve_budget_s;
    budget.max_iterations = o.online_max_iterations;
    budget.function_tolerance = o.online_function_tolerance;
    Solve(budget, &summary, &u->solve);
    u->solved = true;
    loops_since_solve = 0;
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
  const std::size_t i = s.scans.size();
  CheckScan(scan, "OnlineLaserSlam::AddScan: scan " + std::to_string(i));
  PreprocessedScan pre = PreprocessScan(scan.scan, s.options.filter);

  KeyframeUpdate u;
  u.index = i;
  s.scans.push_back(scan.scan);
  s.odometry.push_back(scan.T_odom_base);
  s.points.push_back(std::move(pre.points));
  ++s.summary.scans;
  if (i == 0) {
    s.T_world_scan.push_back(Pose2());
    s.graph.AddPose(0, Pose2());
    s.graph.AddPrior(0, Pose2(), Information(1e-3, 1e-3));
    u.T_world_scan = Pose2();
    return u;
  }
  s.AddStep(i, &u);
  s.AddAnchors(i);
  s.AddLoopClosures(i, &u);
  s.SolveIfDue(&u);
  u.T_world_scan = s.T_world_scan[i];
  return u;
}

LaserSlamResult OnlineLaserSlam::Finish() {
  Impl& s = *impl_;
  if (s.scans.empty()) throw InputError("OnlineLaserSlam::Finish: no scan was added");
  PoseGraph::Summary solve;
  PoseGraph::SolveBudget budget;
  budget.max_solver_time_s = s.options.graph.max_solver_time_s;
  budget.max_iterations = s.options.graph.max_iterations;
  budget.function_tolerance = s.options.graph.function_tolerance;
  s.Solve(budget, &s.summary, &solve);
  s.loops_since_solve = 0;
  LaserSlamResult r;
  r.T_world_scan = s.T_world_scan;
  r.summary = s.summary;
  return r;
}

std::size_t OnlineLaserSlam::num_scans() const { return impl_->scans.size(); }

Pose2 OnlineLaserSlam::CurrentPose() const {
  if (impl_->T_world_scan.empty()) {
    throw InputError("OnlineLaserSlam::CurrentPose: no scan was added");
  }
  return impl_->T_world_scan.back();
}

const std::vector<Pose2>& OnlineLaserSlam::poses() const { return impl_->T_world_scan; }
const LaserSlamSummary& OnlineLaserSlam::summary() const { return impl_->summary; }
const LaserSlam::Options& OnlineLaserSlam::options() const { return impl_->options; }

OccupancyGridSummary OnlineLaserSlam::BuildMap(OccupancyGrid* grid) const {
  if (impl_->scans.empty()) throw InputError("OnlineLaserSlam::BuildMap: no scan was added");
  if (grid == nullptr) throw InputError("OnlineLaserSlam::BuildMap: grid is null");
  return grid->Build(impl_->scans, impl_->T_world_scan);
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
