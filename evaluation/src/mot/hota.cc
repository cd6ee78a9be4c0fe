// HOTA (Luiten et al. 2021) with the similarity S = max(0, 1 - d /
// threshold): the potential association A(g, h) of every id pair over all
// frames first, then per frame the assignment of greatest sum A S, and per
// localisation threshold alpha the detection and association accuracies.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <unordered_map>
#include <vector>

#include "mot/mot_metrics_internal.h"

namespace bcm::evaluation::mot_internal {
namespace {

using PerAlpha = std::array<double, kHotaAlphaCount>;

// The frames each id is in, and per id pair the summed per-frame share of
// its similarity, S / (row sum + column sum - S): the inputs of A(g, h).
struct PotentialAssociation {
  std::unordered_map<std::uint64_t, double> potential;
  std::vector<double> gt_count, hyp_count;
};

PotentialAssociation ComputePotentialAssociation(const std::vector<Frame>& frames,
                                                 int num_gt_ids,
                                                 int num_hyp_ids,
                                                 double thr) {
  PotentialAssociation pa;
  pa.gt_count.assign(num_gt_ids, 0.0);
  pa.hyp_count.assign(num_hyp_ids, 0.0);
  std::vector<double> sim, row_sum, col_sum;
  for (const Frame& fr : frames) {
    const int ng = static_cast<int>(fr.gt_ids.size()), nh = static_cast<int>(fr.hyp_ids.size());
    sim.assign(static_cast<std::size_t>(ng) * nh, 0.0);
    row_sum.assign(ng, 0.0);
    col_sum.assign(nh, 0.0);
    for (int r = 0; r < ng; ++r) {
      for (int c = 0; c < nh; ++c) {
        const double d = (fr.gt_p[r] - fr.hyp_p[c]).norm();
        const double s = std::max(0.0, 1.0 - d / thr);
        sim[r * nh + c] = s;
        row_sum[r] += s;
        col_sum[c] += s;
      }
    }
    for (int r = 0; r < ng; ++r) {
      for (int c = 0; c < nh; ++c) {
        const double s = sim[r * nh + c];
        if (s <= 0.0) continue;
        pa.potential[PairKey(fr.gt_ids[r], fr.hyp_ids[c])] += s / (row_sum[r] + col_sum[c] - s);
      }
    }
    for (int g : fr.gt_ids) pa.gt_count[g] += 1.0;
    for (int h : fr.hyp_ids) pa.hyp_count[h] += 1.0;
  }
  return pa;
}

// The per-frame HOTA matching: true positives and summed similarity per
// alpha, and the matches of each id pair per alpha.
struct HotaMatches {
  PerAlpha tp{}, loc_sum{};
  std::unordered_map<std::uint64_t, PerAlpha> match_count;
};

HotaMatches MatchFrames(const std::vector<Frame>& frames,
                        const PotentialAssociation& pa,
                        double thr) {
  HotaMatches out;
  std::vector<Edge> edges;
  for (const Frame& fr : frames) {
    const int ng = static_cast<int>(fr.gt_ids.size()), nh = static_cast<int>(fr.hyp_ids.size());
    edges.clear();
    std::vector<double> pair_sim;
    for (int r = 0; r < ng; ++r) {
      for (int c = 0; c < nh; ++c) {
        const double s = std::max(0.0, 1.0 - (fr.gt_p[r] - fr.hyp_p[c]).norm() / thr);
        if (s <= 0.0) continue;
        const int g = fr.gt_ids[r], h = fr.hyp_ids[c];
        const double pot = pa.potential.at(PairKey(g, h));
        const double a = pot / (pa.gt_count[g] + pa.hyp_count[h] - pot);
        edges.push_back({r, c, a * s});
        pair_sim.push_back(s);
      }
    }
    for (std::size_t k : Match(ng, nh, edges, Objective::kMaxWeight)) {
      const double s = pair_sim[k];
      const std::uint64_t key = PairKey(fr.gt_ids[edges[k].r], fr.hyp_ids[edges[k].c]);
      for (int a = 0; a < kHotaAlphaCount; ++a) {
        if (s < HotaAlpha(a) - std::numeric_limits<double>::epsilon()) continue;
        out.tp[a] += 1.0;
        out.loc_sum[a] += s;
        out.match_count[key][a] += 1.0;  // value-initialised to zeros on first use
      }
    }
  }
  return out;
}

}  // namespace

void ComputeHota(const std::vector<Frame>& frames,
                 int num_gt_ids,
                 int num_hyp_ids,
                 double threshold_m,
                 MotMetrics* metrics) {
  MotMetrics& m = *metrics;
  const PotentialAssociation pa =
      ComputePotentialAssociation(frames, num_gt_ids, num_hyp_ids, threshold_m);
  const HotaMatches hm = MatchFrames(frames, pa, threshold_m);
  const double gt_n = static_cast<double>(m.gt_points);
  const double hyp_n = static_cast<double>(m.hyp_points);
  for (int a = 0; a < kHotaAlphaCount; ++a) {
    // TP + FN = GT and TP + FP = HYP: TP + FN + FP = GT + HYP - TP.
    m.deta_alpha[a] = hm.tp[a] / std::max(1.0, gt_n + hyp_n - hm.tp[a]);
    double ass = 0.0;
    for (const auto& [key, counts] : hm.match_count) {
      const double c = counts[a];
      if (c <= 0.0) continue;
      const int g = GtIdOfKey(key), h = HypIdOfKey(key);
      ass += c * c / std::max(1.0, pa.gt_count[g] + pa.hyp_count[h] - c);
    }
    m.assa_alpha[a] = ass / std::max(1.0, hm.tp[a]);
    m.hota_alpha[a] = std::sqrt(m.deta_alpha[a] * m.assa_alpha[a]);
    m.loca_alpha[a] = hm.tp[a] > 0.0 ? hm.loc_sum[a] / hm.tp[a] : 1.0;
  }
  auto mean = [](const PerAlpha& v) {
    return std::accumulate(v.begin(), v.end(), 0.0) / kHotaAlphaCount;
  };
  m.hota = mean(m.hota_alpha);
  m.deta = mean(m.deta_alpha);
  m.assa = mean(m.assa_alpha);
  m.loca = mean(m.loca_alpha);
}

}  // namespace bcm::evaluation::mot_internal
