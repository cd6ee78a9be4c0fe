#include "bcm/estimation/slam/likelihood_field.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"

namespace bcm::estimation {
namespace {

// 1D squared distance transform (Felzenszwalb & Huttenlocher): d[q] =
// min_p (q - p)^2 + f[p], in place over n samples with stride.
void DistanceTransform1d(std::vector<double>& f,
                         int n,
                         std::vector<double>& d,
                         std::vector<int>& v,
                         std::vector<double>& z) {
  const double inf = std::numeric_limits<double>::infinity();
  int k = 0;
  v[0] = 0;
  z[0] = -inf;
  z[1] = inf;
  for (int q = 1; q < n; ++q) {
    if (f[q] == inf) continue;
    if (f[v[k]] == inf) {  // no finite parabola yet
      v[k] = q;
      continue;
    }
    double s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0 * q - 2.0 * v[k]);
    while (s <= z[k]) {
      --k;
      s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0 * q - 2.0 * v[k]);
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = inf;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    d[q] = f[v[k]] == inf ? inf : (q - v[k]) * (q - v[k]) + f[v[k]];
  }
}

}  // namespace

bool LikelihoodField::Options::IsValid(std::string* why) const {
  return OptionCheck(why)
      .Positive("sigma_m", sigma_m)
      .Positive("max_distance_m", max_distance_m)
      .ok();
}

LikelihoodField::LikelihoodField(const OccupancyGrid& grid) : LikelihoodField(grid, Options()) {}

LikelihoodField::LikelihoodField(const OccupancyGrid& grid, Options options) : options_(options) {
  ThrowIfInvalid<std::invalid_argument>(options_, "LikelihoodField::Options: ");
  if (grid.empty()) throw InputError("LikelihoodField: the grid is empty (Build it first)");
  width_ = grid.width();
  height_ = grid.height();
  resolution_m_ = grid.resolution_m();
  origin_m_ = grid.origin_m();
  const double inf = std::numeric_limits<double>::infinity();
  const int n = std::max(width_, height_);
  std::vector<double> sq(static_cast<std::size_t>(width_) * height_, inf);
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      if (grid.State(x, y) == CellState::kOccupied)
        sq[static_cast<std::size_t>(y) * width_ + x] = 0;
    }
  }
  std::vector<double> f(n), d(n), z(n + 1);
  std::vector<int> v(n);
  for (int x = 0; x < width_; ++x) {  // columns
    for (int y = 0; y < height_; ++y) f[y] = sq[static_cast<std::size_t>(y) * width_ + x];
    DistanceTransform1d(f, height_, d, v, z);
    for (int y = 0; y < height_; ++y) sq[static_cast<std::size_t>(y) * width_ + x] = d[y];
  }
  for (int y = 0; y < height_; ++y) {  // rows
    for (int x = 0; x < width_; ++x) f[x] = sq[static_cast<std::size_t>(y) * width_ + x];
    DistanceTransform1d(f, width_, d, v, z);
    for (int x = 0; x < width_; ++x) sq[static_cast<std::size_t>(y) * width_ + x] = d[x];
  }
  distance_m_.resize(sq.size());
  value_.resize(sq.size());
  const double two_s2 = 2.0 * options_.sigma_m * options_.sigma_m;
  for (std::size_t i = 0; i < sq.size(); ++i) {
    const double dist = std::min(options_.max_distance_m, std::sqrt(sq[i]) * resolution_m_);
    distance_m_[i] = static_cast<float>(dist);
    value_[i] = static_cast<float>(std::exp(-dist * dist / two_s2));
  }
}

double LikelihoodField::Bilinear(const std::vector<float>& cells,
                                 const Eigen::Vector2d& p_world,
                                 double outside) const {
  // Continuous cell coordinates with cell centres at integers.
  const Eigen::Vector2d c = (p_world - origin_m_) / resolution_m_ - Eigen::Vector2d(0.5, 0.5);
  if (!std::isfinite(c.x()) || !std::isfinite(c.y())) return outside;
  const double fx = std::floor(c.x()), fy = std::floor(c.y());
  const double ax = c.x() - fx, ay = c.y() - fy;
  auto at = [&](double x, double y) -> double {
    if (x < 0 || y < 0 || x >= width_ || y >= height_) return outside;
    return cells[static_cast<std::size_t>(y) * width_ + static_cast<std::size_t>(x)];
  };
  return (1 - ax) * (1 - ay) * at(fx, fy) + ax * (1 - ay) * at(fx + 1, fy) +
         (1 - ax) * ay * at(fx, fy + 1) + ax * ay * at(fx + 1, fy + 1);
}

double LikelihoodField::DistanceM(const Eigen::Vector2d& p_world) const {
  return Bilinear(distance_m_, p_world, options_.max_distance_m);
}

double LikelihoodField::Value(const Eigen::Vector2d& p_world) const {
  const double d = options_.max_distance_m;
  return Bilinear(value_, p_world, std::exp(-d * d / (2.0 * options_.sigma_m * options_.sigma_m)));
}

}  // namespace bcm::estimation
