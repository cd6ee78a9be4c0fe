// 2D laser scan matching: the front end's relative-pose measurement. A scan
// (points in its laser frame) is aligned with a reference (one scan or a
// local submap, as points in the reference frame) in two stages:
//
//  1. correlative search (Olson 2009, as in Cartographer's real-time
//     correlative matcher): a likelihood field of the reference (each cell
//     exp(-d^2 / 2 sigma^2), d the distance to the nearest reference point)
//     is scored over a grid of (x, y, theta) in a window around the initial
//     guess, exhaustively but with a one-level branch and bound: for each
//     angle, blocks of coarse_factor x coarse_factor translations are scored
//     first with a sliding-max field, an upper bound of every translation in
//     the block, and only blocks whose bound beats the best score so far are
//     expanded. The result is the global optimum of the grid search.
//  2. Ceres refinement: least squares on 1 - F(T p_i) over the points, F the
//     field interpolated bicubically (ceres::BiCubicInterpolator), from the
//     correlative optimum (as Cartographer's ceres_scan_matcher_2d).
//
// The result is T_ref_scan (the scan's pose in the reference frame) with a
// covariance from the Hessian of the refinement cost (Laplace approximation).
// Preprocessing (PreprocessScan) removes no-return and out-of-range beams
// and thins the points with a voxel filter, counting each.
//
//   PreprocessedScan ref = PreprocessScan(scan_a, ScanFilterOptions());
//   PreprocessedScan cur = PreprocessScan(scan_b, ScanFilterOptions());
//   ScanMatcher matcher;
//   ScanMatchSummary m = matcher.Match(ref.points, cur.points, T_a_b_odometry);
//   if (m.ok) graph.AddBetween(a, b, m.T_ref_scan, m.covariance.inverse(), ...);
//
// Paper Eq. 14: the scan matcher turns p(z^m_t | R_t, M) into a relative-pose
// factor between the two poses.
#ifndef BCM_ESTIMATION_SLAM_SCAN_MATCHER_H_
#define BCM_ESTIMATION_SLAM_SCAN_MATCHER_H_

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "bcm/estimation/log/laser_scan.h"
#include "bcm/estimation/pose2.h"

namespace bcm::estimation {

namespace internal {
struct LikelihoodGrid;  // the field of the correlative stage (private)
}  // namespace internal

struct ScanFilterOptions {
  // Returns nearer than this are dropped (m). >= 0.
  double min_range_m = 0.1;
  // Returns at or beyond this are dropped (m): far returns are sparse and
  // their angular error is large. > min_range_m.
  double max_range_m = 30.0;
  // Voxel filter cell (m): one point (the centroid) per occupied cell. 0 = off. >= 0.
  double voxel_size_m = 0.05;

  bool IsValid(std::string* why) const;
};

struct ScanFilterSummary {
  std::size_t beams = 0;
  std::size_t no_return = 0;     // at or above the scan's range_max_m, or below its range_min_m
  std::size_t too_near = 0;      // below ScanFilterOptions::min_range_m
  std::size_t too_far = 0;       // at or above ScanFilterOptions::max_range_m
  std::size_t voxel_merged = 0;  // points merged into another by the voxel filter
  std::size_t points = 0;        // kept
};

struct PreprocessedScan {
  std::vector<Eigen::Vector2d> points;  // laser frame (m)
  ScanFilterSummary summary;
};

// Throws InputError if the scan is invalid (ValidateScan) or the options are.
PreprocessedScan PreprocessScan(const LaserScan& scan, const ScanFilterOptions& options);

// How ScanMatcher computes ScanMatchSummary::covariance.
enum class ScanCovariance : int {
  // The Laplace approximation sigma^2 H^-1 of the refinement cost
  // C = 1/2 sum (1 - F)^2, H its Hessian by central differences (steps of
  // sigma_m and 2 angular steps). C is quartic at a perfect fit and flat
  // beyond a few sigma, so the diagonal and the cross differences measure
  // it at different displacements and H can be indefinite: with the online
  // mapper's field (0.1 m cells, sigma 0.1 m) a noise-free room already
  // gives a negative eigenvalue (the covariance then has a direction at the
  // cap and covariance_from_hessian is false).
  kCostHessian = 0,
  // Point-to-line: each scan point at the final pose whose reference
  // neighbours within 3 sigma_m (at least 3) lie on a line (smallest
  // spread eigenvalue under 0.1 of the largest) and whose distance d to
  // that line is at most 2 sigma_m contributes J^T n n^T J (n the line's
  // normal, J = d(point)/d(x, y, theta)); the covariance is
  // s^2 (sum J^T n n^T J)^-1 with s^2 = sum d^2 / (lines - 3), at least
  // (resolution_m / 10)^2. Positive semi-definite by construction; loose
  // only along a direction no line constrains (a corridor's axis), which
  // gets the cap. Points at corners, on clutter or off the map take no
  // part.
  kPointToLine = 1,
};

struct ScanMatchSummary {
  bool ok = false;   // a pose was found (false: too few points, message says why)
  Pose2 T_ref_scan;  // the scan's pose in the reference frame
  // Covariance of (x, y, theta) of T_ref_scan (m^2, rad^2), by
  // Options::covariance: the Laplace approximation sigma^2 H^-1 of the
  // refinement cost (H its full Hessian by central differences, sigma^2 the
  // residual variance), or the point-to-line form; optimistic either way,
  // the residuals are not independent. The variance in any direction is capped
  // at 1e6 (an unconstrained direction, e.g. along a corridor, gets the cap);
  // Identity * 1e6 if not computable.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity() * 1e6;
  // True when every direction of `covariance` came from a positive
  // curvature (none capped, none defaulted): the cost Hessian
  // (kCostHessian) or the point-to-line information (kPointToLine) at the
  // final pose was positive definite.
  bool covariance_from_hessian = false;
  double correlative_score = 0.0;  // mean field value at the grid optimum, in [0, 1]
  // Mean field value at the final pose, in [0, 1] (bicubic when refined).
  double score = 0.0;
  std::size_t points = 0;
  std::size_t candidates_scored = 0;  // full-resolution poses scored in the search
  std::size_t blocks_pruned = 0;      // coarse blocks cut by the bound
  int refine_iterations = 0;
  bool refine_converged = false;
  std::string message;
  std::string BriefReport() const;
};

// A reference prepared once for many matches (ScanMatcher::Prepare): the
// likelihood field over all of its points and the coarse bound of the
// search, so that scans tracked against the same submap do not rebuild
// them. Cheap to copy (shared, immutable). Matches against it search the
// same window as Match on the points, over a field laid on the whole
// reference rather than the part within reach, so the grid optimum may
// differ by a cell.
class ScanReference {
 public:
  ScanReference();
  bool empty() const;
  std::size_t num_points() const;
  // The field's size in cells (0 x 0 when empty or below min_points).
  int field_width() const;
  int field_height() const;

 private:
  friend class ScanMatcher;
  struct Data;
  std::shared_ptr<const Data> data_;
};

class ScanMatcher {
 public:
  struct Options {
    // Likelihood field cell and search translation step (m). > 0.
    double resolution_m = 0.05;
    // Field width: cells at distance d from the reference score
    // exp(-d^2 / 2 sigma^2) (m). > 0. Measured on the 909 consecutive pairs
    // of the Intel 910-scan log (mean error vs the reference relative pose,
    // odometry 0.059 m / 2.74 deg): sigma 0.03 -> 0.039 m / 0.49 deg,
    // 0.05 -> 0.034 m / 0.48 deg, 0.1 -> 0.035 m / 0.49 deg.
    double sigma_m = 0.05;
    // Search window half-width in x and y around the guess (m). >= 0.
    double search_window_m = 0.5;
    // Search window half-width in theta (rad). In [0, pi].
    double search_window_rad = 0.35;
    // Angular step of the search (rad). > 0.
    double angular_step_rad = 0.01;
    // Translation cells per coarse block (the branch-and-bound level). >= 1.
    int coarse_factor = 4;
    // Run the Ceres refinement after the search.
    bool refine = true;
    // Refinement iterations. >= 1.
    int max_refine_iterations = 25;
    // Fewer points than this: no match (ok false). >= 3.
    int min_points = 20;
    // A prior toward the guess in the correlative search (as Cartographer's
    // real-time correlative matcher): a pose is ranked by its mean field
    // value minus translation_delta_cost * |t - t_guess|^2 (1/m^2) minus
    // rotation_delta_cost * (theta - theta_guess)^2 (1/rad^2). Decides the
    // directions the scan leaves flat (along a corridor) for the guess
    // (odometry) and costs little elsewhere. >= 0; 0 = no prior.
    // ScanMatchSummary::score stays the plain mean field value.
    double translation_delta_cost = 0.0;
    double rotation_delta_cost = 0.0;
    // How the covariance of the result is computed (ScanCovariance).
    ScanCovariance covariance = ScanCovariance::kCostHessian;

    bool IsValid(std::string* why) const;
  };

  ScanMatcher();
  // Throws std::invalid_argument if the options are invalid.
  explicit ScanMatcher(Options options);

  // Aligns `points` (scan frame) with `reference_points` (reference frame),
  // searching around T_ref_scan_guess. Throws InputError for a non-finite
  // guess or point.
  ScanMatchSummary Match(const std::vector<Eigen::Vector2d>& reference_points,
                         const std::vector<Eigen::Vector2d>& points,
                         const Pose2& T_ref_scan_guess) const;

  // The reference prepared for Match below. Throws InputError for a
  // non-finite point. Fewer than Options::min_points points give a
  // reference every match refuses (ok false), as Match does.
  ScanReference Prepare(const std::vector<Eigen::Vector2d>& reference_points) const;

  // Match against a prepared reference; the result as Match above. Throws
  // InputError for an empty reference (default-constructed), a reference
  // prepared with another resolution_m, sigma_m or coarse_factor, or a
  // non-finite guess or point.
  ScanMatchSummary Match(const ScanReference& reference,
                         const std::vector<Eigen::Vector2d>& points,
                         const Pose2& T_ref_scan_guess) const;

  const Options& options() const { return options_; }

 private:
  // Stages 1 and 2 and the covariance on a built field.
  ScanMatchSummary MatchInField(const internal::LikelihoodGrid& field,
                                const internal::LikelihoodGrid* bound,
                                const std::vector<Eigen::Vector2d>& reference_points,
                                const std::vector<Eigen::Vector2d>& points,
                                const Pose2& T_ref_scan_guess) const;

  Options options_;
};

}  // namespace bcm::estimation

#endif  // BCM_ESTIMATION_SLAM_SCAN_MATCHER_H_
