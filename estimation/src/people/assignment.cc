#include "bcm/estimation/people/assignment.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace bcm::estimation {

std::vector<int> SolveAssignment(const Eigen::MatrixXd& cost) {
  const int rows = static_cast<int>(cost.rows());
  const int cols = static_cast<int>(cost.cols());
  if (rows == 0) return {};
  if (cols == 0) return std::vector<int>(rows, -1);
  double max_finite = 0.0;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const double v = cost(r, c);
      if (std::isnan(v) || v == -std::numeric_limits<double>::infinity()) {
        throw std::invalid_argument("SolveAssignment: cost(" + std::to_string(r) + ", " +
                                    std::to_string(c) + ") is " + std::to_string(v) +
                                    "; entries must be finite or +infinity (forbidden)");
      }
      if (std::isfinite(v)) max_finite = std::max(max_finite, std::abs(v));
    }
  }
  // Square problem of size n with forbidden entries replaced by a penalty
  // larger than any sum of allowed costs, so that every extra allowed pair
  // is worth more than any cost difference; padding rows/columns cost the
  // same penalty (they stand for "unassigned").
  const int n = std::max(rows, cols);
  const double penalty = (max_finite + 1.0) * (n + 1) * 2.0;
  auto a = [&](int r, int c) -> double {
    if (r >= rows || c >= cols) return penalty;
    const double v = cost(r, c);
    return std::isfinite(v) ? v : penalty;
  };
  // Potentials u (rows), v (columns); p[c] = row matched to column c (1-based,
  // 0 = none); way[c] = previous column on the augmenting path.
  std::vector<double> u(n + 1, 0.0), v(n + 1, 0.0);
  std::vector<int> p(n + 1, 0), way(n + 1, 0);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(n + 1, std::numeric_limits<double>::infinity());
    std::vector<char> used(n + 1, 0);
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      double delta = std::numeric_limits<double>::infinity();
      int j1 = 0;
      for (int j = 1; j <= n; ++j) {
        if (used[j]) continue;
        const double cur = a(i0 - 1, j - 1) - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= n; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> result(rows, -1);
  for (int j = 1; j <= n; ++j) {
    const int r = p[j] - 1;
    const int c = j - 1;
    if (r < rows && c < cols && std::isfinite(cost(r, c))) result[r] = c;
  }
  return result;
}

}  // namespace bcm::estimation
