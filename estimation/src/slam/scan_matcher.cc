#include "bcm/estimation/slam/scan_matcher.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Dense>
#include <ceres/ceres.h>
#include <ceres/cubic_interpolation.h>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"

namespace bcm::estimation {

bool ScanFilterOptions::IsValid(std::string* why) const {
  OptionCheck check(why);
  check.NonNegative("min_range_m", min_range_m);
  check.Rule(max_range_m > min_range_m,
             "max_range_m",
             max_range_m,
             "must be > min_range_m " + ValueText(min_range_m));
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

// A row-major grid over the plane; cell (ix, iy) holds the value at
// (origin_x + ix * resolution, origin_y + iy * resolution).
struct Field {
  double origin_x = 0.0, origin_y = 0.0, resolution = 1.0;
  int width = 0, height = 0;
  std::vector<double> values;
  double At(int ix, int iy) const {
    if (ix < 0 || iy < 0 || ix >= width || iy >= height) return 0.0;
    return values[static_cast<std::size_t>(iy) * width + ix];
  }
};

Field BuildLikelihoodField(const std::vector<Eigen::Vector2d>& reference,
                           double resolution,
                           double sigma) {
  Eigen::Vector2d lo = reference.front(), hi = reference.front();
  for (const auto& p : reference) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double margin = 4.0 * sigma + 2.0 * resolution;
  Field f;
  f.resolution = resolution;
  f.origin_x = lo.x() - margin;
  f.origin_y = lo.y() - margin;
  f.width = static_cast<int>(std::ceil((hi.x() - lo.x() + 2 * margin) / resolution)) + 1;
  f.height = static_cast<int>(std::ceil((hi.y() - lo.y() + 2 * margin) / resolution)) + 1;
  f.values.assign(static_cast<std::size_t>(f.width) * f.height, 0.0);
  const int radius = static_cast<int>(std::ceil(3.0 * sigma / resolution));
  const double inv_two_sigma2 = 1.0 / (2.0 * sigma * sigma);
  // The Gaussian is separable: exp(-(dx^2 + dy^2) / 2 sigma^2) = gx(dx) gy(dy),
  // 2 (2 radius + 1) exponentials per point instead of (2 radius + 1)^2.
  std::vector<double> gx(2 * radius + 1), gy(2 * radius + 1);
  for (const auto& p : reference) {
    const double cx = (p.x() - f.origin_x) / resolution, cy = (p.y() - f.origin_y) / resolution;
    const int ix0 = static_cast<int>(std::lround(cx)), iy0 = static_cast<int>(std::lround(cy));
    for (int d = -radius; d <= radius; ++d) {
      const double dx = (ix0 + d - cx) * resolution, dy = (iy0 + d - cy) * resolution;
      gx[d + radius] = std::exp(-dx * dx * inv_two_sigma2);
      gy[d + radius] = std::exp(-dy * dy * inv_two_sigma2);
    }
    for (int iy = std::max(0, iy0 - radius); iy <= std::min(f.height - 1, iy0 + radius); ++iy) {
      const double wy = gy[iy - iy0 + radius];
      double* row = &f.values[static_cast<std::size_t>(iy) * f.width];
      for (int ix = std::max(0, ix0 - radius); ix <= std::min(f.width - 1, ix0 + radius); ++ix) {
        row[ix] = std::max(row[ix], wy * gx[ix - ix0 + radius]);
      }
    }
  }
  return f;
}

// P(ix, iy) = max over a, b in [0, k) of F(ix + a, iy + b): an upper bound of
// the field over a k x k block of translations.
Field SlidingMax(const Field& f, int k) {
  // Same geometry as f; values filled below (no copy of f's values).
  auto like = [&f] {
    Field g;
    g.origin_x = f.origin_x;
    g.origin_y = f.origin_y;
    g.resolution = f.resolution;
    g.width = f.width;
    g.height = f.height;
    g.values.resize(f.values.size());
    return g;
  };
  Field rows = like();
  for (int iy = 0; iy < f.height; ++iy) {
    for (int ix = 0; ix < f.width; ++ix) {
      double m = 0.0;
      for (int a = 0; a < k; ++a) m = std::max(m, f.At(ix + a, iy));
      rows.values[static_cast<std::size_t>(iy) * f.width + ix] = m;
    }
  }
  Field out = like();
  for (int iy = 0; iy < f.height; ++iy) {
    for (int ix = 0; ix < f.width; ++ix) {
      double m = 0.0;
      for (int b = 0; b < k; ++b) m = std::max(m, rows.At(ix, iy + b));
      out.values[static_cast<std::size_t>(iy) * f.width + ix] = m;
    }
  }
  return out;
}

using Interpolator = ceres::BiCubicInterpolator<ceres::Grid2D<double, 1>>;

// r_i = 1 - F(T_ref_scan * p_i) for every scan point: zero where the point
// lies on the reference. One block for all points, so that the rotation is
// evaluated once per evaluation, not once per point.
struct FieldResidual {
  const Interpolator* field;
  const std::vector<Eigen::Vector2d>* points;
  double origin_x, origin_y, inv_resolution;
  template <typename T>
  bool operator()(const T* pose, T* residual) const {
    using std::cos;
    using std::sin;
    const T c = cos(pose[2]), s = sin(pose[2]);
    for (std::size_t i = 0; i < points->size(); ++i) {
      const double px = (*points)[i].x(), py = (*points)[i].y();
      const T x = c * px - s * py + pose[0];
      const T y = s * px + c * py + pose[1];
      T value;
      field->Evaluate((y - origin_y) * inv_resolution, (x - origin_x) * inv_resolution, &value);
      residual[i] = 1.0 - value;
    }
    return true;
  }
};

// Mean of the bicubic field over the transformed points: the score the
// refinement and the grid optimum are compared by (the grid score itself
// is quantised to cells).
double MeanInterpolated(const Interpolator& field,
                        const Field& f,
                        const std::vector<Eigen::Vector2d>& points,
                        const Pose2& T) {
  double sum = 0.0;
  for (const auto& p : points) {
    const Eigen::Vector2d q = T * p;
    double v = 0.0;
    field.Evaluate((q.y() - f.origin_y) / f.resolution, (q.x() - f.origin_x) / f.resolution, &v);
    sum += v;
  }
  return sum / points.size();
}

// ScanCovariance::kPointToLine (scan_matcher.h).
void PointToLineCovariance(const std::vector<Eigen::Vector2d>& reference,
                           const std::vector<Eigen::Vector2d>& points,
                           const Pose2& T,
                           double sigma,
                           double resolution,
                           double max_variance,
                           ScanMatchSummary* s) {
  const double radius = 3.0 * sigma;
  // Reference points hashed by cells of size `radius`: the neighbours of q
  // are in the 3 x 3 cells around q's.
  auto cell_of = [radius](double v) { return static_cast<std::int64_t>(std::floor(v / radius)); };
  auto cell_key = [](std::int64_t ix, std::int64_t iy) {
    return static_cast<std::int64_t>(static_cast<std::uint64_t>(ix) << 32) ^ (iy & 0xffffffffLL);
  };
  std::unordered_map<std::int64_t, std::vector<std::size_t>> cells;
  for (std::size_t i = 0; i < reference.size(); ++i) {
    cells[cell_key(cell_of(reference[i].x()), cell_of(reference[i].y()))].push_back(i);
  }
  const double c = std::cos(T.theta()), sn = std::sin(T.theta());
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  double sum_d2 = 0.0;
  std::size_t lines = 0;
  std::vector<Eigen::Vector2d> near;
  for (const auto& p : points) {
    const Eigen::Vector2d q = T * p;
    near.clear();
    const std::int64_t cx = cell_of(q.x()), cy = cell_of(q.y());
    for (std::int64_t dy = -1; dy <= 1; ++dy) {
      for (std::int64_t dx = -1; dx <= 1; ++dx) {
        const auto it = cells.find(cell_key(cx + dx, cy + dy));
        if (it == cells.end()) continue;
        for (std::size_t i : it->second) {
          if ((reference[i] - q).squaredNorm() <= radius * radius) near.push_back(reference[i]);
        }
      }
    }
    if (near.size() < 3) continue;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& r : near) mean += r;
    mean /= static_cast<double>(near.size());
    Eigen::Matrix2d spread = Eigen::Matrix2d::Zero();
    for (const auto& r : near) spread += (r - mean) * (r - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> e(spread);
    if (e.info() != Eigen::Success || !(e.eigenvalues()(1) > 0.0) ||
        e.eigenvalues()(0) > 0.1 * e.eigenvalues()(1)) {
      continue;  // not a line: a corner, clutter or a single point
    }
    const Eigen::Vector2d n = e.eigenvectors().col(0);
    const double d = n.dot(q - mean);
    if (std::abs(d) > 2.0 * sigma) continue;
    // d(q)/d(x, y, theta) = [I, dR/dtheta p].
    const Eigen::Vector3d j(
        n.x(), n.y(), n.dot(Eigen::Vector2d(-sn * p.x() - c * p.y(), c * p.x() - sn * p.y())));
    M += j * j.transpose();
    sum_d2 += d * d;
    ++lines;
  }
  if (lines < 4 || !M.allFinite()) return;  // the covariance stays at the cap
  const double s2 =
      std::max(sum_d2 / static_cast<double>(lines - 3), 0.01 * resolution * resolution);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(M);
  if (eig.info() != Eigen::Success) return;
  const double min_info = s2 / max_variance;
  const Eigen::Vector3d lambda = eig.eigenvalues().cwiseMax(min_info);
  const Eigen::Matrix3d V = eig.eigenvectors();
  const Eigen::Matrix3d cov = s2 * V * lambda.cwiseInverse().asDiagonal() * V.transpose();
  if (!cov.allFinite()) return;
  s->covariance = 0.5 * (cov + cov.transpose());
  s->covariance_from_hessian = (eig.eigenvalues().array() >= min_info).all();
}

}  // namespace

ScanMatchSummary ScanMatcher::Match(const std::vector<Eigen::Vector2d>& reference_points,
                                    const std::vector<Eigen::Vector2d>& points,
                                    const Pose2& T_ref_scan_guess) const {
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
  ScanMatchSummary s;
  s.points = points.size();
  s.T_ref_scan = T_ref_scan_guess;
  const auto min_points = static_cast<std::size_t>(options_.min_points);
  if (points.size() < min_points || reference_points.size() < min_points) {
    std::ostringstream out;
    out << points.size() << " scan points and " << reference_points.size()
        << " reference points, need at least " << min_points << " each";
    s.message = out.str();
    return s;
  }
  const double res = options_.resolution_m;
  // Only reference points the scan can reach within the window shape the
  // field: the box of the scan at the guess and at both window angles, grown
  // by the window, the field's reach (4 sigma), one cell, and the sagitta of
  // the arcs between those angles. Exact: what is cut is farther than 4
  // sigma from every scan point of every searched pose.
  double max_range = 0.0;
  for (const auto& p : points) max_range = std::max(max_range, p.norm());
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (double dtheta : {-options_.search_window_rad, 0.0, options_.search_window_rad}) {
    const Pose2 T(T_ref_scan_guess.translation(), T_ref_scan_guess.theta() + dtheta);
    for (const auto& p : points) {
      const Eigen::Vector2d q = T * p;
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  }
  const double reach = options_.search_window_m + 4.0 * options_.sigma_m + res +
                       max_range * (1.0 - std::cos(options_.search_window_rad / 2.0));
  lo.array() -= reach;
  hi.array() += reach;
  std::vector<Eigen::Vector2d> reference;
  reference.reserve(reference_points.size());
  for (const auto& p : reference_points) {
    if ((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all()) reference.push_back(p);
  }
  if (reference.size() < min_points) {
    std::ostringstream out;
    out << "only " << reference.size() << " reference points within reach of the scan, need "
        << min_points;
    s.message = out.str();
    return s;
  }
  const Field field = BuildLikelihoodField(reference, res, options_.sigma_m);
  const int k = options_.coarse_factor;
  const Field bound = SlidingMax(field, k);

  // Search grid: angles guess.theta + j * step, translations guess.t + (ix, iy) * res.
  const int n_theta =
      static_cast<int>(std::floor(options_.search_window_rad / options_.angular_step_rad));
  const int n_xy = static_cast<int>(std::lround(options_.search_window_m / res));
  const int span = 2 * n_xy + 1;
  const int blocks = (span + k - 1) / k;
  const std::size_t n = points.size();
  std::vector<std::vector<std::pair<int, int>>> cells(2 * n_theta + 1);
  // The prior toward the guess, in units of the summed field (n points):
  // penalty(ix, iy, j) = n (w_t |dt|^2 + w_r dtheta^2).
  const double w_t = options_.translation_delta_cost * n * res * res;
  const double w_r =
      options_.rotation_delta_cost * n * options_.angular_step_rad * options_.angular_step_rad;
  auto penalty = [&](int j, int ix, int iy) {
    const double dx = ix - n_xy, dy = iy - n_xy;
    return w_t * (dx * dx + dy * dy) + w_r * j * j;
  };
  // The smallest |d| over cells [b k, b k + k) of one axis, d = cell - n_xy.
  auto nearest = [&](int b) {
    const int lo = b * k - n_xy, hi = std::min(b * k + k, span) - 1 - n_xy;
    return lo > 0 ? lo : (hi < 0 ? -hi : 0);
  };
  struct Candidate {
    double bound;
    int angle, bx, by;
  };
  std::vector<Candidate> candidates;
  candidates.reserve(cells.size() * blocks * blocks);
  for (int j = -n_theta; j <= n_theta; ++j) {
    const Pose2 T(T_ref_scan_guess.translation(),
                  T_ref_scan_guess.theta() + j * options_.angular_step_rad);
    auto& c = cells[j + n_theta];
    c.reserve(n);
    for (const auto& p : points) {
      const Eigen::Vector2d q = T * p;
      c.emplace_back(static_cast<int>(std::lround((q.x() - field.origin_x) / res)) - n_xy,
                     static_cast<int>(std::lround((q.y() - field.origin_y) / res)) - n_xy);
    }
    for (int by = 0; by < blocks; ++by) {
      for (int bx = 0; bx < blocks; ++bx) {
        double sum = 0.0;
        for (const auto& [cx, cy] : c) sum += bound.At(cx + bx * k, cy + by * k);
        // An upper bound of the penalised score of every pose in the block.
        const double nx = nearest(bx), ny = nearest(by);
        sum -= w_t * (nx * nx + ny * ny) + w_r * j * j;
        candidates.push_back({sum, j, bx, by});
      }
    }
  }
  // Blocks in decreasing bound, from a heap: the search usually stops after
  // a few, so sorting them all would be wasted.
  const auto lower = [](const Candidate& a, const Candidate& b) { return a.bound < b.bound; };
  std::make_heap(candidates.begin(), candidates.end(), lower);
  double best = -std::numeric_limits<double>::infinity();
  double best_sum = 0.0;
  int best_j = 0, best_ix = n_xy, best_iy = n_xy;
  for (std::size_t ci = 0; ci < candidates.size(); ++ci) {
    std::pop_heap(candidates.begin(), candidates.end() - ci, lower);
    const Candidate cand = candidates[candidates.size() - 1 - ci];
    if (cand.bound <= best) {
      s.blocks_pruned = candidates.size() - ci;
      break;
    }
    const auto& c = cells[cand.angle + n_theta];
    for (int b = 0; b < k; ++b) {
      const int iy = cand.by * k + b;
      if (iy >= span) break;
      for (int a = 0; a < k; ++a) {
        const int ix = cand.bx * k + a;
        if (ix >= span) break;
        double sum = 0.0;
        for (const auto& [cx, cy] : c) sum += field.At(cx + ix, cy + iy);
        ++s.candidates_scored;
        const double value = sum - penalty(cand.angle, ix, iy);
        // Ties go to the smaller motion from the guess.
        const bool better =
            value > best ||
            (value == best &&
             std::abs(cand.angle) + std::abs(ix - n_xy) + std::abs(iy - n_xy) <
                 std::abs(best_j) + std::abs(best_ix - n_xy) + std::abs(best_iy - n_xy));
        if (better) {
          best = value;
          best_sum = sum;
          best_j = cand.angle;
          best_ix = ix;
          best_iy = iy;
        }
      }
    }
  }
  const Pose2 correlative(
      T_ref_scan_guess.translation() + Eigen::Vector2d(best_ix - n_xy, best_iy - n_xy) * res,
      T_ref_scan_guess.theta() + best_j * options_.angular_step_rad);
  s.correlative_score = best_sum / n;
  s.T_ref_scan = correlative;
  s.score = s.correlative_score;
  s.ok = true;
  if (!options_.refine) {
    s.message = "correlative search only";
    return s;
  }

  // Ceres refinement against the bicubic field.
  const ceres::Grid2D<double, 1> grid(field.values.data(), 0, field.height, 0, field.width);
  const Interpolator interpolator(grid);
  double pose[3] = {correlative.x(), correlative.y(), correlative.theta()};
  ceres::Problem problem;
  problem.AddResidualBlock(
      new ceres::AutoDiffCostFunction<FieldResidual, ceres::DYNAMIC, 3>(
          new FieldResidual{&interpolator, &points, field.origin_x, field.origin_y, 1.0 / res},
          static_cast<int>(points.size())),
      nullptr,
      pose);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options_.max_refine_iterations;
  so.logging_type = ceres::SILENT;
  so.num_threads = 1;
  ceres::Solver::Summary cs;
  ceres::Solve(so, &problem, &cs);
  s.refine_iterations = static_cast<int>(cs.iterations.size()) - 1;
  s.refine_converged = cs.termination_type == ceres::CONVERGENCE;
  const Pose2 refined(pose[0], pose[1], pose[2]);
  const double refined_score = MeanInterpolated(interpolator, field, points, refined);
  const double start_score = MeanInterpolated(interpolator, field, points, correlative);
  // The refinement must stay within the search cell it started from and not
  // lose score; otherwise the grid optimum is the answer.
  const bool stayed =
      (refined.translation() - correlative.translation()).norm() <= 2.0 * res &&
      std::abs(WrapAngle(refined.theta() - correlative.theta())) <= 2.0 * options_.angular_step_rad;
  if (cs.IsSolutionUsable() && stayed && refined_score >= start_score - 1e-9) {
    s.T_ref_scan = refined;
    s.score = refined_score;
    s.message = "refined";
  } else {
    pose[0] = correlative.x();
    pose[1] = correlative.y();
    pose[2] = correlative.theta();
    s.score = start_score;
    s.message = stayed ? "refinement lost score; kept the grid optimum"
                       : "refinement left the search cell; kept the grid optimum";
  }
  // Each direction's variance is capped at kMaxVariance: a direction the
  // scan does not constrain (along a corridor) gets the cap, the others keep
  // their values.
  constexpr double kMaxVariance = 1e6;
  if (options_.covariance == ScanCovariance::kPointToLine) {
    PointToLineCovariance(reference_points,
                          points,
                          s.T_ref_scan,
                          options_.sigma_m,
                          options_.resolution_m,
                          kMaxVariance,
                          &s);
    return s;
  }
  // Covariance: the Laplace approximation sigma^2 H^-1 of the cost
  // C = 1/2 sum (1 - F)^2 at the final pose, H its full Hessian by central
  // differences. Not the Gauss-Newton J^T J: on a perfect fit every point
  // sits on a peak of F where the gradient, and so J, vanishes; the
  // curvature term carries the information.
  // Steps of one field width: wider than the ripple of the field between
  // reference points (a few cm), which a smaller step would measure instead
  // of the curvature of the fit.
  const double h[3] = {options_.sigma_m, options_.sigma_m, 2.0 * options_.angular_step_rad};
  const double base[3] = {pose[0], pose[1], pose[2]};
  auto cost_at = [&](int i, double si, int j, double sj) {
    double x[3] = {base[0], base[1], base[2]};
    if (i >= 0) x[i] += si * h[i];
    if (j >= 0) x[j] += sj * h[j];
    pose[0] = x[0];
    pose[1] = x[1];
    pose[2] = x[2];
    double c = 0.0;
    problem.Evaluate(ceres::Problem::EvaluateOptions(), &c, nullptr, nullptr, nullptr);
    return c;
  };
  const double c0 = cost_at(-1, 0, -1, 0);
  Eigen::Matrix3d H;
  for (int i = 0; i < 3; ++i) {
    H(i, i) = (cost_at(i, 1, -1, 0) - 2 * c0 + cost_at(i, -1, -1, 0)) / (h[i] * h[i]);
    for (int j = i + 1; j < 3; ++j) {
      H(i, j) = H(j, i) = (cost_at(i, 1, j, 1) - cost_at(i, 1, j, -1) - cost_at(i, -1, j, 1) +
                           cost_at(i, -1, j, -1)) /
                          (4 * h[i] * h[j]);
    }
  }
  const double sigma2 = std::max(2.0 * c0 / std::max<double>(1.0, n - 3.0), 1e-6);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(H);
  if (H.allFinite() && eig.info() == Eigen::Success) {
    const Eigen::Vector3d lambda = eig.eigenvalues().cwiseMax(sigma2 / kMaxVariance);
    const Eigen::Matrix3d V = eig.eigenvectors();
    const Eigen::Matrix3d c = sigma2 * V * lambda.cwiseInverse().asDiagonal() * V.transpose();
    if (c.allFinite()) {
      s.covariance = 0.5 * (c + c.transpose());
      s.covariance_from_hessian = (eig.eigenvalues().array() >= sigma2 / kMaxVariance).all();
    }
  }
  return s;
}

}  // namespace bcm::estimation
