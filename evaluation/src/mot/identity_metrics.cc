// The identity measures (Ristani et al. 2016): the one-to-one matching of
// ground-truth and hypothesis ids of greatest IDTP, the number of frames in
// which matched ids are within the threshold of each other.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "mot/mot_metrics_internal.h"

namespace bcm::evaluation::mot_internal {
namespace {

// The id pairs that are within the threshold in some frame, weighted by the
// number of such frames, in a deterministic order (the map's is not).
std::vector<Edge> IdPairMatches(const std::vector<Frame>& frames, double thr) {
  std::unordered_map<std::uint64_t, std::size_t> id_pair_matches;
  for (const Frame& fr : frames) {
    const int ng = static_cast<int>(fr.gt_ids.size()), nh = static_cast<int>(fr.hyp_ids.size());
    for (int r = 0; r < ng; ++r) {
      for (int c = 0; c < nh; ++c) {
        const double d = (fr.gt_p[r] - fr.hyp_p[c]).norm();
        if (d <= thr) ++id_pair_matches[PairKey(fr.gt_ids[r], fr.hyp_ids[c])];
      }
    }
  }
  std::vector<Edge> id_edges;
  id_edges.reserve(id_pair_matches.size());
  for (const auto& [key, count] : id_pair_matches) {
    id_edges.push_back({GtIdOfKey(key), HypIdOfKey(key), static_cast<double>(count)});
  }
  std::sort(id_edges.begin(), id_edges.end(), [](const Edge& a, const Edge& b) {
    return a.r != b.r ? a.r < b.r : a.c < b.c;
  });
  return id_edges;
}

}  // namespace

void ComputeIdentityMetrics(const std::vector<Frame>& frames,
                            int num_gt_ids,
                            int num_hyp_ids,
                            double threshold_m,
                            MotMetrics* metrics) {
  MotMetrics& m = *metrics;
  const std::vector<Edge> id_edges = IdPairMatches(frames, threshold_m);
  for (std::size_t k : Match(num_gt_ids, num_hyp_ids, id_edges, Objective::kMaxWeight)) {
    m.idtp += static_cast<std::size_t>(id_edges[k].value);
  }
  const double idtp = static_cast<double>(m.idtp);
  const double gt_n = static_cast<double>(m.gt_points);
  const double hyp_n = static_cast<double>(m.hyp_points);
  m.idr = idtp / gt_n;
  m.idp = m.hyp_points > 0 ? idtp / hyp_n : 0.0;
  m.idf1 = 2.0 * idtp / (gt_n + hyp_n);
}

}  // namespace bcm::evaluation::mot_internal
