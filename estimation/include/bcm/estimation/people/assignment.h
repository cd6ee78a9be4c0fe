// Optimal assignment (the Hungarian method, in the shortest augmenting path
// form of Jonker and Volgenant): rows to columns at minimum total cost, with
// forbidden pairs. Used by the people tracker (detections to tracks, per
// step) and by the MOT metrics (ground truth to hypotheses, per frame, and
// identities for IDF1).
//
//   Eigen::MatrixXd cost(2, 3);  // rows: tracks, columns: detections
//   cost << 0.1, 0.9, kForbidden,
//           0.5, 0.2, 0.3;
//   std::vector<int> col = SolveAssignment(cost);  // {0, 1}
#ifndef BCM_ESTIMATION_PEOPLE_ASSIGNMENT_H_
#define BCM_ESTIMATION_PEOPLE_ASSIGNMENT_H_

#include <limits>
#include <vector>

#include <Eigen/Core>

namespace bcm::estimation {

// A cost entry that may not be chosen (outside a gate, a threshold).
inline constexpr double kForbidden = std::numeric_limits<double>::infinity();

// Returns, for each row of `cost` (any shape, including empty), the column
// assigned to it or -1. The assignment maximises the number of assigned
// pairs among the allowed (finite) entries and, among those, minimises the
// summed cost. Entries must be finite or +infinity (kForbidden); NaN or
// -infinity throws std::invalid_argument naming the entry. O(n^3) for
// n = max(rows, cols).
std::vector<int> SolveAssignment(const Eigen::MatrixXd& cost);

}  // namespace bcm::estimation

#endif  // BCM_ESTIMATION_PEOPLE_ASSIGNMENT_H_
