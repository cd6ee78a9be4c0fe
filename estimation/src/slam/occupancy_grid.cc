#include "bcm/estimation/slam/occupancy_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"

#include "slam/trace_line.h"

namespace bcm::estimation {
namespace {

constexpr int kMaxCells = 20000;

double ToProbability(double log_odds) { return 1.0 - 1.0 / (1.0 + std::exp(log_odds)); }

}  // namespace

const char* ToString(CellState state) {
  switch (state) {
    case CellState::kUnknown:
      return "unknown";
    case CellState::kFree:
      return "free";
    case CellState::kOccupied:
      return "occupied";
  }
  return "?";
}

CellState CellStateFromString(const std::string& name) {
  for (CellState s : {CellState::kUnknown, CellState::kFree, CellState::kOccupied}) {
    if (name == ToString(s)) return s;
  }
  throw InputError("CellStateFromString: unknown cell state '" + name +
                   "' (expected unknown, free or occupied)");
}

std::string OccupancyGridSummary::BriefReport() const {
  std::ostringstream out;
  out << scans << " scans, " << beams << " beams: " << hits << " hits, " << truncated
      << " truncated, " << no_return << " no return; " << width << " x " << height << " cells, "
      << occupied_cells << " occupied, " << free_cells << " free";
  return out.str();
}

bool OccupancyGrid::Options::IsValid(std::string* why) const {
  auto negative = [](double v) { return v < 0.0 && std::isfinite(v); };
  OptionCheck check(why);
  check.Positive("resolution_m", resolution_m);
  check.Positive("hit_log_odds", hit_log_odds);
  check.Rule(negative(miss_log_odds), "miss_log_odds", miss_log_odds, "must be finite and < 0");
  check.Rule(negative(min_log_odds), "min_log_odds", min_log_odds, "must be finite and < 0");
  check.Positive("max_log_odds", max_log_odds);
  check.Rule(
      free_threshold > 0.0 && free_threshold < occupied_threshold && occupied_threshold < 1.0,
      "free_threshold",
      free_threshold,
      "and occupied_threshold " + FormatNumber(occupied_threshold) +
          " must satisfy 0 < free_threshold < occupied_threshold < 1");
  check.Positive("max_range_m", max_range_m);
  check.NonNegative("margin_m", margin_m);
  return check.ok();
}

OccupancyGrid::OccupancyGrid() : OccupancyGrid(Options()) {}

OccupancyGrid::OccupancyGrid(Options options) : options_(options) {
  ThrowIfInvalid<std::invalid_argument>(options_, "OccupancyGrid::Options: ");
}

OccupancyGridSummary OccupancyGrid::Build(const std::vector<LaserScan>& scans,
                                          const std::vector<Pose2>& T_world_scan) {
  if (scans.empty()) throw InputError("OccupancyGrid::Build: no scans");
  if (scans.size() != T_world_scan.size()) {
    throw InputError("OccupancyGrid::Build: " + std::to_string(scans.size()) + " scans but " +
                     std::to_string(T_world_scan.size()) + " poses (one pose per scan)");
  }
  for (std::size_t i = 0; i < scans.size(); ++i) {
    ValidateScan(scans[i], "OccupancyGrid::Build: scan " + std::to_string(i));
    if (!T_world_scan[i].IsFinite()) {
      throw InputError("OccupancyGrid::Build: pose " + std::to_string(i) + " is not finite");
    }
  }
  // The traced endpoints give the extent.
  const double r_max = options_.max_range_m;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (std::size_t i = 0; i < scans.size(); ++i) {
    const LaserScan& s = scans[i];
    lo = lo.cwiseMin(T_world_scan[i].translation());
    hi = hi.cwiseMax(T_world_scan[i].translation());
    for (int b = 0; b < static_cast<int>(s.ranges_m.size()); ++b) {
      if (!s.IsReturn(b)) continue;
      const double r = std::min(s.ranges_m[b], r_max);
      const double a = s.BeamAngle(b);
      const Eigen::Vector2d p = T_world_scan[i] * Eigen::Vector2d(r * std::cos(a), r * std::sin(a));
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  const double res = options_.resolution_m;
  const Eigen::Vector2d origin = lo - Eigen::Vector2d::Constant(options_.margin_m);
  const double w = std::ceil((hi.x() - origin.x() + options_.margin_m) / res) + 1;
  const double h = std::ceil((hi.y() - origin.y() + options_.margin_m) / res) + 1;
  if (w > kMaxCells || h > kMaxCells) {
    std::ostringstream out;
    out << "OccupancyGrid::Build: the map would be " << w << " x " << h << " cells (extent "
        << (hi - lo).transpose() << " m at " << res << " m), more than " << kMaxCells
        << " in a direction";
    throw InputError(out.str());
  }
  // Validated: from here on the grid changes.
  width_ = static_cast<int>(w);
  height_ = static_cast<int>(h);
  origin_m_ = origin;
  log_odds_.assign(static_cast<std::size_t>(width_) * height_, 0.0f);

  OccupancyGridSummary summary;
  summary.scans = scans.size();
  const float lo_clamp = static_cast<float>(options_.min_log_odds);
  const float hi_clamp = static_cast<float>(options_.max_log_odds);
  const float miss = static_cast<float>(options_.miss_log_odds);
  const float hit = static_cast<float>(options_.hit_log_odds);
  for (std::size_t i = 0; i < scans.size(); ++i) {
    const LaserScan& s = scans[i];
    int sx = 0, sy = 0;
    CellOf(T_world_scan[i].translation(), &sx, &sy);
    for (int b = 0; b < static_cast<int>(s.ranges_m.size()); ++b) {
      ++summary.beams;
      if (!s.IsReturn(b)) {
        ++summary.no_return;
        continue;
      }
      const bool is_hit = s.ranges_m[b] < r_max;
      const double r = is_hit ? s.ranges_m[b] : r_max;
      const double a = s.BeamAngle(b);
      const Eigen::Vector2d p = T_world_scan[i] * Eigen::Vector2d(r * std::cos(a), r * std::sin(a));
      int ex = 0, ey = 0;
      CellOf(p, &ex, &ey);
      internal::TraceLine(sx, sy, ex, ey, [&](int x, int y) {
        if (is_hit && x == ex && y == ey) return;
        float& c = log_odds_[static_cast<std::size_t>(y) * width_ + x];
        c = std::max(lo_clamp, c + miss);
      });
      if (is_hit) {
        float& c = log_odds_[static_cast<std::size_t>(ey) * width_ + ex];
        c = std::min(hi_clamp, c + hit);
        ++summary.hits;
      } else {
        ++summary.truncated;
      }
    }
  }
  summary.width = width_;
  summary.height = height_;
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      const CellState st = State(x, y);
      if (st == CellState::kOccupied) ++summary.occupied_cells;
      if (st == CellState::kFree) ++summary.free_cells;
    }
  }
  return summary;
}

bool OccupancyGrid::CellOf(const Eigen::Vector2d& p_world, int* ix, int* iy) const {
  const double fx = std::floor((p_world.x() - origin_m_.x()) / options_.resolution_m);
  const double fy = std::floor((p_world.y() - origin_m_.y()) / options_.resolution_m);
  if (!(fx >= 0 && fy >= 0 && fx < width_ && fy < height_)) return false;
  *ix = static_cast<int>(fx);
  *iy = static_cast<int>(fy);
  return true;
}

Eigen::Vector2d OccupancyGrid::CellCenter(int ix, int iy) const {
  return origin_m_ + options_.resolution_m * Eigen::Vector2d(ix + 0.5, iy + 0.5);
}

double OccupancyGrid::LogOdds(int ix, int iy) const {
  if (!Contains(ix, iy)) {
    throw InputError("OccupancyGrid: cell (" + std::to_string(ix) + ", " + std::to_string(iy) +
                     ") is outside the " + std::to_string(width_) + " x " +
                     std::to_string(height_) + " grid");
  }
  return log_odds_[static_cast<std::size_t>(iy) * width_ + ix];
}

double OccupancyGrid::Probability(int ix, int iy) const { return ToProbability(LogOdds(ix, iy)); }

CellState OccupancyGrid::State(int ix, int iy) const {
  const double p = Probability(ix, iy);
  if (p > options_.occupied_threshold) return CellState::kOccupied;
  if (p < options_.free_threshold) return CellState::kFree;
  return CellState::kUnknown;
}

CellState OccupancyGrid::StateAt(const Eigen::Vector2d& p_world) const {
  int ix = 0, iy = 0;
  if (!CellOf(p_world, &ix, &iy)) return CellState::kUnknown;
  return State(ix, iy);
}

Image RenderMap(const OccupancyGrid& grid, const std::vector<Pose2>& trajectory) {
  if (grid.empty()) throw InputError("RenderMap: the grid is empty (Build it first)");
  Image image(grid.width(), grid.height(), Rgb{205, 205, 205});
  for (int y = 0; y < grid.height(); ++y) {
    for (int x = 0; x < grid.width(); ++x) {
      const CellState s = grid.State(x, y);
      if (s == CellState::kOccupied) image.Set(x, grid.height() - 1 - y, Rgb{0, 0, 0});
      if (s == CellState::kFree) image.Set(x, grid.height() - 1 - y, Rgb{255, 255, 255});
    }
  }
  if (!trajectory.empty()) {
    std::vector<Eigen::Vector2d> pixels;
    pixels.reserve(trajectory.size());
    for (const Pose2& T : trajectory) {
      const Eigen::Vector2d c = (T.translation() - grid.origin_m()) / grid.resolution_m();
      pixels.emplace_back(c.x() - 0.5, grid.height() - c.y() - 0.5);
    }
    image.DrawPolyline(pixels, Rgb{40, 90, 220}, 1.0);
  }
  return image;
}

}  // namespace bcm::estimation
