// Multi-object tracking accuracy in the ground plane: CLEAR-MOT (MOTA,
// MOTP), the identity measures (IDF1, IDP, IDR) and HOTA (DetA, AssA, LocA)
// of a set of people tracks against the ground truth, both as points
// (t, id, position in the map frame, metres). It sits at the end of the
// people-tracking pipeline: `bcm smooth` writes tracks.csv, the simulator
// writes people_gt.csv (track_csv.h reads both), `bcm eval mot` scores them
// (docs/mot-evaluation.md).
//
//   std::vector<TrackPoint> gt = ReadTrackCsv("sim/people_gt.csv").points;
//   std::vector<TrackPoint> hyp = ReadTrackCsv("out/tracks.csv").points;
//   MotMetrics m = EvaluateMot(gt, hyp);  // 0.5 m threshold
//   std::cout << m.BriefReport();
//
// Frames. A frame is a time stamp of the ground truth: ground-truth points
// whose sorted times follow each other within time_tolerance_s form one
// frame (a frame spanning more than the tolerance is an error). Each
// hypothesis point belongs to the frame whose time is nearest, if within the
// tolerance. A hypothesis point near no frame is an error by default; with
// UnmatchedTrackTimes::kIgnore it is left out and counted; with
// kFalsePositives its time becomes a frame without ground truth (all its
// points false positives). A ground-truth frame without hypothesis points
// counts all its points as misses. An id may appear at most once per frame,
// in each set. d is the Euclidean distance in the plane; a pair "matches"
// when d <= threshold_m.
//
// CLEAR-MOT (Bernardin and Stiefelhagen 2008, "Evaluating multiple object
// tracking performance: the CLEAR MOT metrics"). Frame by frame: a
// correspondence (g, h) kept from earlier frames (h the last hypothesis
// matched to g and g the last ground truth matched to h) stays if both are
// present and d <= threshold; the other ground-truth and hypothesis points
// are then assigned optimally (most pairs, then least summed distance;
// pairs beyond the threshold forbidden). A match of g to a hypothesis other
// than the last one g was matched to (in any earlier frame, as TrackEval and
// py-motmetrics count it) is an identity switch (IDSW). Unmatched ground
// truth are misses (FN), unmatched hypotheses false positives (FP).
//   MOTA = 1 - (FN + FP + IDSW) / GT   (in (-inf, 1]; GT = ground-truth points)
//   MOTP = mean d over the matches (m; lower is better)
// A fragmentation is a ground-truth id becoming tracked again after being
// untracked in one of its own frames (Li et al. 2009). A ground-truth id is
// mostly tracked (MT) when matched in >= 80 % of its frames, mostly lost
// (ML) below 20 %, partially tracked (PT) otherwise.
//
// Identity measures (Ristani et al. 2016, "Performance measures and a data
// set for multi-target, multi-camera tracking"). For each pair of ids, the
// number of frames in which both are present and match; ground-truth ids
// are matched one-to-one to hypothesis ids maximising the summed count,
// IDTP (the same bipartite problem as the paper's minimum IDFN + IDFP).
//   IDFN = GT - IDTP, IDFP = HYP - IDTP   (HYP = hypothesis points)
//   IDP = IDTP / HYP, IDR = IDTP / GT, IDF1 = 2 IDTP / (GT + HYP)
//
// HOTA (Luiten et al. 2020, "HOTA: a higher order metric for evaluating
// multi-object tracking", IJCV), computed as the official TrackEval does,
// with the similarity S = max(0, 1 - d / threshold_m) in place of the IoU.
// First, over all frames, the potential association of each id pair,
//   A(g, h) = sum_t S'_t(g, h) / (n_g + n_h - sum_t S'_t(g, h)),
// S'_t = S_t(g, h) / (row sum + column sum - S_t(g, h)) of frame t's
// similarity matrix, n_g, n_h the frames of each id. Then per frame one
// assignment maximising sum A(g, h) S_t(g, h); for each alpha in 0.05, 0.10,
// ..., 0.95 the assigned pairs with S >= alpha are its true positives (TP),
// the rest of each side FN and FP, and for each TP pair c = (g, h):
//   DetA_a = TP / (TP + FN + FP)
//   AssA_a = (1 / TP) sum_c TPA(c) / (TPA(c) + FNA(c) + FPA(c))
//          = (1 / TP) sum_{(g,h)} m(g,h)^2 / (n_g + n_h - m(g,h))
//   HOTA_a = sqrt(DetA_a AssA_a),  LocA_a = mean S over the TP
// (m(g, h): frames in which (g, h) is a TP at alpha). HOTA, DetA, AssA and
// LocA are the means over the 19 alphas.
//
// Conventions where a ratio has no denominator (never NaN): an empty
// ground truth is refused (InputError: nothing to score); with no match,
// MOTP = threshold_m (the worst value it can take); with no hypothesis
// point, IDP = 0; at an alpha with no TP, AssA_a = 0 and LocA_a = 1 (as
// TrackEval).
#ifndef BCM_EVALUATION_MOT_MOT_EVALUATION_H_
#define BCM_EVALUATION_MOT_MOT_EVALUATION_H_

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace bcm::evaluation {

// One position of one track (or ground-truth person) at one time.
struct TrackPoint {
  double t = 0.0;                               // time (s)
  int id = 0;                                   // track or person id
  Eigen::Vector2d p = Eigen::Vector2d::Zero();  // position in the map frame (m)
};

// Hypothesis points at a time with no ground-truth row. A ground truth that
// lists only the people observable at each sensor time (the simulator's
// people_gt.csv) has no row at a time when nobody is observable; a track
// reported then is a false positive if the tracker reports at sensor times
// (kFalsePositives), or cannot be judged (kIgnore).
enum class UnmatchedTrackTimes {
  kRefuse,          // InputError: the files do not belong together
  kIgnore,          // left out, counted in MotMetrics::ignored_hyp_points
  kFalsePositives,  // frames without ground truth: every point there is a FP
};
// "refuse", "ignore", "false-positives".
std::string ToString(UnmatchedTrackTimes v);
// Throws InputError naming the value and the accepted names.
UnmatchedTrackTimes UnmatchedTrackTimesFromString(const std::string& name);

struct MotEvaluationOptions {
  // Largest distance (m) at which a hypothesis matches a ground-truth point
  // (CLEAR-MOT, IDF1) and at which the HOTA similarity reaches 0. > 0, finite.
  double threshold_m = 0.5;
  // Time stamps (s) closer than this are the same frame. >= 0, finite.
  double time_tolerance_s = 1e-3;
  // What becomes of hypothesis points near no ground-truth frame.
  UnmatchedTrackTimes unmatched_track_times = UnmatchedTrackTimes::kRefuse;

  // Names the field, its value and the rule when invalid.
  bool IsValid(std::string* why) const;
};

// The HOTA thresholds: 0.05, 0.10, ..., 0.95.
inline constexpr int kHotaAlphaCount = 19;
double HotaAlpha(int index);

struct MotMetrics {
  // CLEAR-MOT.
  double mota = 0.0;
  double motp_m = 0.0;
  // Identity measures.
  double idf1 = 0.0;
  double idp = 0.0;
  double idr = 0.0;
  std::size_t idtp = 0;
  // HOTA, means over the alphas, and per alpha (index a: HotaAlpha(a)).
  double hota = 0.0;
  double deta = 0.0;
  double assa = 0.0;
  double loca = 0.0;
  std::array<double, kHotaAlphaCount> hota_alpha{};
  std::array<double, kHotaAlphaCount> deta_alpha{};
  std::array<double, kHotaAlphaCount> assa_alpha{};
  std::array<double, kHotaAlphaCount> loca_alpha{};
  // Counts.
  std::size_t gt_points = 0;
  std::size_t gt_tracks = 0;           // distinct ground-truth ids
  std::size_t hyp_points = 0;          // evaluated (ignored ones excluded)
  std::size_t hyp_tracks = 0;          // distinct hypothesis ids among them
  std::size_t ignored_hyp_points = 0;  // kIgnore
  std::size_t hyp_only_frames = 0;     // kFalsePositives: frames without ground truth
  std::size_t matches = 0;             // CLEAR-MOT true positives
  std::size_t false_positives = 0;     // FP
  std::size_t misses = 0;              // FN
  std::size_t id_switches = 0;         // IDSW
  std::size_t fragmentations = 0;
  std::size_t mostly_tracked = 0;
  std::size_t partially_tracked = 0;
  std::size_t mostly_lost = 0;
  std::size_t frames = 0;  // ground-truth frames (hyp_only_frames not included)

  // "MOTA 0.912 MOTP 0.081 m IDF1 0.874 HOTA 0.701 (DetA ..., AssA ...) ..."
  std::string BriefReport() const;
};

// Scores `hyp` against `gt` (both in any order). Throws std::invalid_argument
// for invalid options; InputError, naming the point, for an empty ground
// truth, a non-finite time or position, an id twice in one frame, a
// ground-truth frame spanning more than the tolerance (the same for
// hypothesis-only frames), or (kRefuse) a hypothesis point near no
// ground-truth frame.
MotMetrics EvaluateMot(const std::vector<TrackPoint>& gt,
                       const std::vector<TrackPoint>& hyp,
                       const MotEvaluationOptions& options = {});

}  // namespace bcm::evaluation

#endif  // BCM_EVALUATION_MOT_MOT_EVALUATION_H_
