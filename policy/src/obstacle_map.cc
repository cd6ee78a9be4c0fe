#include "bcm/policy/obstacle_map.h"

#include <cmath>
#include <sstream>
#include <utility>

#include "bcm/core/error.h"

namespace bcm::policy {
namespace {

void CheckGeometry(int width, int height, double resolution_m, const Eigen::Vector2d& origin_m) {
  std::ostringstream os;
  os << "ObstacleMap: ";
  if (width < 1 || height < 1) {
    os << "size " << width << " x " << height << " cells: the map is empty (must be >= 1 x 1)";
    throw InputError(os.str());
  }
  if (width > 20000 || height > 20000) {
    os << "size " << width << " x " << height << " cells exceeds 20000 x 20000";
    throw InputError(os.str());
  }
  if (!(std::isfinite(resolution_m) && resolution_m > 0.0)) {
    os << "resolution_m " << resolution_m << " must be finite and > 0";
    throw InputError(os.str());
  }
  if (!origin_m.allFinite()) {
    os << "origin_m (" << origin_m.x() << ", " << origin_m.y() << ") must be finite";
    throw InputError(os.str());
  }
}

}  // namespace

ObstacleMap::ObstacleMap(int width,
                         int height,
                         double resolution_m,
                         const Eigen::Vector2d& origin_m)
    : ObstacleMap(width,
                  height,
                  resolution_m,
                  origin_m,
                  std::vector<std::uint8_t>(
                      width > 0 && height > 0 && width <= 20000 && height <= 20000
                          ? static_cast<std::size_t>(width) * static_cast<std::size_t>(height)
                          : 0,
                      0)) {}

ObstacleMap::ObstacleMap(int width,
                         int height,
                         double resolution_m,
                         const Eigen::Vector2d& origin_m,
                         std::vector<std::uint8_t> occupied) {
  CheckGeometry(width, height, resolution_m, origin_m);
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (occupied.size() != n) {
    std::ostringstream os;
    os << "ObstacleMap: occupied has " << occupied.size()
       << " cells, must be width * height = " << n;
    throw InputError(os.str());
  }
  width_ = width;
  height_ = height;
  resolution_m_ = resolution_m;
  origin_m_ = origin_m;
  cells_ = std::move(occupied);
  occupied_cells_ = 0;
  for (auto& c : cells_) {
    c = c != 0 ? 1 : 0;
    occupied_cells_ += c;
  }
}

ObstacleMap ObstacleMap::FromOccupancyGrid(const estimation::OccupancyGrid& grid,
                                           bool unknown_is_obstacle) {
  if (grid.empty()) {
    throw InputError(
        "ObstacleMap::FromOccupancyGrid: the occupancy grid is empty (0 x 0 cells; build it "
        "from scans first)");
  }
  std::vector<std::uint8_t> cells(static_cast<std::size_t>(grid.width()) * grid.height(), 0);
  for (int iy = 0; iy < grid.height(); ++iy) {
    for (int ix = 0; ix < grid.width(); ++ix) {
      const estimation::CellState s = grid.State(ix, iy);
      const bool obstacle = s == estimation::CellState::kOccupied ||
                            (unknown_is_obstacle && s == estimation::CellState::kUnknown);
      cells[static_cast<std::size_t>(iy) * grid.width() + ix] = obstacle ? 1 : 0;
    }
  }
  return ObstacleMap(
      grid.width(), grid.height(), grid.resolution_m(), grid.origin_m(), std::move(cells));
}

Eigen::Vector2d ObstacleMap::max_m() const {
  return origin_m_ + resolution_m_ * Eigen::Vector2d(width_, height_);
}

bool ObstacleMap::CellOf(const Eigen::Vector2d& p_map, int* ix, int* iy) const {
  if (!p_map.allFinite()) return false;
  const double fx = std::floor((p_map.x() - origin_m_.x()) / resolution_m_);
  const double fy = std::floor((p_map.y() - origin_m_.y()) / resolution_m_);
  if (fx < 0.0 || fy < 0.0 || fx >= width_ || fy >= height_) return false;
  *ix = static_cast<int>(fx);
  *iy = static_cast<int>(fy);
  return true;
}

Eigen::Vector2d ObstacleMap::CellCenter(int ix, int iy) const {
  return origin_m_ + resolution_m_ * Eigen::Vector2d(ix + 0.5, iy + 0.5);
}

bool ObstacleMap::Occupied(int ix, int iy) const {
  return Contains(ix, iy) && cells_[static_cast<std::size_t>(iy) * width_ + ix] != 0;
}

void ObstacleMap::MarkBox(const Eigen::Vector2d& min_m, const Eigen::Vector2d& max_m) {
  if (!min_m.allFinite() || !max_m.allFinite() || min_m.x() > max_m.x() || min_m.y() > max_m.y()) {
    std::ostringstream os;
    os << "ObstacleMap::MarkBox: box (" << min_m.x() << ", " << min_m.y() << ") - (" << max_m.x()
       << ", " << max_m.y() << ") must be finite with min <= max";
    throw InputError(os.str());
  }
  // Cells whose centre c satisfies min <= c <= max.
  const auto first = [&](double lo, double o) {
    return std::max(0, static_cast<int>(std::ceil((lo - o) / resolution_m_ - 0.5)));
  };
  const auto last = [&](double hi, double o, int n) {
    return std::min(n - 1, static_cast<int>(std::floor((hi - o) / resolution_m_ - 0.5)));
  };
  const int x0 = first(min_m.x(), origin_m_.x()), x1 = last(max_m.x(), origin_m_.x(), width_);
  const int y0 = first(min_m.y(), origin_m_.y()), y1 = last(max_m.y(), origin_m_.y(), height_);
  for (int iy = y0; iy <= y1; ++iy) {
    for (int ix = x0; ix <= x1; ++ix) {
      auto& c = cells_[static_cast<std::size_t>(iy) * width_ + ix];
      if (c == 0) ++occupied_cells_;
      c = 1;
    }
  }
}

void ObstacleMap::SetOccupied(int ix, int iy, bool occupied) {
  if (!Contains(ix, iy)) {
    std::ostringstream os;
    os << "ObstacleMap::SetOccupied: cell (" << ix << ", " << iy << ") is outside the " << width_
       << " x " << height_ << " raster";
    throw InputError(os.str());
  }
  auto& c = cells_[static_cast<std::size_t>(iy) * width_ + ix];
  if (c != 0 && !occupied) --occupied_cells_;
  if (c == 0 && occupied) ++occupied_cells_;
  c = occupied ? 1 : 0;
}

}  // namespace bcm::policy
