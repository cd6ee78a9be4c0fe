// The pieces EvaluateMot is made of, private to the evaluation module: the
// frames it builds from the ground-truth and hypothesis points, the optimal
// bipartite matching the three metric families share, and one function per
// family (CLEAR-MOT in clear_mot.cc, the identity measures in
// identity_metrics.cc, HOTA in hota.cc), each filling its fields of
// MotMetrics from the same frames.
#ifndef BCM_EVALUATION_MOT_MOT_METRICS_INTERNAL_H_
#define BCM_EVALUATION_MOT_MOT_METRICS_INTERNAL_H_

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "bcm/evaluation/mot/mot_evaluation.h"

namespace bcm::evaluation::mot_internal {

// One frame: dense ids (in order of first appearance in each set) and
// positions of the ground-truth and hypothesis points at one time.
struct Frame {
  double t = 0.0;
  std::vector<int> gt_ids, hyp_ids;
  std::vector<Eigen::Vector2d> gt_p, hyp_p;
};

// An allowed pair of a bipartite problem: row r, column c, its value.
struct Edge {
  int r;
  int c;
  double value;
};

enum class Objective {
  // Most pairs, then least summed value (edge values are costs; the
  // CLEAR-MOT distance assignment).
  kMostPairsLeastCost,
  // Greatest summed value (edge values > 0 are weights; IDF1, HOTA).
  kMaxWeight,
};

// Optimal bipartite matching over the edges of a rows x cols problem, solved
// per connected component of the edge graph. Returns the chosen edges'
// indices.
std::vector<std::size_t> Match(int rows,
                               int cols,
                               const std::vector<Edge>& edges,
                               Objective objective);

// A map key for the pair (dense ground-truth id g, dense hypothesis id h).
inline std::uint64_t PairKey(int g, int h) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(g)) << 32) |
         static_cast<std::uint32_t>(h);
}
inline int GtIdOfKey(std::uint64_t key) { return static_cast<int>(key >> 32); }
inline int HypIdOfKey(std::uint64_t key) { return static_cast<int>(key & 0xffffffffu); }

// Each metric family reads the frames (ground-truth frames first, then the
// frames holding only hypothesis points), the numbers of dense ids, the
// match threshold, and metrics->gt_points and metrics->hyp_points.

// matches, misses, false_positives, id_switches, fragmentations, mota,
// motp_m and the mostly tracked / partially tracked / mostly lost counts.
void ComputeClearMot(const std::vector<Frame>& frames,
                     int num_gt_ids,
                     int num_hyp_ids,
                     double threshold_m,
                     MotMetrics* metrics);

// idtp, idp, idr, idf1.
void ComputeIdentityMetrics(const std::vector<Frame>& frames,
                            int num_gt_ids,
                            int num_hyp_ids,
                            double threshold_m,
                            MotMetrics* metrics);

// hota, deta, assa, loca and their values per alpha.
void ComputeHota(const std::vector<Frame>& frames,
                 int num_gt_ids,
                 int num_hyp_ids,
                 double threshold_m,
                 MotMetrics* metrics);

}  // namespace bcm::evaluation::mot_internal

#endif  // BCM_EVALUATION_MOT_MOT_METRICS_INTERNAL_H_
