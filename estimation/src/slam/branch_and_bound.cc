#include "slam/branch_and_bound.h"

#include <algorithm>
#include <cmath>

namespace bcm::estimation::internal {

std::vector<MaxPyramidLevel> BuildMaxPyramid(const LikelihoodGrid& field, int depth) {
  std::vector<MaxPyramidLevel> levels(depth + 1);
  levels[0].width = field.width;
  levels[0].height = field.height;
  levels[0].values.assign(field.values.begin(), field.values.end());
  for (int k = 1; k <= depth; ++k) {
    const MaxPyramidLevel& below = levels[k - 1];
    MaxPyramidLevel& level = levels[k];
    const int half = 1 << (k - 1);
    level.pad = (1 << k) - 1;
    level.width = field.width + level.pad;
    level.height = field.height + level.pad;
    level.values.resize(static_cast<std::size_t>(level.width) * level.height);
    for (int sy = 0; sy < level.height; ++sy) {
      const int y = sy - level.pad;
      for (int sx = 0; sx < level.width; ++sx) {
        const int x = sx - level.pad;
        level.values[static_cast<std::size_t>(sy) * level.width + sx] =
            std::max(std::max(below.At(x, y), below.At(x + half, y)),
                     std::max(below.At(x, y + half), below.At(x + half, y + half)));
      }
    }
  }
  return levels;
}

CellWindow WholeField(const LikelihoodGrid& field) { return {0, 0, field.width, field.height}; }

CellWindow WindowAround(const LikelihoodGrid& field,
                        const Eigen::Vector2d& center,
                        double half_width_m) {
  const double r = field.resolution;
  const auto cell = [&](double v) { return static_cast<int>(std::floor(v / r)); };
  return {cell(center.x() - half_width_m - field.origin_x),
          cell(center.y() - half_width_m - field.origin_y),
          cell(center.x() + half_width_m - field.origin_x) + 1,
          cell(center.y() + half_width_m - field.origin_y) + 1};
}

BranchAndBoundSearch::BranchAndBoundSearch(const std::vector<MaxPyramidLevel>& levels,
                                           const LikelihoodGrid& field,
                                           const std::vector<Eigen::Vector2d>& points,
                                           const BranchAndBoundOptions& options)
    : levels_(levels), field_(field), options_(options) {
  double max_range = 0.0;
  for (const auto& p : points) max_range = std::max(max_range, p.norm());
  // The step at which the farthest point moves by one cell (Cartographer's).
  if (options.angular_step_range_m > 0.0) {
    max_range = std::min(max_range, options.angular_step_range_m);
  }
  const double r = field.resolution, d = std::max(max_range, r);
  const double step = std::acos(std::clamp(1.0 - r * r / (2.0 * d * d), -1.0, 1.0));
  num_angles_ = std::max(8, static_cast<int>(std::ceil(2.0 * M_PI / step)));
  angular_step_ = 2.0 * M_PI / num_angles_;
  cells_.resize(num_angles_);
  for (int j = 0; j < num_angles_; ++j) {
    const Pose2 R(0.0, 0.0, j * angular_step_);
    cells_[j].reserve(points.size());
    for (const auto& p : points) {
      const Eigen::Vector2d q = R * p;
      cells_[j].emplace_back(static_cast<int>(std::lround(q.x() / r)),
                             static_cast<int>(std::lround(q.y() / r)));
    }
  }
}

// Nodes whose bound is below `cut_` are dropped: no pose in them can be the
// optimum (min_score) or, once it is known, a peak of interest
// (second_peak_floor_ratio times the optimum).
BranchAndBoundResult BranchAndBoundSearch::Run(const CellWindow& window) {
  window_ = window;
  queue_ = {};
  scored_ = 0;
  const int depth = static_cast<int>(levels_.size()) - 1;
  const int top = 1 << depth;
  cut_ = static_cast<float>(options_.min_score);
  for (int j = 0; j < num_angles_; ++j) {
    if (window.half_width_rad < M_PI &&
        std::abs(std::remainder(j * angular_step_ - window.center_rad, 2.0 * M_PI)) >
            window.half_width_rad) {
      continue;
    }
    for (int y = window.y0; y < window.y1; y += top) {
      for (int x = window.x0; x < window.x1; x += top) Push({0.0f, j, x, y, depth});
    }
  }
  BranchAndBoundResult result;
  const auto near_a_peak = [&](const BranchAndBoundNode& node) {
    for (const BranchAndBoundNode& peak : result.peaks) {
      if (WhollyNear(node, peak)) return true;
    }
    return false;
  };
  while (!queue_.empty()) {
    const BranchAndBoundNode node = queue_.top();
    queue_.pop();
    if (node.bound < cut_ || near_a_peak(node)) continue;
    if (node.depth > 0) {
      Split(node);
      continue;
    }
    result.peaks.push_back(node);
    if (result.peaks.size() == 1) {
      cut_ = std::max(cut_, static_cast<float>(options_.second_peak_floor_ratio * node.bound));
    }
    if (result.peaks.size() >= static_cast<std::size_t>(options_.peaks)) break;
  }
  result.stop_bound = queue_.empty() ? cut_ : std::max(cut_, queue_.top().bound);
  result.scored = scored_;
  return result;
}

Pose2 BranchAndBoundSearch::PoseOf(const BranchAndBoundNode& n) const {
  return Pose2(field_.origin_x + n.x * field_.resolution,
               field_.origin_y + n.y * field_.resolution,
               n.angle * angular_step_);
}

// Scores the node and queues it unless its bound is below the cut.
void BranchAndBoundSearch::Push(BranchAndBoundNode n) {
  const MaxPyramidLevel& level = levels_[n.depth];
  double sum = 0.0;
  for (const auto& [cx, cy] : cells_[n.angle]) sum += level.At(cx + n.x, cy + n.y);
  ++scored_;
  n.bound = static_cast<float>(sum / cells_[n.angle].size());
  if (n.bound >= cut_) queue_.push(n);
}

void BranchAndBoundSearch::Split(const BranchAndBoundNode& n) {
  const int half = 1 << (n.depth - 1);
  for (int b : {0, half}) {
    if (n.y + b >= window_.y1) break;
    for (int a : {0, half}) {
      if (n.x + a >= window_.x1) break;
      Push({0.0f, n.angle, n.x + a, n.y + b, n.depth - 1});
    }
  }
}

bool BranchAndBoundSearch::WhollyNear(const BranchAndBoundNode& n,
                                      const BranchAndBoundNode& best) const {
  const int turn = std::abs(n.angle - best.angle) % num_angles_;
  const double dtheta = std::min(turn, num_angles_ - turn) * angular_step_;
  if (dtheta > options_.min_separation_rad) return false;
  const int size = (1 << n.depth) - 1;
  const double limit = options_.min_separation_m / field_.resolution;
  for (int dx : {n.x - best.x, n.x + size - best.x}) {
    for (int dy : {n.y - best.y, n.y + size - best.y}) {
      if (std::hypot(dx, dy) >= limit) return false;
    }
  }
  return true;
}

}  // namespace bcm::estimation::internal
