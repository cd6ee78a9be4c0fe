// The multi-peak branch-and-bound search over a likelihood field (private to
// estimation), shared by the relocaliser (the whole map) and the laser-only
// keyframe placement of OnlineLaserSlam (a local window around the motion
// guess): Cartographer's fast correlative scan matcher (Hess et al. 2016,
// Sec. V.C) on a max-pyramid of the field, searched best-first for the
// optimum, then on for the best pose away from every earlier peak.
//
//   const LikelihoodGrid field = BuildLikelihoodGrid(points, 0.1, 0.1);
//   const std::vector<MaxPyramidLevel> levels = BuildMaxPyramid(field, 6);
//   BranchAndBoundSearch search(levels, field, scan_points, options);
//   const BranchAndBoundResult found = search.Run(WholeField(field));
//   Pose2 best = search.PoseOf(found.peaks[0]);
#ifndef BCM_ESTIMATION_SLAM_BRANCH_AND_BOUND_H_
#define BCM_ESTIMATION_SLAM_BRANCH_AND_BOUND_H_

#include <cmath>
#include <cstddef>
#include <queue>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "bcm/estimation/pose2.h"

#include "slam/correlative_search.h"

namespace bcm::estimation::internal {

// Level k of the max-pyramid: the value stored for cell (x, y) is the
// maximum of the field over [x, x + 2^k) x [y, y + 2^k), for x in [-pad, W)
// and y in [-pad, H), pad = 2^k - 1 (blocks that start before the field but
// reach into it); 0 for blocks wholly outside.
struct MaxPyramidLevel {
  int pad = 0, width = 0, height = 0;  // width = W + pad, height = H + pad
  std::vector<float> values;
  float At(int x, int y) const {
    x += pad;
    y += pad;
    if (x < 0 || y < 0 || x >= width || y >= height) return 0.0f;
    return values[static_cast<std::size_t>(y) * width + x];
  }
};

// Level 0 is the field itself; level k the maximum of four blocks of level
// k - 1, 2^(k-1) apart. depth >= 0.
std::vector<MaxPyramidLevel> BuildMaxPyramid(const LikelihoodGrid& field, int depth);

struct BranchAndBoundOptions {
  // Blocks whose bound is below this are dropped (no optimum there). In [0, 1].
  double min_score = 0.7;
  // Once the optimum is found, the cut rises to this fraction of its score
  // (the floor of the peaks after it). In [0, 1).
  double second_peak_floor_ratio = 0.7;
  // Peaks to collect: the optimum, then the best pose farther than
  // min_separation_m or turned more than min_separation_rad from every
  // earlier peak, and so on. >= 1.
  int peaks = 3;
  double min_separation_m = 1.0;
  double min_separation_rad = 0.35;
  // The angular step is the one at which a point at this range moves by one
  // cell, or the scan's farthest point if nearer (0 = the farthest point).
  double angular_step_range_m = 0.0;
};

// The poses searched: translations of origin cells [x0, x1) x [y0, y1) of
// the field (any integers: cells outside the field score 0), at the angles
// within half_width_rad of center_rad (pi: every angle of the turn).
struct CellWindow {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  double center_rad = 0.0, half_width_rad = M_PI;
};
CellWindow WholeField(const LikelihoodGrid& field);
// The cells within half_width_m of `center` (in the field's frame), in each axis.
CellWindow WindowAround(const LikelihoodGrid& field,
                        const Eigen::Vector2d& center,
                        double half_width_m);

// A block of 2^depth x 2^depth translations (origin cells x .. x + 2^depth - 1)
// at one angle, with the upper bound of the mean field over its poses (at
// depth 0: the mean field value of that pose).
struct BranchAndBoundNode {
  float bound = 0.0f;
  int angle = 0, x = 0, y = 0, depth = 0;
  bool operator<(const BranchAndBoundNode& o) const { return bound < o.bound; }
};

struct BranchAndBoundResult {
  // The grid optimum, then the best pose away from every earlier peak, and
  // so on (at most BranchAndBoundOptions::peaks), in decreasing score.
  std::vector<BranchAndBoundNode> peaks;
  double stop_bound = 0.0;  // every pose not among the peaks scores below this
  std::size_t scored = 0;   // nodes scored, every level
};

class BranchAndBoundSearch {
 public:
  // `levels` (BuildMaxPyramid of `field`), `field` and `options` must
  // outlive the search; `points` (scan frame) is not empty.
  BranchAndBoundSearch(const std::vector<MaxPyramidLevel>& levels,
                       const LikelihoodGrid& field,
                       const std::vector<Eigen::Vector2d>& points,
                       const BranchAndBoundOptions& options);

  BranchAndBoundResult Run(const CellWindow& window);

  // The pose (field frame) of a node's first translation.
  Pose2 PoseOf(const BranchAndBoundNode& n) const;

 private:
  void Push(BranchAndBoundNode n);
  void Split(const BranchAndBoundNode& n);
  // Whether every pose of the block is within min_separation_m and
  // min_separation_rad of `best` (a leaf).
  bool WhollyNear(const BranchAndBoundNode& n, const BranchAndBoundNode& best) const;

  const std::vector<MaxPyramidLevel>& levels_;
  const LikelihoodGrid& field_;
  const BranchAndBoundOptions& options_;
  CellWindow window_;
  int num_angles_ = 0;
  double angular_step_ = 0.0;
  std::vector<std::vector<std::pair<int, int>>> cells_;  // per angle, per point
  std::priority_queue<BranchAndBoundNode> queue_;
  float cut_ = 0.0f;
  std::size_t scored_ = 0;
};

}  // namespace bcm::estimation::internal

#endif  // BCM_ESTIMATION_SLAM_BRANCH_AND_BOUND_H_
