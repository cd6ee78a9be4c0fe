#include "slam/correlative_search.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <utility>

namespace bcm::estimation::internal {

LikelihoodGrid BuildLikelihoodGrid(const std::vector<Eigen::Vector2d>& reference,
                                   double resolution,
                                   double sigma) {
  Eigen::Vector2d lo = reference.front(), hi = reference.front();
  for (const auto& p : reference) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double margin = 4.0 * sigma + 2.0 * resolution;
  LikelihoodGrid f;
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

LikelihoodGrid SlidingMax(const LikelihoodGrid& f, int k) {
  // Same geometry as f; values filled below (no copy of f's values).
  auto like = [&f] {
    LikelihoodGrid g;
    g.origin_x = f.origin_x;
    g.origin_y = f.origin_y;
    g.resolution = f.resolution;
    g.width = f.width;
    g.height = f.height;
    g.values.resize(f.values.size());
    return g;
  };
  LikelihoodGrid rows = like();
  for (int iy = 0; iy < f.height; ++iy) {
    for (int ix = 0; ix < f.width; ++ix) {
      double m = 0.0;
      for (int a = 0; a < k; ++a) m = std::max(m, f.At(ix + a, iy));
      rows.values[static_cast<std::size_t>(iy) * f.width + ix] = m;
    }
  }
  LikelihoodGrid out = like();
  for (int iy = 0; iy < f.height; ++iy) {
    for (int ix = 0; ix < f.width; ++ix) {
      double m = 0.0;
      for (int b = 0; b < k; ++b) m = std::max(m, rows.At(ix, iy + b));
      out.values[static_cast<std::size_t>(iy) * f.width + ix] = m;
    }
  }
  return out;
}

std::vector<Eigen::Vector2d> ReferenceWithinReach(
    const std::vector<Eigen::Vector2d>& reference_points,
    const std::vector<Eigen::Vector2d>& points,
    const Pose2& T_ref_scan_guess,
    const ScanMatcher::Options& options) {
  double max_range = 0.0;
  for (const auto& p : points) max_range = std::max(max_range, p.norm());
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (double dtheta : {-options.search_window_rad, 0.0, options.search_window_rad}) {
    const Pose2 T(T_ref_scan_guess.translation(), T_ref_scan_guess.theta() + dtheta);
    for (const auto& p : points) {
      const Eigen::Vector2d q = T * p;
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  }
  const double reach = options.search_window_m + 4.0 * options.sigma_m + options.resolution_m +
                       max_range * (1.0 - std::cos(options.search_window_rad / 2.0));
  lo.array() -= reach;
  hi.array() += reach;
  std::vector<Eigen::Vector2d> reference;
  reference.reserve(reference_points.size());
  for (const auto& p : reference_points) {
    if ((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all()) reference.push_back(p);
  }
  return reference;
}

namespace {

// The search grid: angles guess.theta + j * step for j in [-n_theta,
// n_theta], translation cells (ix, iy) in [0, span)^2 at guess.t +
// (ix - n_xy, iy - n_xy) * resolution, grouped in blocks of k x k cells.
struct SearchWindow {
  int n_theta = 0, n_xy = 0, span = 0, blocks = 0, k = 1;
  // The prior toward the guess, in units of the summed field (n points):
  // penalty(ix, iy, j) = n (w_t |dt|^2 + w_r dtheta^2).
  double w_t = 0.0, w_r = 0.0;

  SearchWindow(const ScanMatcher::Options& options, std::size_t n) {
    const double res = options.resolution_m;
    k = options.coarse_factor;
    n_theta = static_cast<int>(std::floor(options.search_window_rad / options.angular_step_rad));
    n_xy = static_cast<int>(std::lround(options.search_window_m / res));
    span = 2 * n_xy + 1;
    blocks = (span + k - 1) / k;
    w_t = options.translation_delta_cost * n * res * res;
    w_r = options.rotation_delta_cost * n * options.angular_step_rad * options.angular_step_rad;
  }

  double Penalty(int j, int ix, int iy) const {
    const double dx = ix - n_xy, dy = iy - n_xy;
    return w_t * (dx * dx + dy * dy) + w_r * j * j;
  }

  // The smallest |d| over cells [b k, b k + k) of one axis, d = cell - n_xy.
  int Nearest(int b) const {
    const int lo = b * k - n_xy, hi = std::min(b * k + k, span) - 1 - n_xy;
    return lo > 0 ? lo : (hi < 0 ? -hi : 0);
  }
};

// One cell offset per scan point and angle: the point's field cell at the
// window's corner translation (ix = iy = 0).
using AngleCells = std::vector<std::vector<std::pair<int, int>>>;

AngleCells ScanCells(const LikelihoodGrid& field,
                     const std::vector<Eigen::Vector2d>& points,
                     const Pose2& T_ref_scan_guess,
                     const ScanMatcher::Options& options,
                     const SearchWindow& window) {
  const double res = options.resolution_m;
  AngleCells cells(2 * window.n_theta + 1);
  for (int j = -window.n_theta; j <= window.n_theta; ++j) {
    const Pose2 T(T_ref_scan_guess.translation(),
                  T_ref_scan_guess.theta() + j * options.angular_step_rad);
    auto& c = cells[j + window.n_theta];
    c.reserve(points.size());
    for (const auto& p : points) {
      const Eigen::Vector2d q = T * p;
      c.emplace_back(static_cast<int>(std::lround((q.x() - field.origin_x) / res)) - window.n_xy,
                     static_cast<int>(std::lround((q.y() - field.origin_y) / res)) - window.n_xy);
    }
  }
  return cells;
}

struct Candidate {
  double bound;
  int angle, bx, by;
};

// Every block of every angle with an upper bound of the penalised score of
// the poses in it.
std::vector<Candidate> BlockBounds(const LikelihoodGrid& bound,
                                   const AngleCells& cells,
                                   const SearchWindow& window) {
  const int k = window.k;
  std::vector<Candidate> candidates;
  candidates.reserve(cells.size() * window.blocks * window.blocks);
  for (int j = -window.n_theta; j <= window.n_theta; ++j) {
    const auto& c = cells[j + window.n_theta];
    for (int by = 0; by < window.blocks; ++by) {
      for (int bx = 0; bx < window.blocks; ++bx) {
        double sum = 0.0;
        for (const auto& [cx, cy] : c) sum += bound.At(cx + bx * k, cy + by * k);
        const double nx = window.Nearest(bx), ny = window.Nearest(by);
        sum -= window.w_t * (nx * nx + ny * ny) + window.w_r * j * j;
        candidates.push_back({sum, j, bx, by});
      }
    }
  }
  return candidates;
}

}  // namespace

CorrelativeMatch CorrelativeSearch(const LikelihoodGrid& field,
                                   const std::vector<Eigen::Vector2d>& points,
                                   const Pose2& T_ref_scan_guess,
                                   const ScanMatcher::Options& options) {
  return CorrelativeSearch(
      field, SlidingMax(field, options.coarse_factor), points, T_ref_scan_guess, options);
}

CorrelativeMatch CorrelativeSearch(const LikelihoodGrid& field,
                                   const LikelihoodGrid& bound,
                                   const std::vector<Eigen::Vector2d>& points,
                                   const Pose2& T_ref_scan_guess,
                                   const ScanMatcher::Options& options) {
  const SearchWindow window(options, points.size());
  const int k = window.k, n_xy = window.n_xy, span = window.span;
  const AngleCells cells = ScanCells(field, points, T_ref_scan_guess, options, window);
  std::vector<Candidate> candidates = BlockBounds(bound, cells, window);
  CorrelativeMatch match;
  // Blocks in decreasing bound, from a heap: the search usually stops after
  // a few, so sorting them all would be wasted.
  const auto lower = [](const Candidate& a, const Candidate& b) { return a.bound < b.bound; };
  std::make_heap(candidates.begin(), candidates.end(), lower);
  double best = -std::numeric_limits<double>::infinity();
  int best_j = 0, best_ix = n_xy, best_iy = n_xy;
  for (std::size_t ci = 0; ci < candidates.size(); ++ci) {
    std::pop_heap(candidates.begin(), candidates.end() - ci, lower);
    const Candidate cand = candidates[candidates.size() - 1 - ci];
    if (cand.bound <= best) {
      match.blocks_pruned = candidates.size() - ci;
      break;
    }
    const auto& c = cells[cand.angle + window.n_theta];
    for (int b = 0; b < k; ++b) {
      const int iy = cand.by * k + b;
      if (iy >= span) break;
      for (int a = 0; a < k; ++a) {
        const int ix = cand.bx * k + a;
        if (ix >= span) break;
        double sum = 0.0;
        for (const auto& [cx, cy] : c) sum += field.At(cx + ix, cy + iy);
        ++match.candidates_scored;
        const double value = sum - window.Penalty(cand.angle, ix, iy);
        // Ties go to the smaller motion from the guess.
        const bool better =
            value > best ||
            (value == best &&
             std::abs(cand.angle) + std::abs(ix - n_xy) + std::abs(iy - n_xy) <
                 std::abs(best_j) + std::abs(best_ix - n_xy) + std::abs(best_iy - n_xy));
        if (better) {
          best = value;
          match.field_sum = sum;
          best_j = cand.angle;
          best_ix = ix;
          best_iy = iy;
        }
      }
    }
  }
  match.T_ref_scan =
      Pose2(T_ref_scan_guess.translation() +
                Eigen::Vector2d(best_ix - n_xy, best_iy - n_xy) * options.resolution_m,
            T_ref_scan_guess.theta() + best_j * options.angular_step_rad);
  return match;
}

}  // namespace bcm::estimation::internal
