#include "bcm/estimation/slam/relocalizer.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "bcm/core/error.h"
#include "bcm/core/format.h"
#include "bcm/core/option_check.h"
#include "bcm/estimation/slam/occupancy_grid.h"

#include "slam/branch_and_bound.h"
#include "slam/correlative_search.h"
#include "slam/free_space_check.h"

namespace bcm::estimation {
namespace {

using internal::BranchAndBoundNode;
using internal::CheckFreeSpace;
using internal::FreeSpace;

// The branch-and-bound options of Relocalizer::Options.
internal::BranchAndBoundOptions SearchOptions(const Relocalizer::Options& o) {
  return {o.min_search_score,
          o.second_peak_floor_ratio,
          o.peaks,
          o.min_separation_m,
          o.min_separation_rad,
          o.angular_step_range_m};
}

std::string PoseText(const Pose2& T) {
  return "(" + FormatNumber(T.x()) + ", " + FormatNumber(T.y()) + ", " + FormatNumber(T.theta()) +
         ")";
}

}  // namespace

std::string RelocalizationResult::BriefReport() const {
  const std::string scores = "score " + FormatNumber(score) + " vs second " +
                             FormatNumber(second_score) + " (search " + FormatNumber(search_score) +
                             " vs " + FormatNumber(second_search_score) + "), confidence " +
                             FormatNumber(confidence) + ", " + std::to_string(points) +
                             " points, " + std::to_string(candidates_scored) + " candidates";
  if (!ok) return "refused: " + reason + " (" + scores + ")";
  return "T_world_scan " + PoseText(T_world_scan) + ", " + scores;
}

std::string LocalizationResult::BriefReport() const {
  const std::string scores = "score " + FormatNumber(score) + ", " + std::to_string(points) +
                             " points, " + std::to_string(candidates_scored) + " candidates";
  if (!ok) return "refused: " + reason + " (" + scores + ")";
  return "T_world_scan " + PoseText(T_world_scan) + ", " + scores;
}

std::string Relocalizer::Summary::BriefReport() const {
  std::ostringstream out;
  out << keyframes << " keyframes, " << map_points << " map points, search field " << search_width
      << " x " << search_height << " cells (" << levels << " levels), fine field " << fine_width
      << " x " << fine_height << " cells";
  return out.str();
}

bool Relocalizer::Options::IsValid(std::string* why) const {
  OptionCheck check(why);
  check.Nested(filter, "filter.");
  check.Positive("search_resolution_m", search_resolution_m);
  check.Positive("search_sigma_m", search_sigma_m);
  check.NonNegative("search_voxel_m", search_voxel_m);
  check.InRange("branch_and_bound_depth", branch_and_bound_depth, 1, 12, "[1, 12]");
  check.NonNegative("angular_step_range_m", angular_step_range_m);
  check.Positive("resolution_m", resolution_m);
  check.Positive("sigma_m", sigma_m);
  check.NonNegative("refine_window_m", refine_window_m);
  check.InRange("refine_window_rad", refine_window_rad, 0.0, M_PI, "[0, pi]");
  check.Positive("fine_angular_step_rad", fine_angular_step_rad);
  check.NonNegative("track_window_m", track_window_m);
  check.InRange("track_window_rad", track_window_rad, 0.0, M_PI, "[0, pi]");
  check.AtLeast("min_points", min_points, 3);
  check.InRange("min_search_score", min_search_score, 0.0, 1.0, "[0, 1]");
  check.InRange("min_score", min_score, 0.0, 1.0, "[0, 1]");
  check.InRange("track_min_score", track_min_score, 0.0, 1.0, "[0, 1]");
  check.Positive("min_separation_m", min_separation_m);
  check.InLeftOpenRange("min_separation_rad", min_separation_rad, 0.0, M_PI, "(0, pi]");
  check.InLeftOpenRange("ambiguity_ratio", ambiguity_ratio, 0.0, 1.0, "(0, 1]");
  check.AtLeast("peaks", peaks, 2);
  check.Positive("free_space_resolution_m", free_space_resolution_m);
  check.NonNegative("free_space_margin_m", free_space_margin_m);
  check.NonNegative("see_through_weight", see_through_weight);
  check.NonNegative("unexpected_weight", unexpected_weight);
  check.Rule(second_peak_floor_ratio >= 0.0 && second_peak_floor_ratio < ambiguity_ratio,
             "second_peak_floor_ratio",
             second_peak_floor_ratio,
             "must be in [0, ambiguity_ratio " + FormatNumber(ambiguity_ratio) + ")");
  return check.ok();
}

struct Relocalizer::Impl {
  Options options;
  SlamMap geometry;  // the map's sensor only, for CheckScanFitsMap
  internal::LikelihoodGrid search_field;
  std::vector<internal::MaxPyramidLevel> levels;
  ScanReference fine_field;  // prepared once, for Fine
  OccupancyGrid free_space;  // every keyframe scan at its pose, for CheckFreeSpace
  Summary summary;

  // The scan matcher on the prepared fine field, in a window around
  // `guess`: its correlative search, then the Ceres refinement; the poses it
  // scored are added to `scored`.
  ScanMatchSummary Fine(const std::vector<Eigen::Vector2d>& points,
                        const Pose2& guess,
                        double window_m,
                        double window_rad,
                        std::size_t* scored) const {
    ScanMatcher::Options m;
    m.resolution_m = options.resolution_m;
    m.sigma_m = options.sigma_m;
    m.search_window_m = window_m;
    m.search_window_rad = window_rad;
    m.angular_step_rad = options.fine_angular_step_rad;
    m.min_points = options.min_points;
    const ScanMatchSummary match = ScanMatcher(m).Match(fine_field, points, guess);
    *scored += match.candidates_scored;
    return match;
  }

  // The preprocessed points of `scan`, or a reason to refuse it.
  std::string Points(const LaserScan& scan,
                     const char* where,
                     std::vector<Eigen::Vector2d>* points) const {
    try {
      CheckScanFitsMap(geometry, scan, where);
      *points = PreprocessScan(scan, options.filter).points;
    } catch (const InputError& e) {
      return e.what();
    }
    if (points->size() < static_cast<std::size_t>(options.min_points)) {
      return std::to_string(points->size()) + " points after preprocessing, need at least " +
             std::to_string(options.min_points) + " (min_points)";
    }
    return "";
  }
};

Relocalizer::Relocalizer(const SlamMap& map) : Relocalizer(map, Options()) {}

Relocalizer::Relocalizer(const SlamMap& map, Options options) : impl_(std::make_unique<Impl>()) {
  ThrowIfInvalid<std::invalid_argument>(options, "Relocalizer::Options: ");
  ValidateSlamMap(map, "Relocalizer");
  Impl& m = *impl_;
  m.options = std::move(options);
  m.geometry.sensor = map.sensor;
  std::vector<Eigen::Vector2d> points;
  for (const SlamMapKeyframe& k : map.keyframes) {
    for (const auto& p : PreprocessScan(k.scan, m.options.filter).points) {
      points.push_back(k.T_world_scan * p);
    }
  }
  if (points.empty()) {
    throw InputError("Relocalizer: the map's " + std::to_string(map.keyframes.size()) +
                     " keyframe scans hold no point after preprocessing (every beam a no-return "
                     "or out of the filter's range): nothing to localise against");
  }
  m.search_field = internal::BuildLikelihoodGrid(
      points, m.options.search_resolution_m, m.options.search_sigma_m);
  m.levels = internal::BuildMaxPyramid(m.search_field, m.options.branch_and_bound_depth);
  {
    ScanMatcher::Options fine;
    fine.resolution_m = m.options.resolution_m;
    fine.sigma_m = m.options.sigma_m;
    fine.min_points = m.options.min_points;
    m.fine_field = ScanMatcher(fine).Prepare(points);
  }
  {
    OccupancyGrid::Options grid;
    grid.resolution_m = m.options.free_space_resolution_m;
    grid.max_range_m = m.options.filter.max_range_m;
    std::vector<LaserScan> scans;
    std::vector<Pose2> poses;
    for (const SlamMapKeyframe& k : map.keyframes) {
      scans.push_back(k.scan);
      poses.push_back(k.T_world_scan);
    }
    m.free_space = OccupancyGrid(grid);
    m.free_space.Build(scans, poses);
  }
  m.summary.keyframes = map.keyframes.size();
  m.summary.map_points = points.size();
  m.summary.search_width = m.search_field.width;
  m.summary.search_height = m.search_field.height;
  m.summary.fine_width = m.fine_field.field_width();
  m.summary.fine_height = m.fine_field.field_height();
  m.summary.levels = static_cast<int>(m.levels.size());
}

Relocalizer::~Relocalizer() = default;
Relocalizer::Relocalizer(Relocalizer&&) noexcept = default;
Relocalizer& Relocalizer::operator=(Relocalizer&&) noexcept = default;

const Relocalizer::Options& Relocalizer::options() const { return impl_->options; }
const Relocalizer::Summary& Relocalizer::summary() const { return impl_->summary; }

RelocalizationResult Relocalizer::Relocalize(const LaserScan& scan) const {
  const Impl& m = *impl_;
  const Options& o = m.options;
  RelocalizationResult r;
  std::vector<Eigen::Vector2d> points, search_points;
  r.reason = m.Points(scan, "Relocalizer::Relocalize", &points);
  r.points = points.size();
  if (!r.reason.empty()) return r;
  if (o.search_voxel_m > o.filter.voxel_size_m) {
    ScanFilterOptions coarse = o.filter;
    coarse.voxel_size_m = o.search_voxel_m;
    search_points = PreprocessScan(scan, coarse).points;
  } else {
    search_points = points;
  }
  const internal::BranchAndBoundOptions search_options = SearchOptions(o);
  internal::BranchAndBoundSearch search(m.levels, m.search_field, search_points, search_options);
  const internal::BranchAndBoundResult found = search.Run(internal::WholeField(m.search_field));
  r.candidates_scored = found.scored;
  if (found.peaks.empty()) {
    r.reason = "no pose scores min_search_score " + FormatNumber(o.min_search_score) +
               " in the search field: the scan fits no place of the map";
    return r;
  }
  // Every peak refined on the fine field and checked against the map's
  // free space; the best verified is the answer, the next its rival (the
  // search field ranks near-equal peaks loosely).
  for (const BranchAndBoundNode& node : found.peaks) {
    const ScanMatchSummary match = m.Fine(
        points, search.PoseOf(node), o.refine_window_m, o.refine_window_rad, &r.candidates_scored);
    RelocalizationPeak peak;
    peak.T_world_scan = match.T_ref_scan;
    peak.search_score = node.bound;
    peak.score = match.score;
    const FreeSpace free =
        CheckFreeSpace(m.free_space, points, peak.T_world_scan, o.free_space_margin_m);
    peak.see_through = free.see_through;
    peak.unexpected = free.unexpected;
    peak.verified = std::max(0.0,
                             peak.score - o.see_through_weight * free.see_through -
                                 o.unexpected_weight * free.unexpected);
    r.peaks.push_back(peak);
  }
  std::vector<std::size_t> order(r.peaks.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&r](std::size_t a, std::size_t b) {
    return r.peaks[a].verified > r.peaks[b].verified;
  });
  const RelocalizationPeak& best = r.peaks[order[0]];
  r.score = best.verified;
  r.search_score = best.search_score;
  r.second_search_score = order.size() > 1 ? r.peaks[order[1]].search_score : found.stop_bound;
  if (order.size() > 1) r.second_score = r.peaks[order[1]].verified;
  if (r.score < o.min_score) {
    r.reason = "best verified score " + FormatNumber(r.score) + " is below min_score " +
               FormatNumber(o.min_score) + ": the scan fits no place of the map well enough";
    return r;
  }
  double ratio = o.second_peak_floor_ratio;
  if (order.size() > 1) {
    const RelocalizationPeak& second = r.peaks[order[1]];
    ratio = r.score > 0.0 ? r.second_score / r.score : 1.0;
    if (ratio >= o.ambiguity_ratio) {
      r.reason = "ambiguous: a second peak at " + PoseText(second.T_world_scan) + " scores " +
                 FormatNumber(r.second_score) + ", at least ambiguity_ratio " +
                 FormatNumber(o.ambiguity_ratio) + " times the best " + FormatNumber(r.score) +
                 " at " + PoseText(best.T_world_scan);
      return r;
    }
  }
  r.ok = true;
  r.T_world_scan = best.T_world_scan;
  r.confidence = std::clamp((1.0 - ratio) / (1.0 - o.second_peak_floor_ratio), 0.0, 1.0);
  r.reason = "localised";
  return r;
}

LocalizationResult Relocalizer::Track(const LaserScan& scan,
                                      const Pose2& T_world_scan_guess) const {
  return Track(
      scan, T_world_scan_guess, impl_->options.track_window_m, impl_->options.track_window_rad);
}

LocalizationResult Relocalizer::Track(const LaserScan& scan,
                                      const Pose2& T_world_scan_guess,
                                      double window_m,
                                      double window_rad) const {
  if (!(window_m >= 0.0) || !std::isfinite(window_m) || !(window_rad >= 0.0) ||
      !(window_rad <= M_PI)) {
    throw InputError("Relocalizer::Track: the window " + FormatNumber(window_m) + " m, " +
                     FormatNumber(window_rad) + " rad must be finite, >= 0, the angle <= pi");
  }
  if (!T_world_scan_guess.IsFinite()) {
    throw InputError("Relocalizer::Track: the guess T_world_scan is not finite");
  }
  const Impl& m = *impl_;
  LocalizationResult r;
  std::vector<Eigen::Vector2d> points;
  r.reason = m.Points(scan, "Relocalizer::Track", &points);
  r.points = points.size();
  if (!r.reason.empty()) return r;
  const ScanMatchSummary fine =
      m.Fine(points, T_world_scan_guess, window_m, window_rad, &r.candidates_scored);
  r.score = fine.score;
  if (r.score < m.options.track_min_score) {
    r.reason = "score " + FormatNumber(r.score) + " is below track_min_score " +
               FormatNumber(m.options.track_min_score) + " within the window around the guess";
    return r;
  }
  r.ok = true;
  r.T_world_scan = fine.T_ref_scan;
  r.reason = "tracked";
  return r;
}

}  // namespace bcm::estimation
