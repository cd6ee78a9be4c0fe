#include "bcm/evaluation/mot/mot_evaluation.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <unordered_map>
#include <utility>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"
#include "bcm/estimation/people/assignment.h"

#include "mot/mot_metrics_internal.h"

namespace bcm::evaluation {
namespace mot_internal {
namespace {

// Union-find over rows [0, rows) and columns [rows, rows + cols).
int Find(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

}  // namespace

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

}  // namespace mot_internal

namespace {

using mot_internal::Frame;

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

// The frames of an evaluation, and per frame the input index of each point
// (to name it in an error).
struct MotFrames {
  std::vector<Frame> frames;  // ground-truth frames first (in time order)
  std::size_t gt_frame_count = 0;
  std::vector<std::vector<std::size_t>> gt_point_of, hyp_point_of;
  IdIndex gt_index, hyp_index;
  std::size_t ignored_hyp_points = 0;
};

std::vector<std::size_t> SortedByTime(const std::vector<TrackPoint>& points,
                                      std::vector<std::size_t> indices) {
  std::stable_sort(indices.begin(), indices.end(), [&](std::size_t a, std::size_t b) {
    return points[a].t < points[b].t;
  });
  return indices;
}

void AddPoint(
    const TrackPoint& p, std::size_t index, bool hypothesis, std::size_t frame, MotFrames* f) {
  Frame& fr = f->frames[frame];
  if (hypothesis) {
    fr.hyp_ids.push_back(f->hyp_index.Get(p.id));
    fr.hyp_p.push_back(p.p);
    f->hyp_point_of[frame].push_back(index);
  } else {
    fr.gt_ids.push_back(f->gt_index.Get(p.id));
    fr.gt_p.push_back(p.p);
    f->gt_point_of[frame].push_back(index);
  }
}

// Appends the points `order` (sorted by time) as new frames: a point within
// the time tolerance of the previous one joins its frame, and a frame may
// span no more than the tolerance (`times` names the points in that error).
void AppendFrames(const std::vector<TrackPoint>& points,
                  const std::vector<std::size_t>& order,
                  bool hypothesis,
                  const char* times,
                  double tol,
                  MotFrames* f) {
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::size_t i = order[k];
    if (k == 0 || points[i].t - points[order[k - 1]].t > tol) {
      f->frames.emplace_back();
      f->frames.back().t = points[i].t;
      f->gt_point_of.emplace_back();
      f->hyp_point_of.emplace_back();
    } else if (points[i].t - f->frames.back().t > tol) {
      char buf[200];
      std::snprintf(buf,
                    sizeof(buf),
                    "the %s from %.6f s to %.6f s follow each other within the time tolerance "
                    "%.6g s but span more than it: the frames are ambiguous",
                    times,
                    f->frames.back().t,
                    points[i].t,
                    tol);
      throw InputError(std::string("EvaluateMot: ") + buf);
    }
    AddPoint(points[i], i, hypothesis, f->frames.size() - 1, f);
  }
}

// Puts each hypothesis point into the nearest ground-truth frame within the
// time tolerance; the others are counted as ignored, refused, or returned
// (kFalsePositives) as the options say.
std::vector<std::size_t> AssignHypothesisPoints(const std::vector<TrackPoint>& hyp,
                                                const MotEvaluationOptions& options,
                                                MotFrames* f) {
  const double tol = options.time_tolerance_s;
  const std::vector<Frame>& frames = f->frames;
  std::vector<std::size_t> orphans;
  for (std::size_t i = 0; i < hyp.size(); ++i) {
    const double t = hyp[i].t;
    auto it = std::lower_bound(
        frames.begin(), frames.end(), t, [](const Frame& fr, double v) { return fr.t < v; });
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
        ++f->ignored_hyp_points;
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
    AddPoint(hyp[i], i, true, best, f);
  }
  return orphans;
}

// The frames of the points, every check on them done.
MotFrames BuildFrames(const std::vector<TrackPoint>& gt,
                      const std::vector<TrackPoint>& hyp,
                      const MotEvaluationOptions& options) {
  const double tol = options.time_tolerance_s;
  MotFrames f;
  std::vector<std::size_t> all_gt(gt.size());
  std::iota(all_gt.begin(), all_gt.end(), 0);
  AppendFrames(gt, SortedByTime(gt, std::move(all_gt)), false, "ground-truth times", tol, &f);
  f.gt_frame_count = f.frames.size();
  std::vector<std::size_t> orphans = AssignHypothesisPoints(hyp, options, &f);
  // Frames of their own, without ground truth, for the orphans (after the
  // ground-truth frames: frames without ground truth change no CLEAR state).
  AppendFrames(hyp,
               SortedByTime(hyp, std::move(orphans)),
               true,
               "hypothesis times without ground truth",
               tol,
               &f);
  std::vector<int> seen_gt(f.gt_index.size(), -1), seen_hyp(f.hyp_index.size(), -1);
  for (std::size_t i = 0; i < f.frames.size(); ++i) {
    const Frame& fr = f.frames[i];
    const int frame = static_cast<int>(i);
    CheckUniqueInFrame(fr.gt_ids, seen_gt, frame, "ground-truth", f.gt_point_of[i], gt);
    CheckUniqueInFrame(fr.hyp_ids, seen_hyp, frame, "hypothesis", f.hyp_point_of[i], hyp);
  }
  return f;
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
  const MotFrames f = BuildFrames(gt, hyp, options);
  const int G = f.gt_index.size(), H = f.hyp_index.size();

  MotMetrics m;
  m.frames = f.gt_frame_count;
  m.hyp_only_frames = f.frames.size() - f.gt_frame_count;
  m.gt_points = gt.size();
  m.gt_tracks = static_cast<std::size_t>(G);
  m.hyp_points = hyp.size() - f.ignored_hyp_points;
  m.hyp_tracks = static_cast<std::size_t>(H);
  m.ignored_hyp_points = f.ignored_hyp_points;
  mot_internal::ComputeClearMot(f.frames, G, H, options.threshold_m, &m);
  mot_internal::ComputeIdentityMetrics(f.frames, G, H, options.threshold_m, &m);
  mot_internal::ComputeHota(f.frames, G, H, options.threshold_m, &m);
  return m;
}

}  // namespace bcm::evaluation
