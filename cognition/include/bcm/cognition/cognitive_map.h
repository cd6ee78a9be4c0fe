// The probabilistic behavior cognitive map (paper Sec. 3 and 4.2):
// a grid over the map frame with, per cell, the evidence of what people do
// there (a Dirichlet posterior over the body behaviors stand / sit / pick
// up), how often anyone is there at all (seen-but-empty evidence against
// person evidence, a Beta posterior on occupancy), the LMA hand features
// recorded there (a bounded set of prototypes per body behavior) and when it
// was observed. It judges an observed person-interval normal or abnormal,
// forgets with a half-life, re-learns a region whose recent evidence
// contradicts it, and saves itself atomically with a checksum.
//
// Pipeline: SLAMMOT tracks (position + covariance per 1 s interval) + body
// behavior probabilities (perception) + LMA intervals -> PersonInterval
// (a plain struct, so the map is testable without estimation) -> here ->
// response accumulators (response_accumulator.h) -> policy.
//
//   bcm::cognition::CognitiveMap map;                // 7 m x 7 m, 30 cm cells
//   bcm::cognition::PersonInterval in;
//   in.t_s = 12.0; in.p_map_person = {2.0, 3.1};
//   in.covariance_map = 0.01 * Eigen::Matrix2d::Identity();
//   in.body_probabilities = {0.9, 0.05, 0.05};      // stand, sit, pick up
//   auto summary = map.Record({in});                 // counts, masses
//   auto seen = map.RecordEmpty(visible_empty_cells, 12.0);
//   auto judged = map.Judge(in);                     // score, decision
//   map.Save("exhibition.bcmmap");
//   auto again = bcm::cognition::CognitiveMap::Load("exhibition.bcmmap");
//
// Recording. An interval of weight w (its duration in s, default 1) at mean
// mu with covariance S is spread over the cells by the Gaussian N(mu, S):
// the candidate cells are those meeting the box mu +- k sqrt(diag S) (k =
// truncation_sigma); each gets the Gaussian's exact mass over its square
// (axis-aligned S: the product of the erf differences of its column and
// row; otherwise x by 6- to 8-point Gauss-Legendre per piece of a column,
// y|x by the normal CDF (a 64-per-unit Taylor table, 1e-16): the
// conditional of a 2D Gaussian is Gaussian), and the masses are divided by their sum Z
// over the candidate cells, so each interval spreads exactly w (renormalisation over the
// truncation: the mass 1 - Z beyond the box is counted in
// RecordSummary::truncated_mass, in units of w). Candidate cells outside the
// grid keep their share out of the map (counted as mass_outside_grid, never
// wrapped or clamped onto the border). A cell's share m goes to behavior b
// as m p_b / sum(p) (sum(p) is within probability_tolerance of 1; dividing by
// it makes the recorded mass exactly the in-grid weight). Intervals faster
// than pedestrian_speed_mps are pedestrians: not recorded, counted.
//
// A batch (all intervals of one time step) is applied in a canonical order
// (sorted by its content), so the order of the records within a batch does
// not change the map, to the last bit. Times: no record may be older than
// the newest time the map has seen (InputError: time going backwards).
//
// Forgetting: evidence decays by 2^(-age / half_life_s); infinite (the
// default, the paper's behavior) is plain counting, with no arithmetic on
// the stored values at all. Implemented with one scale per evidence kind
// (values stored relative to a reference time, rebased before they could
// overflow), so recording stays O(cells touched).
//
// Change detection (DetectChanges): a second, fast-decaying copy of the
// person evidence (recent_half_life_s) is compared with the long-term map
// over each (2 r + 1)^2 block of cells. When the block holds at least
// change_min_recent_s of recent person evidence, that evidence came in at
// least change_min_visits separate visits within change_window_s (each
// cell keeps a 64-bit mask of the time bins, window / 64 wide, in which it
// got at least 5 % of an interval's person evidence; gaps up to
// change_visit_gap_s join one visit), and
// the share of it that the long-term map calls abnormal exceeds
// change_contradiction, the block's long-term evidence is replaced by its
// recent evidence and its hand prototypes dropped: a moved exhibit is
// learnt again. By the amount of evidence alone a new, briefly used place
// and a long abnormal episode look alike; by the visits they do not (one
// episode is one visit however long). A place that merely falls quiet is
// left to forgetting.
//
// Provisional evidence (PersonInterval::provisional, for intervals the
// caller judged abnormal): recorded in the recent copy and the visit bins
// only, hands not learnt; the long-term map takes it when its block is
// re-learnt. So an abnormal visitor cannot make their own place normal
// while they stay, and a moved exhibit still is learnt.
//
// Hand prototypes (bounded, online clustering, not reservoir sampling): per
// cell and body behavior at most max_prototypes weighted means of LMA
// intervals. A new interval (recorded at the cell of the person's mean, in
// each layer with p_b >= prototype_min_probability, weight w p_b) joins the
// most similar prototype (fused similarity of perception's HandSimilarity +
// Sugeno integral with hand_densities) if that similarity is >=
// prototype_merge_similarity or the cell is full, else starts a new one.
// Chosen over reservoir sampling because the normality check compares with
// the nearest recorded execution: clustering keeps every execution seen
// (as a mean) with its weight, is deterministic, and forgets with the same
// half-life; a reservoir keeps random raw samples and drops rare ones.
//
// Normality (Judge), per cell of the person's spread, weighted by its mass:
//   body      = sum_b q_b P(ratio_b >= frequency_threshold), ratio_b ~ the
//               Dirichlet marginal Beta(alpha_b, alpha_0 - alpha_b): the
//               paper's frequency-ratio test, made probabilistic;
//   occupancy = P(occupancy >= occupancy_threshold) of the place around the
//               person: the observed Gaussian widened by
//               occupancy_smoothing_m (isotropic sd), its effective area A =
//               2 pi sqrt(det) (>= one cell); occupancy ~ Beta(prior + P,
//               prior + E), P = the share-weighted mean person evidence of
//               the cells times A / cell area (someone anywhere in the
//               place), E = their share-weighted mean seen-empty evidence.
//               "Seen, nobody does anything here" (a tour path) is
//               abnormal; a visitor at the edge of a used spot is not
//               judged by one sparse 30 cm cell. occupancy_smoothing_m = 0:
//               over the observed spread, with the counts of one cell;
//   hand      = best fused similarity of the observed LMA interval to the
//               prototypes of its most likely behavior's layer within
//               hand_search_radius_cells (absent without features or
//               prototypes).
// score = min(body, occupancy, hand); normal iff score >= normality_threshold.
// The paper defines a frequency threshold and a response threshold but does
// not print their values; our defaults: frequency_threshold 0.1,
// occupancy_threshold 0.05, normality_threshold 0.5 (each test "more likely
// normal than not"; 0.5 is also the hand library's same-behavior threshold).
// A person whose in-grid spread falls mostly (>= 50 %) on cells never
// observed, or entirely outside the grid, or with more candidate cells than
// max_cells_per_interval, is kUnseen (score 1: nothing to judge against).
//
// Memory: 10 doubles + 3 64-bit words (104 bytes) per cell, plus per hand
// prototype 22 series of num_samples doubles, 22 weights and a weight (about
// 2 kB with the heap overhead), stored only in cells where hands were recorded.
// Cost (one core, Release, tests/benchmarks/cognitive_map_benchmark,
// docs/cognitive-map.md): recording without hand features, sigma 10 cm,
// about 2.3 million intervals/s for axis-aligned covariances (cell masses
// as products of erf differences) and about 800 000/s for correlated ones
// (about 250 000/s at sigma 40 cm); no allocation per call once the
// per-thread scratch buffers have grown. Probability about 6 ns; Query
// (4 credible intervals) about 3.7 us; Judge about 7.7 us.
//
// File format (version 2, binary, little-endian): "BCMCMAP1" magic, u32
// version, u64 payload size, payload, u32 CRC32 (zlib) of the payload.
// Written with bcm::WriteFileAtomically (temporary file, fsync, rename).
#ifndef BCM_COGNITION_COGNITIVE_MAP_H_
#define BCM_COGNITION_COGNITIVE_MAP_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "bcm/perception/behavior.h"
#include "bcm/perception/hand/hand_similarity.h"
#include "bcm/perception/hand/lma_features.h"

namespace bcm::cognition {

inline constexpr int kNumBodyBehaviors = perception::kNumBodyBehaviors;

struct CellIndex {
  int ix = 0;  // column, along the map's x axis
  int iy = 0;  // row, along the map's y axis
  bool operator==(const CellIndex& o) const { return ix == o.ix && iy == o.iy; }
  bool operator!=(const CellIndex& o) const { return !(*this == o); }
  bool operator<(const CellIndex& o) const { return iy != o.iy ? iy < o.iy : ix < o.ix; }
};

// One person over one interval (the tracker's 1 s), in the map frame.
struct PersonInterval {
  double t_s = 0.0;                                        // end of the interval; finite
  Eigen::Vector2d p_map_person = Eigen::Vector2d::Zero();  // mean position (m); finite
  Eigen::Matrix2d covariance_map = 0.01 * Eigen::Matrix2d::Identity();  // symmetric PD
  perception::BodyProbabilities body_probabilities{1.0, 0.0, 0.0};  // stand, sit, pick up; sum 1
  double speed_mps = 0.0;                                           // tracked speed; finite, >= 0
  double weight = 1.0;  // evidence weight (interval duration, s); finite, > 0
  std::optional<perception::LmaInterval> hand_features;  // series of num_samples each
  // The caller judged this interval abnormal (Judge): its person evidence
  // goes to the recent copy only (and counts as a visit for change
  // detection), its hand features are not learnt. The long-term map takes it
  // only when DetectChanges re-learns its region, so a scripted abnormal
  // episode cannot make itself normal while it lasts.
  bool provisional = false;
};

enum class Decision : int { kNormal = 0, kAbnormal = 1, kUnseen = 2 };
// "normal", "abnormal", "unseen"; FromString throws InputError otherwise.
std::string_view ToString(Decision d);
Decision DecisionFromString(std::string_view name);

class CognitiveMap {
 public:
  struct Options {
    // Grid: lower-left corner, extent and cell size in the map frame.
    static constexpr double kMaxOriginM = 1e6, kMaxExtentM = 1e6, kMaxCellSizeM = 1000.0;
    double origin_x_m = 0.0;   // in [-1e6, 1e6]
    double origin_y_m = 0.0;   // in [-1e6, 1e6]
    double width_m = 7.0;      // in (0, 1e6]; cells = ceil(width / cell size) (paper: 7 m room)
    double height_m = 7.0;     // in (0, 1e6]
    double cell_size_m = 0.3;  // in (0, 1000] (paper: 30 cm); at most 4096 x 4096 cells
    // Recording.
    double truncation_sigma = 3.0;        // Gaussian truncation box, in sigmas; in [1, 10]
    int max_cells_per_interval = 2500;    // more candidate cells: rejected, counted; >= 1
    double pedestrian_speed_mps = 0.5;    // faster: a pedestrian, not recorded; > 0
    double probability_tolerance = 1e-6;  // |sum p - 1| allowed; in [0, 0.01]
    // Posteriors.
    double dirichlet_prior = 0.5;  // alpha per body behavior; > 0
    double occupancy_prior = 0.5;  // Beta prior on both sides; > 0
    double credible_level = 0.95;  // central credible interval; in (0, 1)
    // Forgetting and change detection.
    double half_life_s = std::numeric_limits<double>::infinity();  // > 0; inf = counting
    double recent_half_life_s = 300.0;   // the fast copy for change detection; finite, > 0
    int change_radius_cells = 1;         // block half-size r; in [0, 20]
    double change_min_recent_s = 120.0;  // recent person evidence needed in a block; > 0
    double change_contradiction = 0.8;   // abnormal share that triggers; in (0, 1]
    // Visits: a block is re-learnt only if its person evidence came in at
    // least change_min_visits separate visits (runs of recorded time bins,
    // bins of change_window_s / 64) within the last change_window_s: a moved
    // exhibit is used again and again, a single abnormal episode is one
    // visit however long it lasts. The window bounds the re-learning time of
    // a place used change_min_visits times in it.
    double change_window_s = 600.0;    // in [64, 1e6]
    int change_min_visits = 3;         // in [1, 32]
    double change_visit_gap_s = 30.0;  // shorter gaps join one visit; in [0, window / 4]
    // Hand prototypes.
    int max_prototypes = 4;                   // per cell and behavior; in [1, 64]
    int num_samples = 5;                      // samples per LMA series; >= 2
    double prototype_merge_similarity = 0.6;  // join the nearest at or above; in [0, 1]
    double prototype_min_probability = 0.3;   // layers with p_b at least this; in (0, 1]
    std::array<double, perception::kNumLmaFeatures> hand_densities = DefaultDensities();
    perception::HandSimilarity::Options similarity;  // (13): slope 13, offset 0.3
    // Normality (see the header comment; the paper prints no values).
    double frequency_threshold = 0.1;   // paper's frequency-ratio threshold; in (0, 1)
    double occupancy_threshold = 0.05;  // in (0, 1)
    // The occupancy test pools the person and seen-empty evidence over the
    // observed spread widened by this isotropic sd (m): the place a visitor
    // uses is the exhibit's spot (tens of cm), not one 30 cm cell. 0 pools
    // over the observed spread alone. In [0, 2].
    double occupancy_smoothing_m = 0.3;
    int hand_search_radius_cells = 1;  // in [0, 10]
    double normality_threshold = 0.5;  // in (0, 1)

    // Densities used when none were learnt: 0.3 for every feature (sum 6.6,
    // lambda in (-1, 0)); set the DensityLearner's F-scores in practice.
    static std::array<double, perception::kNumLmaFeatures> DefaultDensities();
    bool IsValid(std::string* why) const;
    bool operator==(const Options& o) const;
    bool operator!=(const Options& o) const { return !(*this == o); }
  };

  struct RecordSummary {
    std::size_t intervals = 0;       // given
    std::size_t recorded = 0;        // with some mass inside the grid
    std::size_t pedestrians = 0;     // faster than pedestrian_speed_mps: not recorded
    std::size_t provisional = 0;     // of the recorded, provisional (recent evidence only)
    std::size_t outside_grid = 0;    // all their mass outside the grid
    std::size_t too_uncertain = 0;   // more than max_cells_per_interval candidates
    double weight = 0.0;             // sum of the weights of the intervals spread
    double mass_recorded = 0.0;      // of it, inside the grid
    double mass_outside_grid = 0.0;  // of it, outside (not recorded)
    double truncated_mass = 0.0;     // sum w (1 - Z): renormalised away
    std::size_t prototypes_created = 0;
    std::size_t prototypes_merged = 0;
    std::string BriefReport() const;
  };

  struct EmptySummary {
    std::size_t cells = 0;         // recorded as seen empty
    std::size_t outside_grid = 0;  // given but outside the grid: skipped, counted
    std::size_t duplicates = 0;    // repeated in the list: counted once
  };

  struct Interval {  // a posterior mean with its central credible interval
    double mean = 0.0;
    double lower = 0.0;
    double upper = 0.0;
  };

  struct CellQuery {
    CellIndex cell;
    Eigen::Vector2d center_m = Eigen::Vector2d::Zero();
    bool seen = false;                                 // any evidence at all
    std::array<Interval, kNumBodyBehaviors> behavior;  // P(b | cell, someone there)
    perception::BodyBehavior most_likely = perception::BodyBehavior::kStand;
    // The paper's frequency ratio records_b / records (decayed evidence);
    // nullopt when the cell holds no person evidence.
    std::optional<perception::BodyProbabilities> frequency_ratio;
    perception::BodyProbabilities mass{};  // decayed person evidence per behavior (s)
    double empty_evidence = 0.0;           // decayed seen-but-empty evidence (s)
    Interval occupancy;                    // P(someone is recorded here | observed)
    std::uint64_t observations = 0;        // records and empty sightings touching the cell
    double first_observed_s = 0.0;         // 0 when never observed
    double last_observed_s = 0.0;
    std::array<int, kNumBodyBehaviors> prototypes{};  // hand prototypes per layer
  };

  struct Normality {
    double score = 1.0;  // min of the parts present, in [0, 1]
    Decision decision = Decision::kUnseen;
    double body = 1.0;
    double occupancy = 1.0;
    std::optional<double> hand;    // absent without features or prototypes
    double seen_fraction = 0.0;    // share of the in-grid mass on seen cells
    double inside_fraction = 0.0;  // share of the mass inside the grid
  };

  struct Nearby {
    CellIndex cell;
    Eigen::Vector2d center_m = Eigen::Vector2d::Zero();
    perception::BodyBehavior behavior = perception::BodyBehavior::kStand;
    double probability = 0.0;  // posterior mean of that behavior
    double mass = 0.0;         // decayed person evidence in the cell (s)
  };

  struct ChangeSummary {
    std::size_t blocks_tested = 0;   // blocks with enough recent evidence and visits
    std::size_t blocks_changed = 0;  // over the contradiction bound
    std::size_t cells_relearnt = 0;
    std::size_t prototypes_dropped = 0;
  };

  CognitiveMap();
  // Throws std::invalid_argument on invalid options.
  explicit CognitiveMap(const Options& options);

  const Options& options() const { return options_; }
  int cells_x() const { return cells_x_; }
  int cells_y() const { return cells_y_; }
  // Newest time seen (-inf before the first record).
  double time_s() const { return t_now_s_; }

  std::optional<CellIndex> CellAt(const Eigen::Vector2d& p_map) const;
  Eigen::Vector2d CellCenter(const CellIndex& cell) const;
  bool Contains(const CellIndex& cell) const;

  // Records a batch. Throws InputError naming the index, field, value and
  // rule (map unchanged) for a non-finite time or position, a covariance that
  // is not finite, symmetric (1e-9 relative) and positive definite,
  // probabilities outside [0, 1] or not summing to 1 within
  // probability_tolerance, a negative or non-finite speed, a weight not
  // finite and > 0, a feature series whose length is not num_samples or
  // holding a non-finite value, and a time older than time_s().
  [[nodiscard]] RecordSummary Record(const std::vector<PersonInterval>& batch);

  // The robot saw these cells at t_s for duration_s with nobody recorded in
  // them (pedestrians passing count as empty: nobody does a recorded
  // behavior there). Throws InputError (map unchanged) for a non-finite or
  // backwards time or a duration not finite and > 0.
  [[nodiscard]] EmptySummary RecordEmpty(const std::vector<CellIndex>& cells,
                                         double t_s,
                                         double duration_s = 1.0);
  // The same for the cells whose centres lie inside a polygon (map frame,
  // e.g. the visible area minus the people); InputError for fewer than 3
  // vertices or a non-finite vertex.
  [[nodiscard]] EmptySummary RecordEmptyPolygon(const std::vector<Eigen::Vector2d>& polygon_map,
                                                double t_s,
                                                double duration_s = 1.0);
  // Lets time pass (forgetting) without evidence. InputError if backwards.
  void AdvanceTo(double t_s);

  // InputError for a cell outside the grid. Query computes the credible
  // intervals (8 Beta quantiles, tens of microseconds); Probability is the
  // posterior mean alone (a few divisions).
  CellQuery Query(const CellIndex& cell) const;
  double Probability(const CellIndex& cell, perception::BodyBehavior behavior) const;
  // Judges an observed interval (validated as Record does, but its time may
  // be anything). Pedestrians are judged like anyone else.
  Normality Judge(const PersonInterval& observed) const;
  // Cells with person evidence whose centre is within radius_m of p_map,
  // by mass * probability of their most likely behavior, best first.
  std::vector<Nearby> MostLikelyNear(const Eigen::Vector2d& p_map,
                                     double radius_m,
                                     std::size_t max_results = 10) const;

  // Change detection and re-learning at t_s (advances time; see above).
  [[nodiscard]] ChangeSummary DetectChanges(double t_s);

  // Adds the evidence of a map of the same area (equal options, so the same
  // grid): person and empty evidence add (both brought to the later time),
  // observation statistics combine, the other's prototypes join as weighted
  // observations. Throws InputError (map unchanged) if the options differ.
  void Merge(const CognitiveMap& other);

  // Atomic save; IoError on failure.
  void Save(const std::string& path) const;
  std::string Serialize() const;
  // Throws ParseError (path, field) for a missing magic, another version, a
  // truncated or oversized file, a checksum mismatch or invalid content;
  // InputError if the file does not exist.
  static CognitiveMap Load(const std::string& path);
  static CognitiveMap Deserialize(std::string_view bytes, const std::string& path);

  // Exact equality of every stored value.
  bool operator==(const CognitiveMap& o) const;
  bool operator!=(const CognitiveMap& o) const { return !(*this == o); }

 private:
  struct Cell {
    std::array<double, kNumBodyBehaviors> mass{};         // long-term, in long-term units
    double empty = 0.0;                                   // long-term units
    std::array<double, kNumBodyBehaviors> recent_mass{};  // recent units
    double recent_empty = 0.0;                            // recent units
    double first_observed_s = 0.0;
    double last_observed_s = 0.0;
    std::uint64_t observations = 0;
    // Time bins (change_window_s / 64 wide) with person evidence here: bit k
    // is bin visit_bin - k.
    std::uint64_t visit_bins = 0;
    std::int64_t visit_bin = 0;
    bool operator==(const Cell& o) const;
  };
  struct Prototype {
    perception::LmaInterval mean;                                      // weighted mean series
    std::array<double, perception::kNumLmaFeatures> feature_weight{};  // long-term units
    double weight = 0.0;                                               // long-term units
    bool operator==(const Prototype& o) const;
  };
  using Layers = std::array<std::vector<Prototype>, kNumBodyBehaviors>;

  friend class CognitiveMapCodec;

  // `where` names the function; index >= 0 adds "interval <index>".
  void ValidateInterval(const PersonInterval& in, std::string_view where, long index = -1) const;
  void CheckTime(double t_s, std::string_view where, long index = -1) const;
  void Rebase(double t_s);
  double LongScale() const;    // stored long-term value * this = evidence now
  double RecentScale() const;  // stored recent value * this = evidence now
  double LongUnitsAt(double t_s) const;
  double RecentUnitsAt(double t_s) const;
  // Per-cell Gaussian shares (candidate cells incl. outside ones as index -1).
  struct Spread {
    std::vector<std::pair<int, double>> inside;  // cell index, share of the weight (sum <= 1)
    double outside = 0.0;                        // share outside the grid
    double truncated = 0.0;                      // 1 - Z
    bool too_uncertain = false;
  };
  // Fills *spread (its list reused, so no allocation once it has grown).
  void SpreadOf(const PersonInterval& in, Spread* spread) const;
  // P(occupancy >= threshold) of the place `spread` covers, place_cells
  // cells large (see Judge in the header comment).
  double PooledOccupancyScore(const Spread& spread, double place_cells) const;
  // The effective area of a Gaussian, 2 pi sqrt(det), in cells (>= 1).
  double PlaceCells(const Eigen::Matrix2d& covariance_map) const;
  void Observe(Cell& cell, double t_s);
  double PrototypeSimilarity(const Prototype& p, const perception::LmaInterval& x) const;
  // Adds a prototype-weighted observation; returns true if merged.
  bool AddToPrototypes(std::vector<Prototype>& layer,
                       const perception::LmaInterval& x,
                       const std::array<double, perception::kNumLmaFeatures>& feature_weight,
                       double weight);
  double BodyScore(const Cell& cell, const perception::BodyProbabilities& q) const;
  double OccupancyScore(const Cell& cell) const;
  // The visit bins of a cell as of bin `bin` (shifted, older bins dropped).
  static std::uint64_t VisitBinsAt(const Cell& cell, std::int64_t bin);
  static void MarkVisit(Cell& cell, std::int64_t bin);
  std::int64_t VisitBin(double t_s) const;
  int Index(const CellIndex& c) const { return c.iy * cells_x_ + c.ix; }

  Options options_;
  int cells_x_ = 0;
  int cells_y_ = 0;
  double t_now_s_ = -std::numeric_limits<double>::infinity();
  double t_ref_long_s_ = 0.0;    // reference time of the long-term units
  double t_ref_recent_s_ = 0.0;  // reference time of the recent units
  std::vector<Cell> cells_;
  std::map<int, Layers> prototypes_;  // by cell index, only where recorded
};

}  // namespace bcm::cognition

#endif  // BCM_COGNITION_COGNITIVE_MAP_H_
