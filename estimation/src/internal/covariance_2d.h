// The symmetry rule for a 2x2 position covariance (private to estimation):
// the detections' and the tracks' covariances are checked by the same rule
// before a Cholesky factor or an eigenvalue is taken of them, so that a
// detection that passes ValidateDetection is not refused by the track
// manager for its symmetry.
//
//   if (!internal::IsSymmetric2x2(covariance)) ...  // reject, name the matrix
#ifndef BCM_ESTIMATION_INTERNAL_COVARIANCE_2D_H_
#define BCM_ESTIMATION_INTERNAL_COVARIANCE_2D_H_

#include <cmath>

#include <Eigen/Core>

namespace bcm::estimation::internal {

// Whether the off-diagonals agree to 1e-9 of (1 + the largest absolute
// entry): relative for large variances, absolute below 1 m^2. Expects a
// finite matrix (NaN compares false: not symmetric).
inline bool IsSymmetric2x2(const Eigen::Matrix2d& m) {
  return std::abs(m(0, 1) - m(1, 0)) <= 1e-9 * (1.0 + m.cwiseAbs().maxCoeff());
}

}  // namespace bcm::estimation::internal

#endif  // BCM_ESTIMATION_INTERNAL_COVARIANCE_2D_H_
