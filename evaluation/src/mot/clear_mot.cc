// CLEAR-MOT (Bernardin and Stiefelhagen 2008): per frame, the
// correspondences of the previous frames are kept while within the
// threshold, the rest assigned optimally (most pairs, then least distance).
#include <cstddef>
#include <vector>

#include "mot/mot_metrics_internal.h"

namespace bcm::evaluation::mot_internal {
namespace {

// What CLEAR-MOT carries from frame to frame, per dense id, and the
// buffers reused by every frame.
struct ClearMotState {
  ClearMotState(int num_gt_ids, int num_hyp_ids)
      : gt_last_hyp(num_gt_ids, -1),
        hyp_last_gt(num_hyp_ids, -1),
        gt_frames(num_gt_ids, 0),
        gt_tracked_frames(num_gt_ids, 0),
        gt_prev_tracked(num_gt_ids, 0),
        gt_ever_tracked(num_gt_ids, 0),
        col_of_hyp(num_hyp_ids, -1) {}
  std::vector<int> gt_last_hyp, hyp_last_gt;
  std::vector<std::size_t> gt_frames, gt_tracked_frames;
  std::vector<char> gt_prev_tracked, gt_ever_tracked;
  double distance_sum = 0.0;
  std::vector<int> col_of_hyp;  // this frame's column of each hyp id
  std::vector<double> dist;
  std::vector<int> row_match, col_match;
  std::vector<Edge> edges;
};

// The matching of one frame: row_match / col_match of its points.
void MatchFrame(const Frame& fr, double thr, ClearMotState* s, MotMetrics* m) {
  const int ng = static_cast<int>(fr.gt_ids.size()), nh = static_cast<int>(fr.hyp_ids.size());
  std::vector<double>& dist = s->dist;
  dist.assign(static_cast<std::size_t>(ng) * nh, 0.0);
  for (int r = 0; r < ng; ++r) {
    for (int c = 0; c < nh; ++c) dist[r * nh + c] = (fr.gt_p[r] - fr.hyp_p[c]).norm();
  }
  for (int c = 0; c < nh; ++c) s->col_of_hyp[fr.hyp_ids[c]] = c;
  // Kept correspondences, then the optimal assignment of the rest.
  s->row_match.assign(ng, -1);
  s->col_match.assign(nh, -1);
  for (int r = 0; r < ng; ++r) {
    const int g = fr.gt_ids[r], h = s->gt_last_hyp[g];
    if (h < 0 || s->hyp_last_gt[h] != g) continue;
    const int c = s->col_of_hyp[h];
    if (c < 0 || dist[r * nh + c] > thr) continue;
    s->row_match[r] = c;
    s->col_match[c] = r;
  }
  s->edges.clear();
  for (int r = 0; r < ng; ++r) {
    if (s->row_match[r] >= 0) continue;
    for (int c = 0; c < nh; ++c) {
      if (s->col_match[c] < 0 && dist[r * nh + c] <= thr) {
        s->edges.push_back({r, c, dist[r * nh + c]});
      }
    }
  }
  for (std::size_t k : Match(ng, nh, s->edges, Objective::kMostPairsLeastCost)) {
    const int r = s->edges[k].r, c = s->edges[k].c;
    const int g = fr.gt_ids[r], h = fr.hyp_ids[c];
    if (s->gt_last_hyp[g] >= 0 && s->gt_last_hyp[g] != h) ++m->id_switches;
    s->gt_last_hyp[g] = h;
    s->hyp_last_gt[h] = g;
    s->row_match[r] = c;
    s->col_match[c] = r;
  }
  for (int h : fr.hyp_ids) s->col_of_hyp[h] = -1;
}

// The counts of one matched frame.
void CountFrame(const Frame& fr, ClearMotState* s, MotMetrics* m) {
  const int ng = static_cast<int>(fr.gt_ids.size()), nh = static_cast<int>(fr.hyp_ids.size());
  std::size_t frame_matches = 0;
  for (int r = 0; r < ng; ++r) {
    const int g = fr.gt_ids[r];
    const bool tracked = s->row_match[r] >= 0;
    ++s->gt_frames[g];
    if (tracked) {
      ++frame_matches;
      ++s->gt_tracked_frames[g];
      s->distance_sum += s->dist[r * nh + s->row_match[r]];
      if (s->gt_ever_tracked[g] && !s->gt_prev_tracked[g]) ++m->fragmentations;
      s->gt_ever_tracked[g] = 1;
    }
    s->gt_prev_tracked[g] = tracked ? 1 : 0;
  }
  m->matches += frame_matches;
  m->misses += static_cast<std::size_t>(ng) - frame_matches;
  m->false_positives += static_cast<std::size_t>(nh) - frame_matches;
}

}  // namespace

void ComputeClearMot(const std::vector<Frame>& frames,
                     int num_gt_ids,
                     int num_hyp_ids,
                     double threshold_m,
                     MotMetrics* metrics) {
  MotMetrics& m = *metrics;
  ClearMotState s(num_gt_ids, num_hyp_ids);
  for (const Frame& fr : frames) {
    MatchFrame(fr, threshold_m, &s, &m);
    CountFrame(fr, &s, &m);
  }
  const double gt_n = static_cast<double>(m.gt_points);
  m.mota = 1.0 - static_cast<double>(m.misses + m.false_positives + m.id_switches) / gt_n;
  m.motp_m = m.matches > 0 ? s.distance_sum / static_cast<double>(m.matches) : threshold_m;
  for (int g = 0; g < num_gt_ids; ++g) {
    const double ratio =
        static_cast<double>(s.gt_tracked_frames[g]) / static_cast<double>(s.gt_frames[g]);
    if (ratio >= 0.8) {
      ++m.mostly_tracked;
    } else if (ratio < 0.2) {
      ++m.mostly_lost;
    } else {
      ++m.partially_tracked;
    }
  }
}

}  // namespace bcm::evaluation::mot_internal
