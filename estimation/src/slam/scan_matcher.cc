#include "bcm/estimation/slam/scan_matcher.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"

#include "slam/correlative_search.h"
#include "slam/match_covariance.h"
#include "slam/scan_refinement.h"

namespace bcm::estimation {

bool ScanFilterOptions::IsValid(std::string* why) const {
  OptionCheck check(why);
  check.NonNegative("min_range_m", min_range_m);
  check.Rule(max_range_m > min_range_m,
             "max_range_m",
             max_range_m,
             "must be > min_range_m " + FormatNumber(min_range_m));
  check.NonNegative("voxel_size_m", voxel_size_m);
  return check.ok();
}

PreprocessedScan PreprocessScan(const LaserScan& scan, const ScanFilterOptions& options) {
  ThrowIfInvalid(options, "PreprocessScan: ScanFilterOptions: ");
  ValidateScan(scan, "PreprocessScan");
  PreprocessedScan out;
  out.summary.beams = scan.ranges_m.size();
  std::vector<Eigen::Vector2d> kept;
  kept.reserve(scan.ranges_m.size());
  for (int i = 0; i < static_cast<int>(scan.ranges_m.size()); ++i) {
    const double r = scan.ranges_m[i];
    if (!scan.IsReturn(i)) {
      ++out.summary.no_return;
    } else if (r < options.min_range_m) {
      ++out.summary.too_near;
    } else if (r >= options.max_range_m) {
      ++out.summary.too_far;
    } else {
      const double a = scan.BeamAngle(i);
      kept.emplace_back(r * std::cos(a), r * std::sin(a));
    }
  }
  if (options.voxel_size_m > 0.0) {
    // Centroid per voxel, in the order voxels are first seen (beam order).
    std::map<std::pair<std::int64_t, std::int64_t>, std::size_t> index;
    std::vector<Eigen::Vector2d> sums;
    std::vector<int> counts;
    for (const Eigen::Vector2d& p : kept) {
      const auto key =
          std::make_pair(static_cast<std::int64_t>(std::floor(p.x() / options.voxel_size_m)),
                         static_cast<std::int64_t>(std::floor(p.y() / options.voxel_size_m)));
      auto [it, inserted] = index.emplace(key, sums.size());
      if (inserted) {
        sums.push_back(p);
        counts.push_back(1);
      } else {
        sums[it->second] += p;
        ++counts[it->second];
        ++out.summary.voxel_merged;
      }
    }
    for (std::size_t i = 0; i < sums.size(); ++i) out.points.push_back(sums[i] / counts[i]);
  } else {
    out.points = std::move(kept);
  }
  out.summary.points = out.points.size();
  return out;
}

std::string ScanMatchSummary::BriefReport() const {
  std::ostringstream out;
  if (!ok) {
    out << "no match: " << message;
    return out.str();
  }
  out << "T_ref_scan (" << T_ref_scan.x() << ", " << T_ref_scan.y() << ", " << T_ref_scan.theta()
      << "), score " << correlative_score << " -> " << score << ", " << points << " points, "
      << candidates_scored << " candidates, " << blocks_pruned << " blocks pruned, "
      << refine_iterations << " refine iterations" << (refine_converged ? "" : " (not converged)");
  return out.str();
}

bool ScanMatcher::Options::IsValid(std::string* why) const {
  OptionCheck check(why);
  check.Positive("resolution_m", resolution_m);
  check.Positive("sigma_m", sigma_m);
  check.NonNegative("search_window_m", search_window_m);
  check.InRange("search_window_rad", search_window_rad, 0.0, M_PI, "[0, pi]");
  check.Positive("angular_step_rad", angular_step_rad);
  check.AtLeast("coarse_factor", coarse_factor, 1);
  check.AtLeast("max_refine_iterations", max_refine_iterations, 1);
  check.AtLeast("min_points", min_points, 3);
  check.NonNegative("translation_delta_cost", translation_delta_cost);
  check.NonNegative("rotation_delta_cost", rotation_delta_cost);
  check.Rule(
      covariance == ScanCovariance::kCostHessian || covariance == ScanCovariance::kPointToLine,
      "covariance",
      static_cast<int>(covariance),
      "is not a ScanCovariance");
  return check.ok();
}

ScanMatcher::ScanMatcher() : ScanMatcher(Options()) {}

ScanMatcher::ScanMatcher(Options options) : options_(std::move(options)) {
  ThrowIfInvalid<std::invalid_argument>(options_, "ScanMatcher::Options: ");
}

namespace {

void CheckMatchInput(const std::vector<Eigen::Vector2d>& reference_points,
                     const std::vector<Eigen::Vector2d>& points,
                     const Pose2& T_ref_scan_guess) {
  if (!T_ref_scan_guess.IsFinite()) {
    throw InputError("ScanMatcher::Match: the initial guess is not finite");
  }
  for (const auto* set : {&reference_points, &points}) {
    for (std::size_t i = 0; i < set->size(); ++i) {
      if (!(*set)[i].allFinite()) {
        std::ostringstream out;
        out << "ScanMatcher::Match: " << (set == &points ? "scan" : "reference") << " point " << i
            << " is not finite";
        throw InputError(out.str());
      }
    }
  }
}

}  // namespace

struct ScanReference::Data {
  std::vector<Eigen::Vector2d> points;
  double resolution_m = 0.0, sigma_m = 0.0;
  int coarse_factor = 0;
  internal::LikelihoodGrid field, bound;  // empty below min_points
};

ScanReference::ScanReference() = default;
bool ScanReference::empty() const { return data_ == nullptr; }
std::size_t ScanReference::num_points() const { return data_ ? data_->points.size() : 0; }
int ScanReference::field_width() const { return data_ ? data_->field.width : 0; }
int ScanReference::field_height() const { return data_ ? data_->field.height : 0; }

ScanReference ScanMatcher::Prepare(const std::vector<Eigen::Vector2d>& reference_points) const {
  CheckMatchInput(reference_points, {}, Pose2());
  auto data = std::make_shared<ScanReference::Data>();
  data->points = reference_points;
  data->resolution_m = options_.resolution_m;
  data->sigma_m = options_.sigma_m;
  data->coarse_factor = options_.coarse_factor;
  if (reference_points.size() >= static_cast<std::size_t>(options_.min_points)) {
    data->field =
        internal::BuildLikelihoodGrid(reference_points, options_.resolution_m, options_.sigma_m);
    data->bound = internal::SlidingMax(data->field, options_.coarse_factor);
  }
  ScanReference r;
  r.data_ = std::move(data);
  return r;
}

namespace {

// True, with the message in s, when either side has fewer than min_points.
bool TooFewPoints(std::size_t scan_points,
                  std::size_t reference_points,
                  int min_points,
                  ScanMatchSummary* s) {
  const auto min = static_cast<std::size_t>(min_points);
  if (scan_points >= min && reference_points >= min) return false;
  std::ostringstream out;
  out << scan_points << " scan points and " << reference_points
      << " reference points, need at least " << min << " each";
  s->message = out.str();
  return true;
}

}  // namespace

ScanMatchSummary ScanMatcher::Match(const ScanReference& reference,
                                    const std::vector<Eigen::Vector2d>& points,
                                    const Pose2& T_ref_scan_guess) const {
  if (reference.empty()) throw InputError("ScanMatcher::Match: the reference is empty");
  const ScanReference::Data& r = *reference.data_;
  if (r.resolution_m != options_.resolution_m || r.sigma_m != options_.sigma_m ||
      r.coarse_factor != options_.coarse_factor) {
    throw InputError("ScanMatcher::Match: the reference was prepared with resolution_m " +
                     FormatNumber(r.resolution_m) + ", sigma_m " + FormatNumber(r.sigma_m) +
                     ", coarse_factor " + std::to_string(r.coarse_factor) +
                     " but this matcher has " + FormatNumber(options_.resolution_m) + ", " +
                     FormatNumber(options_.sigma_m) + ", " +
                     std::to_string(options_.coarse_factor));
  }
  CheckMatchInput({}, points, T_ref_scan_guess);
  ScanMatchSummary s;
  s.points = points.size();
  s.T_ref_scan = T_ref_scan_guess;
  if (TooFewPoints(points.size(), r.points.size(), options_.min_points, &s)) return s;
  return MatchInField(r.field, &r.bound, r.points, points, T_ref_scan_guess);
}

ScanMatchSummary ScanMatcher::Match(const std::vector<Eigen::Vector2d>& reference_points,
                                    const std::vector<Eigen::Vector2d>& points,
                                    const Pose2& T_ref_scan_guess) const {
  CheckMatchInput(reference_points, points, T_ref_scan_guess);
  ScanMatchSummary s;
  s.points = points.size();
  s.T_ref_scan = T_ref_scan_guess;
  const auto min_points = static_cast<std::size_t>(options_.min_points);
  if (TooFewPoints(points.size(), reference_points.size(), options_.min_points, &s)) return s;
  // Only reference points the scan can reach within the window shape the field.
  const std::vector<Eigen::Vector2d> reference =
      internal::ReferenceWithinReach(reference_points, points, T_ref_scan_guess, options_);
  if (reference.size() < min_points) {
    std::ostringstream out;
    out << "only " << reference.size() << " reference points within reach of the scan, need "
        << min_points;
    s.message = out.str();
    return s;
  }
  const internal::LikelihoodGrid field =
      internal::BuildLikelihoodGrid(reference, options_.resolution_m, options_.sigma_m);
  return MatchInField(field, nullptr, reference_points, points, T_ref_scan_guess);
}

ScanMatchSummary ScanMatcher::MatchInField(const internal::LikelihoodGrid& field,
                                           const internal::LikelihoodGrid* bound,
                                           const std::vector<Eigen::Vector2d>& reference_points,
                                           const std::vector<Eigen::Vector2d>& points,
                                           const Pose2& T_ref_scan_guess) const {
  ScanMatchSummary s;
  s.points = points.size();
  const internal::CorrelativeMatch correlative =
      bound != nullptr
          ? internal::CorrelativeSearch(field, *bound, points, T_ref_scan_guess, options_)
          : internal::CorrelativeSearch(field, points, T_ref_scan_guess, options_);
  s.candidates_scored = correlative.candidates_scored;
  s.blocks_pruned = correlative.blocks_pruned;
  s.correlative_score = correlative.field_sum / points.size();
  s.T_ref_scan = correlative.T_ref_scan;
  s.score = s.correlative_score;
  s.ok = true;
  if (!options_.refine) {
    s.message = "correlative search only";
    return s;
  }

  internal::ScanRefinement refinement(field, points);
  const internal::RefinedMatch refined = refinement.Refine(correlative.T_ref_scan, options_);
  s.refine_iterations = refined.iterations;
  s.refine_converged = refined.converged;
  s.T_ref_scan = refined.T_ref_scan;
  s.score = refined.score;
  s.message = refined.message;

  // The variance cap of ScanMatchSummary::covariance (scan_matcher.h).
  constexpr double kMaxVariance = 1e6;
  const internal::MatchCovariance covariance =
      options_.covariance == ScanCovariance::kPointToLine
          ? internal::PointToLineCovariance(reference_points,
                                            points,
                                            s.T_ref_scan,
                                            options_.sigma_m,
                                            options_.resolution_m,
                                            kMaxVariance)
          : internal::CostHessianCovariance(
                [&refinement](const std::array<double, 3>& x) { return refinement.Cost(x); },
                refined.pose,
                options_.sigma_m,
                options_.angular_step_rad,
                points.size(),
                kMaxVariance);
  if (covariance.computed) {
    s.covariance = covariance.covariance;
    s.covariance_from_hessian = covariance.from_hessian;
  }
  return s;
}

}  // namespace bcm::estimation
