#include "bcm/policy/grid_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <sstream>
#include <stdexcept>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"

namespace bcm::policy {

std::string PlanSummary::BriefReport() const {
  std::ostringstream os;
  if (found) {
    os << "path found: " << path_m.size() << " points, " << length_m << " m, " << expanded
       << " cells expanded";
  } else {
    os << "no path: " << message << " (" << expanded << " cells expanded)";
  }
  return os.str();
}

bool GridPlanner::Options::IsValid(std::string* why) const {
  return OptionCheck(why, {"GridPlanner::Options: "})
      .NonNegative("inflation_radius_m", inflation_radius_m)
      .AtLeast("max_expansions", max_expansions, std::size_t{1})
      .ok();
}

GridPlanner::GridPlanner(const ObstacleMap& map, const Options& options)
    : options_(options),
      width_(map.width()),
      height_(map.height()),
      resolution_m_(map.resolution_m()),
      origin_m_(map.origin_m()) {
  ThrowIfInvalid<std::invalid_argument>(options_, "");
  blocked_.assign(static_cast<std::size_t>(width_) * height_, 0);
  const double r = options_.inflation_radius_m;
  const double res = resolution_m_;
  const int k = static_cast<int>(std::ceil(r / res)) + 1;
  // The per-axis gap between a cell centre dx cells away and the occupied
  // square: max(|dx| res - res / 2, 0).
  std::vector<std::pair<int, int>> offsets;
  for (int dy = -k; dy <= k; ++dy) {
    for (int dx = -k; dx <= k; ++dx) {
      const double gx = std::max(std::abs(dx) * res - 0.5 * res, 0.0);
      const double gy = std::max(std::abs(dy) * res - 0.5 * res, 0.0);
      if (gx * gx + gy * gy <= r * r) offsets.emplace_back(dx, dy);
    }
  }
  for (int iy = 0; iy < height_; ++iy) {
    for (int ix = 0; ix < width_; ++ix) {
      if (!map.Occupied(ix, iy)) continue;
      for (const auto& [dx, dy] : offsets) {
        const int x = ix + dx, y = iy + dy;
        if (x >= 0 && y >= 0 && x < width_ && y < height_) {
          blocked_[static_cast<std::size_t>(y) * width_ + x] = 1;
        }
      }
    }
  }
}

bool GridPlanner::CellFree(int ix, int iy) const {
  return ix >= 0 && iy >= 0 && ix < width_ && iy < height_ &&
         blocked_[static_cast<std::size_t>(iy) * width_ + ix] == 0;
}

bool GridPlanner::IsFree(const Eigen::Vector2d& p_map) const {
  if (!p_map.allFinite()) return false;
  const double fx = std::floor((p_map.x() - origin_m_.x()) / resolution_m_);
  const double fy = std::floor((p_map.y() - origin_m_.y()) / resolution_m_);
  if (fx < 0.0 || fy < 0.0 || fx >= width_ || fy >= height_) return false;
  return CellFree(static_cast<int>(fx), static_cast<int>(fy));
}

PlanSummary GridPlanner::ShortestPath(const Eigen::Vector2d& start_m,
                                      const Eigen::Vector2d& goal_m) const {
  if (!start_m.allFinite() || !goal_m.allFinite()) {
    std::ostringstream os;
    os << "GridPlanner::ShortestPath: start (" << start_m.x() << ", " << start_m.y()
       << ") and goal (" << goal_m.x() << ", " << goal_m.y() << ") must be finite";
    throw InputError(os.str());
  }
  PlanSummary out;
  const auto cell_of = [&](const Eigen::Vector2d& p, int* ix, int* iy) {
    const double fx = std::floor((p.x() - origin_m_.x()) / resolution_m_);
    const double fy = std::floor((p.y() - origin_m_.y()) / resolution_m_);
    if (fx < 0.0 || fy < 0.0 || fx >= width_ || fy >= height_) return false;
    *ix = static_cast<int>(fx);
    *iy = static_cast<int>(fy);
    return true;
  };
  int sx = 0, sy = 0, gx = 0, gy = 0;
  std::ostringstream msg;
  if (!cell_of(start_m, &sx, &sy)) {
    msg << "start (" << start_m.x() << ", " << start_m.y() << ") is outside the map";
    out.message = msg.str();
    return out;
  }
  if (!cell_of(goal_m, &gx, &gy)) {
    msg << "goal (" << goal_m.x() << ", " << goal_m.y() << ") is outside the map";
    out.message = msg.str();
    return out;
  }
  if (!CellFree(gx, gy)) {
    msg << "goal cell (" << gx << ", " << gy << ") is within " << options_.inflation_radius_m
        << " m of an obstacle";
    out.message = msg.str();
    return out;
  }
  const int n = width_ * height_;
  const auto index = [&](int x, int y) { return y * width_ + x; };
  const double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> g(n, kInf);
  std::vector<int> parent(n, -1);
  std::vector<std::uint8_t> closed(n, 0);
  const auto h = [&](int x, int y) {
    const double dx = std::abs(x - gx), dy = std::abs(y - gy);
    return (std::max(dx, dy) + (std::sqrt(2.0) - 1.0) * std::min(dx, dy));
  };
  using Entry = std::pair<double, int>;  // f (in cells), index
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  const int start = index(sx, sy), goal = index(gx, gy);
  g[start] = 0.0;
  open.emplace(h(sx, sy), start);
  static const int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static const int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  bool reached = false;
  while (!open.empty()) {
    const auto [f, cur] = open.top();
    open.pop();
    if (closed[cur]) continue;
    closed[cur] = 1;
    ++out.expanded;
    if (cur == goal) {
      reached = true;
      break;
    }
    if (out.expanded >= options_.max_expansions) break;
    const int cx = cur % width_, cy = cur / width_;
    for (int k = 0; k < 8; ++k) {
      const int x = cx + kDx[k], y = cy + kDy[k];
      if (!CellFree(x, y)) continue;
      // No corner cutting: a diagonal step needs both orthogonal cells free.
      if (k >= 4 && (!CellFree(cx + kDx[k], cy) || !CellFree(cx, cy + kDy[k]))) continue;
      const int next = index(x, y);
      if (closed[next]) continue;
      const double cost = g[cur] + (k >= 4 ? std::sqrt(2.0) : 1.0);
      if (cost < g[next]) {
        g[next] = cost;
        parent[next] = cur;
        open.emplace(cost + h(x, y), next);
      }
    }
  }
  if (!reached) {
    if (out.expanded >= options_.max_expansions) {
      msg << "search budget of " << options_.max_expansions << " expansions exhausted";
    } else {
      msg << "goal (" << goal_m.x() << ", " << goal_m.y() << ") is not connected to start ("
          << start_m.x() << ", " << start_m.y() << ") through free cells (inflation "
          << options_.inflation_radius_m << " m)";
    }
    out.message = msg.str();
    return out;
  }
  std::vector<int> cells;
  for (int c = goal; c != -1; c = parent[c]) cells.push_back(c);
  std::reverse(cells.begin(), cells.end());
  out.path_m.push_back(start_m);
  for (std::size_t i = 1; i + 1 < cells.size(); ++i) {
    out.path_m.push_back(origin_m_ + resolution_m_ * Eigen::Vector2d(cells[i] % width_ + 0.5,
                                                                     cells[i] / width_ + 0.5));
  }
  out.path_m.push_back(goal_m);
  for (std::size_t i = 1; i < out.path_m.size(); ++i) {
    out.length_m += (out.path_m[i] - out.path_m[i - 1]).norm();
  }
  out.found = true;
  out.message = "path found";
  return out;
}

}  // namespace bcm::policy
