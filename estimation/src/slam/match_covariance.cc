#include "slam/match_covariance.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include <Eigen/Dense>

namespace bcm::estimation::internal {

MatchCovariance PointToLineCovariance(const std::vector<Eigen::Vector2d>& reference,
                                      const std::vector<Eigen::Vector2d>& points,
                                      const Pose2& T_ref_scan,
                                      double sigma,
                                      double resolution,
                                      double max_variance) {
  const Pose2& T = T_ref_scan;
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
  MatchCovariance out;
  if (lines < 4 || !M.allFinite()) return out;  // the covariance stays at the cap
  const double s2 =
      std::max(sum_d2 / static_cast<double>(lines - 3), 0.01 * resolution * resolution);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(M);
  if (eig.info() != Eigen::Success) return out;
  const double min_info = s2 / max_variance;
  const Eigen::Vector3d lambda = eig.eigenvalues().cwiseMax(min_info);
  const Eigen::Matrix3d V = eig.eigenvectors();
  const Eigen::Matrix3d cov = s2 * V * lambda.cwiseInverse().asDiagonal() * V.transpose();
  if (!cov.allFinite()) return out;
  out.computed = true;
  out.covariance = 0.5 * (cov + cov.transpose());
  out.from_hessian = (eig.eigenvalues().array() >= min_info).all();
  return out;
}

MatchCovariance CostHessianCovariance(
    const std::function<double(const std::array<double, 3>&)>& cost,
    const std::array<double, 3>& pose,
    double sigma,
    double angular_step_rad,
    std::size_t n,
    double max_variance) {
  // Not the Gauss-Newton J^T J: on a perfect fit every point sits on a peak
  // of F where the gradient, and so J, vanishes; the curvature term carries
  // the information. Steps of one field width: wider than the ripple of the
  // field between reference points (a few cm), which a smaller step would
  // measure instead of the curvature of the fit.
  const double h[3] = {sigma, sigma, 2.0 * angular_step_rad};
  auto cost_at = [&](int i, double si, int j, double sj) {
    std::array<double, 3> x = pose;
    if (i >= 0) x[i] += si * h[i];
    if (j >= 0) x[j] += sj * h[j];
    return cost(x);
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
  MatchCovariance out;
  if (H.allFinite() && eig.info() == Eigen::Success) {
    const Eigen::Vector3d lambda = eig.eigenvalues().cwiseMax(sigma2 / max_variance);
    const Eigen::Matrix3d V = eig.eigenvectors();
    const Eigen::Matrix3d c = sigma2 * V * lambda.cwiseInverse().asDiagonal() * V.transpose();
    if (c.allFinite()) {
      out.computed = true;
      out.covariance = 0.5 * (c + c.transpose());
      out.from_hessian = (eig.eigenvalues().array() >= sigma2 / max_variance).all();
    }
  }
  return out;
}

}  // namespace bcm::estimation::internal
