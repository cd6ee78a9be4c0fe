#include "bcm/evaluation/mot/mot_evaluation.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"
#include "bcm/estimation/people/assignment.h"

namespace bcm::evaluation {
namespace {

// An allowed pair of a bipartite problem: row r, column c, its value.
struct Edge {
  int r;
  int c;
  double value;
};

// Union-find over rows [0, rows) and columns [rows, rows + cols).
int Find(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

enum class Objective {
  // Most pairs, then least summed value (edge values are costs; the
  // CLEAR-MOT distance assignment).
  kMostPairsLeastCost,
  // Greatest summed value (edge values > 0 are weights; IDF1, HOTA).
  kMaxWeight,
};

// Optimal bipartite matching over the edges, solved per connected component
// of the edge graph (an optimum of the whole is the union of the
// components' optima), so that a large but sparse problem (thousands of ids,
// each meeting a few) stays cheap. Returns the chosen edges' indices.
std::vector<std::size_t> Match(int rows,
                               int cols,
                               const std::vector<Edge>& edges,
                               Objective objective) {
  std::vector<std::size_t> chosen;
  if (edges.empty()) return chosen;
  std::vector<int> parent(static_cast<std::size_t>(rows + cols));
  std::iota(parent.begin(), parent.end(), 0);
  for (const Edge& e : edges) {
    const int a = Find(parent, e.r), b = Find(parent, rows + e.c);
    if (a != b) parent[a] = b;
  }
  // Edges grouped by component root.
  std::vector<std::size_t> order(edges.size());
  std::iota(order.begin(), order.end(), 0);
  std::vector<int> root(edges.size());
  for (std::size_t k = 0; k < edges.size(); ++k) root[k] = Find(parent, edges[k].r);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return root[a] != root[b] ? root[a] < root[b] : a < b;
  });
  std::vector<int> local(static_cast<std::size_t>(rows + cols), -1);
  for (std::size_t begin = 0; begin < order.size();) {
    std::size_t end = begin;
    while (end < order.size() && root[order[end]] == root[order[begin]]) ++end;
    if (end - begin == 1) {
      chosen.push_back(order[begin]);
      begin = end;
      continue;
    }
    // Local indices of the component's rows and columns.
    std::vector<int> row_ids, col_ids;
    for (std::size_t k = begin; k < end; ++k) {
      const Edge& e = edges[order[k]];
      if (local[e.r] < 0) {
        local[e.r] = static_cast<int>(row_ids.size());
        row_ids.push_back(e.r);
      }
      if (local[rows + e.c] < 0) {
        local[rows + e.c] = static_cast<int>(col_ids.size());
        col_ids.push_back(e.c);
      }
    }
    // A non-edge is forbidden when pairs count first; when only the weight
    // counts it costs 0, so every full assignment is allowed and the least
    // cost one (cost -weight) is a greatest-weight matching plus zero pairs.
    const double non_edge = objective == Objective::kMaxWeight ? 0.0 : estimation::kForbidden;
    Eigen::MatrixXd cost = Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(row_ids.size()),
                                                     static_cast<Eigen::Index>(col_ids.size()),
                                                     non_edge);
    std::vector<std::size_t> edge_at(row_ids.size() * col_ids.size(), edges.size());
    for (std::size_t k = begin; k < end; ++k) {
      const Edge& e = edges[order[k]];
      const int lr = local[e.r], lc = local[rows + e.c];
      cost(lr, lc) = objective == Objective::kMaxWeight ? -e.value : e.value;
      edge_at[static_cast<std::size_t>(lr) * col_ids.size() + lc] = order[k];
    }
    const std::vector<int> col_of_row = estimation::SolveAssignment(cost);
    for (std::size_t lr = 0; lr < col_of_row.size(); ++lr) {
      if (col_of_row[lr] < 0) continue;
      const std::size_t k = edge_at[lr * col_ids.size() + col_of_row[lr]];
      if (k < edges.size()) chosen.push_back(k);
    }
    for (int r : row_ids) local[r] = -1;
    for (int c : col_ids) local[rows + c] = -1;
    begin = end;
  }
  return chosen;
}

std::uint64_t PairKey(int g, int h) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(g)) << 32) |
         static_cast<std::uint32_t>(h);
}

std::string Describe(const char* set, std::size_t index, const TrackPoint& p) {
  char buf[160];
  std::snprintf(buf, sizeof(buf), "%s point %zu (t %.6f s, id %d)", set, index, p.t, p.id);
  return buf;
}

void CheckFinite(const std::vector<TrackPoint>& points, const char* set) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    const TrackPoint& p = points[i];
    if (!std::isfinite(p.t) || !p.p.allFinite()) {
      throw InputError("EvaluateMot: " + Describe(set, i, p) +
                       " has a non-finite time or position (all must be finite)");
    }
  }
}

// One frame: indices (into the dense id numbering) and positions.
struct Frame {
  double t = 0.0;
  std::vector<int> gt_ids, hyp_ids;
  std::vector<Eigen::Vector2d> gt_p, hyp_p;
};

// Dense numbering of the ids of a set, in order of first appearance.
struct IdIndex {
  std::unordered_map<int, int> dense;
  int Get(int id) {
    const auto [it, inserted] = dense.emplace(id, static_cast<int>(dense.size()));
    return it->second;
  }
  int size() const { return static_cast<int>(dense.size()); }
};

void CheckUniqueInFrame(const std::vector<int>& ids,
                        std::vector<int>& seen_frame,
                        int frame,
                        const char* set,
                        const std::vector<std::size_t>& point_of,
                        const std::vector<TrackPoint>& points) {
  for (std::size_t k = 0; k < ids.size(); ++k) {
    if (seen_frame[ids[k]] == frame) {
      throw InputError("EvaluateMot: " + Describe(set, point_of[k], points[point_of[k]]) +
                       ": its id appears twice in the frame (an id may appear once per frame)");
    }
    seen_frame[ids[k]] = frame;
  }
}

}  // namespace

std::string ToString(UnmatchedTrackTimes v) {
  switch (v) {
    case UnmatchedTrackTimes::kRefuse:
      return "refuse";
    case UnmatchedTrackTimes::kIgnore:
      return "ignore";
    case UnmatchedTrackTimes::kFalsePositives:
      return "false-positives";
  }
  internal::FailCheck(__FILE__,
                      __LINE__,
                      "a valid UnmatchedTrackTimes",
                      "value " + std::to_string(static_cast<int>(v)));
}

UnmatchedTrackTimes UnmatchedTrackTimesFromString(const std::string& name) {
  for (UnmatchedTrackTimes v : {UnmatchedTrackTimes::kRefuse,
                                UnmatchedTrackTimes::kIgnore,
                                UnmatchedTrackTimes::kFalsePositives}) {
    if (ToString(v) == name) return v;
  }
  throw InputError("unmatched track times '" + name +
                   "' is not one of 'refuse', 'ignore', 'false-positives'");
}

bool MotEvaluationOptions::IsValid(std::string* why) const {
  OptionCheck check(why);
  // Values print as std::to_string writes them.
  check.Rule(std::isfinite(threshold_m) && threshold_m > 0.0,
             "threshold_m",
             std::to_string(threshold_m),
             "must be finite and > 0");
  check.Rule(std::isfinite(time_tolerance_s) && time_tolerance_s >= 0.0,
             "time_tolerance_s",
             std::to_string(time_tolerance_s),
             "must be finite and >= 0");
  check.Rule(unmatched_track_times == UnmatchedTrackTimes::kRefuse ||
                 unmatched_track_times == UnmatchedTrackTimes::kIgnore ||
                 unmatched_track_times == UnmatchedTrackTimes::kFalsePositives,
             "unmatched_track_times",
             static_cast<int>(unmatched_track_times),
             "is not a value of UnmatchedTrackTimes");
  return check.ok();
}

double HotaAlpha(int index) { return 0.05 * (index + 1); }

std::string MotMetrics::BriefReport() const {
  char buf[512];
  std::snprintf(buf,
                sizeof(buf),
                "MOTA %.4f MOTP %.4f m IDF1 %.4f (IDP %.4f IDR %.4f) HOTA %.4f (DetA %.4f AssA "
                "%.4f LocA %.4f); %zu frames, %zu GT points of %zu tracks, %zu hypothesis points "
                "of %zu tracks; %zu matches, %zu FP, %zu FN, %zu ID switches, %zu fragmentations; "
                "MT %zu PT %zu ML %zu",
                mota,
                motp_m,
                idf1,
                idp,
                idr,
                hota,
                deta,
                assa,
                loca,
                frames,
                gt_points,
                gt_tracks,
                hyp_points,
                hyp_tracks,
                matches,
                false_positives,
                misses,
                id_switches,
                fragmentations,
                mostly_tracked,
                partially_tracked,
                mostly_lost);
  std::string out = buf;
  if (hyp_only_frames > 0) {
    out += "; " + std::to_string(hyp_only_frames) +
           " frames with hypothesis points and no ground truth (all false positives)";
  }
  if (ignored_hyp_points > 0) {
    out +=
        "; " + std::to_string(ignored_hyp_points) + " hypothesis points near no GT frame ignored";
  }
  return out;
}

MotMetrics EvaluateMot(const std::vector<TrackPoint>& gt,
                       const std::vector<TrackPoint>& hyp,
                       const MotEvaluationOptions& options) {
  ThrowIfInvalid<std::invalid_argument>(options, "MotEvaluationOptions: ");
  if (gt.empty()) {
    throw InputError(
        "EvaluateMot: the ground truth has no point: MOTA, IDF1 and HOTA are ratios over the "
        "ground-truth points and are undefined without any");
  }
  CheckFinite(gt, "ground-truth");
  CheckFinite(hyp, "hypothesis");
  const double tol = options.time_tolerance_s;
  const double thr = options.threshold_m;

  // Frames from the sorted ground-truth times.
  std::vector<std::size_t> gt_order(gt.size());
  std::iota(gt_order.begin(), gt_order.end(), 0);
  std::stable_sort(gt_order.begin(), gt_order.end(), [&](std::size_t a, std::size_t b) {
    return gt[a].t < gt[b].t;
  });
  std::vector<Frame> frames;
  std::vector<std::vector<std::size_t>> gt_point_of, hyp_point_of;  // per frame
  IdIndex gt_index, hyp_index;
  for (std::size_t k = 0; k < gt_order.size(); ++k) {
    const std::size_t i = gt_order[k];
    if (k == 0 || gt[i].t - gt[gt_order[k - 1]].t > tol) {
      frames.emplace_back();
      frames.back().t = gt[i].t;
      gt_point_of.emplace_back();
    } else if (gt[i].t - frames.back().t > tol) {
      char buf[200];
      std::snprintf(buf,
                    sizeof(buf),
                    "the ground-truth times from %.6f s to %.6f s follow each other within the "
                    "time tolerance %.6g s but span more than it: the frames are ambiguous",
                    frames.back().t,
                    gt[i].t,
                    tol);
      throw InputError(std::string("EvaluateMot: ") + buf);
    }
    frames.back().gt_ids.push_back(gt_index.Get(gt[i].id));
    frames.back().gt_p.push_back(gt[i].p);
    gt_point_of.back().push_back(i);
  }
  hyp_point_of.resize(frames.size());
  const std::size_t gt_frame_count = frames.size();
  std::size_t ignored = 0;
  std::vector<std::size_t> orphans;  // kFalsePositives: points near no ground-truth frame
  for (std::size_t i = 0; i < hyp.size(); ++i) {
    const double t = hyp[i].t;
    auto it = std::lower_bound(
        frames.begin(), frames.end(), t, [](const Frame& f, double v) { return f.t < v; });
    std::size_t best = frames.size();
    double best_dt = std::numeric_limits<double>::infinity();
    if (it != frames.end()) {
      best = static_cast<std::size_t>(it - frames.begin());
      best_dt = std::abs(it->t - t);
    }
    if (it != frames.begin() && std::abs((it - 1)->t - t) < best_dt) {
      best = static_cast<std::size_t>(it - 1 - frames.begin());
      best_dt = std::abs((it - 1)->t - t);
    }
    if (best_dt > tol) {
      if (options.unmatched_track_times == UnmatchedTrackTimes::kIgnore) {
        ++ignored;
        continue;
      }
      if (options.unmatched_track_times == UnmatchedTrackTimes::kFalsePositives) {
        orphans.push_back(i);
        continue;
      }
      char buf[200];
      std::snprintf(buf,
                    sizeof(buf),
                    ": the nearest ground-truth frame is at %.6f s, more than the time tolerance "
                    "%.6g s away (every track time must be a ground-truth time)",
                    frames[best].t,
                    tol);
      throw InputError("EvaluateMot: " + Describe("hypothesis", i, hyp[i]) + buf);
    }
    frames[best].hyp_ids.push_back(hyp_index.Get(hyp[i].id));
    frames[best].hyp_p.push_back(hyp[i].p);
    hyp_point_of[best].push_back(i);
  }
  // Frames of their own, without ground truth, for the orphans (after the
  // ground-truth frames: frames without ground truth change no CLEAR state).
  std::stable_sort(orphans.begin(), orphans.end(), [&](std::size_t a, std::size_t b) {
    return hyp[a].t < hyp[b].t;
  });
  for (std::size_t k = 0; k < orphans.size(); ++k) {
    const std::size_t i = orphans[k];
    if (k == 0 || hyp[i].t - hyp[orphans[k - 1]].t > tol) {
      frames.emplace_back();
      frames.back().t = hyp[i].t;
      hyp_point_of.emplace_back();
      gt_point_of.emplace_back();
    } else if (hyp[i].t - frames.back().t > tol) {
      char buf[200];
      std::snprintf(buf,
                    sizeof(buf),
                    "the hypothesis times without ground truth from %.6f s to %.6f s follow "
                    "each other within the time tolerance %.6g s but span more than it: the "
                    "frames are ambiguous",
                    frames.back().t,
                    hyp[i].t,
                    tol);
      throw InputError(std::string("EvaluateMot: ") + buf);
    }
    frames.back().hyp_ids.push_back(hyp_index.Get(hyp[i].id));
    frames.back().hyp_p.push_back(hyp[i].p);
    hyp_point_of.back().push_back(i);
  }
  const int G = gt_index.size(), H = hyp_index.size();
  {
    std::vector<int> seen_gt(G, -1), seen_hyp(H, -1);
    for (std::size_t f = 0; f < frames.size(); ++f) {
      CheckUniqueInFrame(
          frames[f].gt_ids, seen_gt, static_cast<int>(f), "ground-truth", gt_point_of[f], gt);
      CheckUniqueInFrame(
          frames[f].hyp_ids, seen_hyp, static_cast<int>(f), "hypothesis", hyp_point_of[f], hyp);
    }
  }

  MotMetrics m;
  m.frames = gt_frame_count;
  m.hyp_only_frames = frames.size() - gt_frame_count;
  m.gt_points = gt.size();
  m.gt_tracks = static_cast<std::size_t>(G);
  m.hyp_points = hyp.size() - ignored;
  m.hyp_tracks = static_cast<std::size_t>(H);
  m.ignored_hyp_points = ignored;

  // CLEAR-MOT state.
  std::vector<int> gt_last_hyp(G, -1), hyp_last_gt(H, -1);
  std::vector<std::size_t> gt_frames(G, 0), gt_tracked_frames(G, 0);
  std::vector<char> gt_prev_tracked(G, 0), gt_ever_tracked(G, 0);
  double distance_sum = 0.0;
  // IDF1: frames in which each id pair matches.
  std::unordered_map<std::uint64_t, std::size_t> id_pair_matches;
  // HOTA: potential association per pair, frames per id.
  std::unordered_map<std::uint64_t, double> potential;
  std::vector<double> gt_count(G, 0.0), hyp_count(H, 0.0);

  std::vector<int> col_of_hyp(H, -1);  // this frame's column of each hyp id
  std::vector<double> dist, sim, row_sum, col_sum;
  std::vector<int> row_match, col_match;
  std::vector<Edge> edges;
  for (const Frame& fr : frames) {
    const int ng = static_cast<int>(fr.gt_ids.size()), nh = static_cast<int>(fr.hyp_ids.size());
    dist.assign(static_cast<std::size_t>(ng) * nh, 0.0);
    for (int r = 0; r < ng; ++r) {
      for (int c = 0; c < nh; ++c) dist[r * nh + c] = (fr.gt_p[r] - fr.hyp_p[c]).norm();
    }
    for (int c = 0; c < nh; ++c) col_of_hyp[fr.hyp_ids[c]] = c;

    // CLEAR-MOT: kept correspondences, then the optimal assignment of the rest.
    row_match.assign(ng, -1);
    col_match.assign(nh, -1);
    for (int r = 0; r < ng; ++r) {
      const int g = fr.gt_ids[r], h = gt_last_hyp[g];
      if (h < 0 || hyp_last_gt[h] != g) continue;
      const int c = col_of_hyp[h];
      if (c < 0 || dist[r * nh + c] > thr) continue;
      row_match[r] = c;
      col_match[c] = r;
    }
    edges.clear();
    for (int r = 0; r < ng; ++r) {
      if (row_match[r] >= 0) continue;
      for (int c = 0; c < nh; ++c) {
        if (col_match[c] < 0 && dist[r * nh + c] <= thr) edges.push_back({r, c, dist[r * nh + c]});
      }
    }
    for (std::size_t k : Match(ng, nh, edges, Objective::kMostPairsLeastCost)) {
      const int r = edges[k].r, c = edges[k].c;
      const int g = fr.gt_ids[r], h = fr.hyp_ids[c];
      if (gt_last_hyp[g] >= 0 && gt_last_hyp[g] != h) ++m.id_switches;
      gt_last_hyp[g] = h;
      hyp_last_gt[h] = g;
      row_match[r] = c;
      col_match[c] = r;
    }
    std::size_t frame_matches = 0;
    for (int r = 0; r < ng; ++r) {
      const int g = fr.gt_ids[r];
      const bool tracked = row_match[r] >= 0;
      ++gt_frames[g];
      if (tracked) {
        ++frame_matches;
        ++gt_tracked_frames[g];
        distance_sum += dist[r * nh + row_match[r]];
        if (gt_ever_tracked[g] && !gt_prev_tracked[g]) ++m.fragmentations;
        gt_ever_tracked[g] = 1;
      }
      gt_prev_tracked[g] = tracked ? 1 : 0;
    }
    m.matches += frame_matches;
    m.misses += static_cast<std::size_t>(ng) - frame_matches;
    m.false_positives += static_cast<std::size_t>(nh) - frame_matches;

    // IDF1 counts and the HOTA potential association.
    sim.assign(dist.size(), 0.0);
    row_sum.assign(ng, 0.0);
    col_sum.assign(nh, 0.0);
    for (int r = 0; r < ng; ++r) {
      for (int c = 0; c < nh; ++c) {
        const double d = dist[r * nh + c];
        if (d <= thr) ++id_pair_matches[PairKey(fr.gt_ids[r], fr.hyp_ids[c])];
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
        potential[PairKey(fr.gt_ids[r], fr.hyp_ids[c])] += s / (row_sum[r] + col_sum[c] - s);
      }
    }
    for (int g : fr.gt_ids) gt_count[g] += 1.0;
    for (int h : fr.hyp_ids) hyp_count[h] += 1.0;
    for (int h : fr.hyp_ids) col_of_hyp[h] = -1;
  }

  // CLEAR-MOT figures.
  const double gt_n = static_cast<double>(m.gt_points);
  m.mota = 1.0 - static_cast<double>(m.misses + m.false_positives + m.id_switches) / gt_n;
  m.motp_m = m.matches > 0 ? distance_sum / static_cast<double>(m.matches) : thr;
  for (int g = 0; g < G; ++g) {
    const double ratio =
        static_cast<double>(gt_tracked_frames[g]) / static_cast<double>(gt_frames[g]);
    if (ratio >= 0.8) {
      ++m.mostly_tracked;
    } else if (ratio < 0.2) {
      ++m.mostly_lost;
    } else {
      ++m.partially_tracked;
    }
  }

  // Identity measures: the id matching of greatest IDTP.
  {
    std::vector<Edge> id_edges;
    id_edges.reserve(id_pair_matches.size());
    for (const auto& [key, count] : id_pair_matches) {
      id_edges.push_back({static_cast<int>(key >> 32),
                          static_cast<int>(key & 0xffffffffu),
                          static_cast<double>(count)});
    }
    // Deterministic order (the map's is not).
    std::sort(id_edges.begin(), id_edges.end(), [](const Edge& a, const Edge& b) {
      return a.r != b.r ? a.r < b.r : a.c < b.c;
    });
    for (std::size_t k : Match(G, H, id_edges, Objective::kMaxWeight)) {
      m.idtp += static_cast<std::size_t>(id_edges[k].value);
    }
    const double idtp = static_cast<double>(m.idtp);
    const double hyp_n = static_cast<double>(m.hyp_points);
    m.idr = idtp / gt_n;
    m.idp = m.hyp_points > 0 ? idtp / hyp_n : 0.0;
    m.idf1 = 2.0 * idtp / (gt_n + hyp_n);
  }

  // HOTA: per frame, the assignment of greatest sum A(g, h) S(g, h).
  std::array<double, kHotaAlphaCount> tp{}, loc_sum{};
  std::unordered_map<std::uint64_t, std::array<double, kHotaAlphaCount>> match_count;
  for (const Frame& fr : frames) {
    const int ng = static_cast<int>(fr.gt_ids.size()), nh = static_cast<int>(fr.hyp_ids.size());
    edges.clear();
    std::vector<double> pair_sim;
    for (int r = 0; r < ng; ++r) {
      for (int c = 0; c < nh; ++c) {
        const double s = std::max(0.0, 1.0 - (fr.gt_p[r] - fr.hyp_p[c]).norm() / thr);
        if (s <= 0.0) continue;
        const int g = fr.gt_ids[r], h = fr.hyp_ids[c];
        const double pot = potential.at(PairKey(g, h));
        const double a = pot / (gt_count[g] + hyp_count[h] - pot);
        edges.push_back({r, c, a * s});
        pair_sim.push_back(s);
      }
    }
    for (std::size_t k : Match(ng, nh, edges, Objective::kMaxWeight)) {
      const double s = pair_sim[k];
      const std::uint64_t key = PairKey(fr.gt_ids[edges[k].r], fr.hyp_ids[edges[k].c]);
      for (int a = 0; a < kHotaAlphaCount; ++a) {
        if (s < HotaAlpha(a) - std::numeric_limits<double>::epsilon()) continue;
        tp[a] += 1.0;
        loc_sum[a] += s;
        match_count[key][a] += 1.0;  // value-initialised to zeros on first use
      }
    }
  }
  const double hyp_n = static_cast<double>(m.hyp_points);
  for (int a = 0; a < kHotaAlphaCount; ++a) {
    // TP + FN = GT and TP + FP = HYP: TP + FN + FP = GT + HYP - TP.
    m.deta_alpha[a] = tp[a] / std::max(1.0, gt_n + hyp_n - tp[a]);
    double ass = 0.0;
    for (const auto& [key, counts] : match_count) {
      const double c = counts[a];
      if (c <= 0.0) continue;
      const int g = static_cast<int>(key >> 32), h = static_cast<int>(key & 0xffffffffu);
      ass += c * c / std::max(1.0, gt_count[g] + hyp_count[h] - c);
    }
    m.assa_alpha[a] = ass / std::max(1.0, tp[a]);
    m.hota_alpha[a] = std::sqrt(m.deta_alpha[a] * m.assa_alpha[a]);
    m.loca_alpha[a] = tp[a] > 0.0 ? loc_sum[a] / tp[a] : 1.0;
  }
  auto mean = [](const std::array<double, kHotaAlphaCount>& v) {
    return std::accumulate(v.begin(), v.end(), 0.0) / kHotaAlphaCount;
  };
  m.hota = mean(m.hota_alpha);
  m.deta = mean(m.deta_alpha);
  m.assa = mean(m.assa_alpha);
  m.loca = mean(m.loca_alpha);
  return m;
}

}  // namespace bcm::evaluation
