#include "bcm/cognition/cognitive_map.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <utility>
#include <vector>

#include "bcm/cognition/beta_distribution.h"
#include "bcm/core/error.h"
#include "bcm/core/format.h"
#include "bcm/core/option_check.h"
#include "bcm/perception/hand/fuzzy_measure.h"

namespace bcm::cognition {
namespace {

using perception::kNumLmaFeatures;
using perception::LmaInterval;

constexpr int kMaxCellsPerSide = 4096;
// A cell gets a visit bin from an interval with at least this share there.
constexpr double kVisitMinShare = 0.05;
// Rebase the stored units once they grow past 2^kMaxExponent.
constexpr double kMaxExponent = 60.0;

// 8-point Gauss-Legendre nodes and weights on [-1, 1].
constexpr std::array<double, 8> kGlNodes = {-0.9602898564975363,
                                            -0.7966664774136267,
                                            -0.5255324099163290,
                                            -0.1834346424956498,
                                            0.1834346424956498,
                                            0.5255324099163290,
                                            0.7966664774136267,
                                            0.9602898564975363};
constexpr std::array<double, 8> kGlWeights = {0.1012285362903763,
                                              0.2223810344533745,
                                              0.3137066458778873,
                                              0.3626837833783620,
                                              0.3626837833783620,
                                              0.3137066458778873,
                                              0.2223810344533745,
                                              0.1012285362903763};

// 6-point Gauss-Legendre nodes and weights on [-1, 1].
constexpr std::array<double, 6> kGl6Nodes = {-0.9324695142031521,
                                             -0.6612093864662645,
                                             -0.2386191860831969,
                                             0.2386191860831969,
                                             0.6612093864662645,
                                             0.9324695142031521};
constexpr std::array<double, 6> kGl6Weights = {0.1713244923791704,
                                               0.3607615730481386,
                                               0.4679139345726910,
                                               0.4679139345726910,
                                               0.3607615730481386,
                                               0.1713244923791704};

// 7-point Gauss-Legendre nodes and weights on [-1, 1].
constexpr std::array<double, 7> kGl7Nodes = {-0.9491079123427585,
                                             -0.7415311855993945,
                                             -0.4058451513773972,
                                             0.0,
                                             0.4058451513773972,
                                             0.7415311855993945,
                                             0.9491079123427585};
constexpr std::array<double, 7> kGl7Weights = {0.12948496616886968,
                                               0.2797053914892767,
                                               0.38183005050511903,
                                               0.4179591836734694,
                                               0.38183005050511903,
                                               0.2797053914892767,
                                               0.12948496616886968};

double NormalCdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

// The standard normal CDF from a table: at z0 = k / 64 on [-9, 9], Phi(z0)
// and the Taylor coefficients of Phi(z0 + d) = Phi(z0) + phi(z0) sum_k
// (-1)^(k-1) He_(k-1)(z0) d^k / k!, k = 1..6 (He: Hermite polynomials),
// one 64-byte entry per z0, evaluated by Estrin's scheme (a short
// dependency chain). With |d| <= 1/128 the first omitted term is below
// 1e-16 absolute (|He_6 phi| < 4 on the range); beyond +-9, Phi is 0 or 1
// to 1e-19. FastSpreadEqualsReferenceIntegration checks the cell masses.
class NormalCdfTable {
 public:
  static constexpr int kPerUnit = 64;
  static constexpr double kRange = 9.0;
  static constexpr int kSize = static_cast<int>(2 * kRange * kPerUnit) + 1;
  NormalCdfTable() : entries_(kSize) {
    for (int i = 0; i < kSize; ++i) {
      const double z0 = -kRange + static_cast<double>(i) / kPerUnit;
      const double pdf = std::exp(-0.5 * z0 * z0) / std::sqrt(2.0 * M_PI);
      std::array<double, 6> he;  // He_0 .. He_5 at z0
      he[0] = 1.0;
      he[1] = z0;
      for (int k = 2; k < 6; ++k) he[k] = z0 * he[k - 1] - (k - 1) * he[k - 2];
      Entry& e = entries_[i];
      e.c[0] = NormalCdf(z0);
      double factorial = 1.0;
      for (int k = 1; k <= 6; ++k) {
        factorial *= k;
        e.c[k] = (k % 2 == 1 ? 1.0 : -1.0) * pdf * he[k - 1] / factorial;
      }
      e.c[7] = 0.0;
    }
  }
  double operator()(double z) const {
    if (!(z > -kRange)) return 0.0;
    if (!(z < kRange)) return 1.0;
    const int i = static_cast<int>((z + kRange) * kPerUnit + 0.5);  // round, z + kRange > 0
    const double d = z - (-kRange + i * (1.0 / kPerUnit));
    const double* c = entries_[i].c;
    const double d2 = d * d;
    const double d4 = d2 * d2;
    return c[0] + d * ((c[1] + c[2] * d) + d2 * (c[3] + c[4] * d) + d4 * (c[5] + c[6] * d));
  }

 private:
  struct alignas(64) Entry {
    double c[8];
  };
  std::vector<Entry> entries_;
};

const NormalCdfTable& FastNormalCdf() {
  static const NormalCdfTable table;
  return table;
}

template <typename T>
std::string Str(const T& v) {
  return FormatNumber(v, 17);
}

// "Class::Function" or "Class::Function: interval i" for error messages.
std::string Where(std::string_view name, long index) {
  std::string out(name);
  if (index >= 0) out += ": interval " + std::to_string(index);
  return out;
}

bool SameInterval(const LmaInterval& a, const LmaInterval& b) {
  if (a.t_end_s != b.t_end_s) return false;
  for (int f = 0; f < kNumLmaFeatures; ++f) {
    if (a.values[f].has_value() != b.values[f].has_value()) return false;
    if (a.values[f] && (a.values[f]->size() != b.values[f]->size() || *a.values[f] != *b.values[f]))
      return false;
  }
  return true;
}

bool PointInPolygon(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& poly) {
  bool inside = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

}  // namespace

std::string_view ToString(Decision d) {
  switch (d) {
    case Decision::kNormal:
      return "normal";
    case Decision::kAbnormal:
      return "abnormal";
    case Decision::kUnseen:
      return "unseen";
  }
  BCM_CHECK(false, "unknown Decision " << static_cast<int>(d));
}

Decision DecisionFromString(std::string_view name) {
  for (Decision d : {Decision::kNormal, Decision::kAbnormal, Decision::kUnseen}) {
    if (ToString(d) == name) return d;
  }
  throw InputError("Decision: unknown name '" + std::string(name) +
                   "' (known: normal, abnormal, unseen)");
}

// ---------------------------------------------------------------- Options

std::array<double, kNumLmaFeatures> CognitiveMap::Options::DefaultDensities() {
  std::array<double, kNumLmaFeatures> d;
  d.fill(0.3);
  return d;
}

bool CognitiveMap::Options::IsValid(std::string* why) const {
  // Values print with 17 digits (as Str does), so a message names the exact value.
  OptionCheck check(why, {"CognitiveMap::Options::", " = ", ": ", 17});
  // Bounded so that every cell edge and axis tick is a distinct double (an
  // origin of 1e17 m hung the renderer's tick loop).
  check.InRange("origin_x_m", origin_x_m, -kMaxOriginM, kMaxOriginM, "[-1e6, 1e6]");
  check.InRange("origin_y_m", origin_y_m, -kMaxOriginM, kMaxOriginM, "[-1e6, 1e6]");
  check.Rule(std::isfinite(width_m) && width_m > 0 && width_m <= kMaxExtentM,
             "width_m",
             width_m,
             "must be in (0, 1e6]");
  check.Rule(std::isfinite(height_m) && height_m > 0 && height_m <= kMaxExtentM,
             "height_m",
             height_m,
             "must be in (0, 1e6]");
  check.InLeftOpenRange("cell_size_m", cell_size_m, 0.0, kMaxCellSizeM, "(0, 1000]");
  check.Rule(!(std::ceil(width_m / cell_size_m) > kMaxCellsPerSide),
             "width_m",
             width_m,
             "gives more than 4096 cells along x");
  check.Rule(!(std::ceil(height_m / cell_size_m) > kMaxCellsPerSide),
             "height_m",
             height_m,
             "gives more than 4096 cells along y");
  check.InRange("truncation_sigma", truncation_sigma, 1.0, 10.0, "[1, 10]");
  check.AtLeast("max_cells_per_interval", max_cells_per_interval, 1);
  check.Positive("pedestrian_speed_mps", pedestrian_speed_mps);
  check.InRange("probability_tolerance", probability_tolerance, 0.0, 0.01, "[0, 0.01]");
  check.Positive("dirichlet_prior", dirichlet_prior);
  check.Positive("occupancy_prior", occupancy_prior);
  check.InOpenRange("credible_level", credible_level, 0.0, 1.0, "(0, 1)");
  check.Rule(half_life_s > 0, "half_life_s", half_life_s, "must be > 0 (inf allowed)");
  check.Positive("recent_half_life_s", recent_half_life_s);
  check.InRange("change_radius_cells", change_radius_cells, 0, 20, "[0, 20]");
  check.Positive("change_min_recent_s", change_min_recent_s);
  check.InLeftOpenRange("change_contradiction", change_contradiction, 0.0, 1.0, "(0, 1]");
  check.InRange("change_window_s", change_window_s, 64.0, 1e6, "[64, 1e6]");
  check.InRange("change_min_visits", change_min_visits, 1, 32, "[1, 32]");
  check.InRange("change_visit_gap_s",
                change_visit_gap_s,
                0.0,
                change_window_s / 4,
                "[0, change_window_s / 4]");
  check.InRange("max_prototypes", max_prototypes, 1, 64, "[1, 64]");
  check.AtLeast("num_samples", num_samples, 2);
  check.InRange("prototype_merge_similarity", prototype_merge_similarity, 0.0, 1.0, "[0, 1]");
  check.InLeftOpenRange("prototype_min_probability", prototype_min_probability, 0.0, 1.0, "(0, 1]");
  for (int f = 0; f < kNumLmaFeatures; ++f) {
    check.InRange(
        "hand_densities[" + std::to_string(f) + "]", hand_densities[f], 0.0, 1.0, "[0, 1]");
  }
  // The measure is only solved for once every density is in [0, 1].
  if (check.ok()) {
    check.Rule(perception::HasLambdaMeasure(
                   std::vector<double>(hand_densities.begin(), hand_densities.end())),
               "hand_densities",
               hand_densities[0],
               "admit no lambda fuzzy measure");
  }
  check.Nested(similarity, "similarity: ");
  check.InOpenRange("frequency_threshold", frequency_threshold, 0.0, 1.0, "(0, 1)");
  check.InOpenRange("occupancy_threshold", occupancy_threshold, 0.0, 1.0, "(0, 1)");
  check.InRange("occupancy_smoothing_m", occupancy_smoothing_m, 0.0, 2.0, "[0, 2]");
  check.InRange("hand_search_radius_cells", hand_search_radius_cells, 0, 10, "[0, 10]");
  check.InOpenRange("normality_threshold", normality_threshold, 0.0, 1.0, "(0, 1)");
  return check.ok();
}

bool CognitiveMap::Options::operator==(const Options& o) const {
  return origin_x_m == o.origin_x_m && origin_y_m == o.origin_y_m && width_m == o.width_m &&
         height_m == o.height_m && cell_size_m == o.cell_size_m &&
         truncation_sigma == o.truncation_sigma &&
         max_cells_per_interval == o.max_cells_per_interval &&
         pedestrian_speed_mps == o.pedestrian_speed_mps &&
         probability_tolerance == o.probability_tolerance && dirichlet_prior == o.dirichlet_prior &&
         occupancy_prior == o.occupancy_prior && credible_level == o.credible_level &&
         half_life_s == o.half_life_s && recent_half_life_s == o.recent_half_life_s &&
         change_radius_cells == o.change_radius_cells &&
         change_min_recent_s == o.change_min_recent_s &&
         change_contradiction == o.change_contradiction && change_window_s == o.change_window_s &&
         change_min_visits == o.change_min_visits && change_visit_gap_s == o.change_visit_gap_s &&
         max_prototypes == o.max_prototypes && num_samples == o.num_samples &&
         prototype_merge_similarity == o.prototype_merge_similarity &&
         prototype_min_probability == o.prototype_min_probability &&
         hand_densities == o.hand_densities && similarity.slope == o.similarity.slope &&
         similarity.offset == o.similarity.offset && frequency_threshold == o.frequency_threshold &&
         occupancy_threshold == o.occupancy_threshold &&
         occupancy_smoothing_m == o.occupancy_smoothing_m &&
         hand_search_radius_cells == o.hand_search_radius_cells &&
         normality_threshold == o.normality_threshold;
}

std::string CognitiveMap::RecordSummary::BriefReport() const {
  std::ostringstream os;
  os << "intervals " << intervals << ", recorded " << recorded << " (provisional " << provisional
     << "), pedestrians " << pedestrians << ", outside grid " << outside_grid << ", too uncertain "
     << too_uncertain << "; weight " << weight << " = in grid " << mass_recorded << " + outside "
     << mass_outside_grid << "; truncated (renormalised) " << truncated_mass << "; prototypes +"
     << prototypes_created << " merged " << prototypes_merged;
  return os.str();
}

bool CognitiveMap::Cell::operator==(const Cell& o) const {
  return mass == o.mass && empty == o.empty && recent_mass == o.recent_mass &&
         recent_empty == o.recent_empty && first_observed_s == o.first_observed_s &&
         last_observed_s == o.last_observed_s && observations == o.observations &&
         visit_bins == o.visit_bins && visit_bin == o.visit_bin;
}

bool CognitiveMap::Prototype::operator==(const Prototype& o) const {
  return SameInterval(mean, o.mean) && feature_weight == o.feature_weight && weight == o.weight;
}

// ---------------------------------------------------------------- geometry

CognitiveMap::CognitiveMap() : CognitiveMap(Options()) {}

CognitiveMap::CognitiveMap(const Options& options) : options_(options) {
  ThrowIfInvalid<std::invalid_argument>(options_, "");
  cells_x_ = static_cast<int>(std::ceil(options_.width_m / options_.cell_size_m - 1e-9));
  cells_y_ = static_cast<int>(std::ceil(options_.height_m / options_.cell_size_m - 1e-9));
  cells_x_ = std::max(cells_x_, 1);
  cells_y_ = std::max(cells_y_, 1);
  cells_.assign(static_cast<std::size_t>(cells_x_) * cells_y_, Cell{});
}

bool CognitiveMap::Contains(const CellIndex& c) const {
  return c.ix >= 0 && c.iy >= 0 && c.ix < cells_x_ && c.iy < cells_y_;
}

std::optional<CellIndex> CognitiveMap::CellAt(const Eigen::Vector2d& p) const {
  if (!p.allFinite()) return std::nullopt;
  const double fx = std::floor((p.x() - options_.origin_x_m) / options_.cell_size_m);
  const double fy = std::floor((p.y() - options_.origin_y_m) / options_.cell_size_m);
  if (fx < 0 || fy < 0 || fx >= cells_x_ || fy >= cells_y_) return std::nullopt;
  return CellIndex{static_cast<int>(fx), static_cast<int>(fy)};
}

Eigen::Vector2d CognitiveMap::CellCenter(const CellIndex& c) const {
  return {options_.origin_x_m + (c.ix + 0.5) * options_.cell_size_m,
          options_.origin_y_m + (c.iy + 0.5) * options_.cell_size_m};
}

// ---------------------------------------------------------------- time units

double CognitiveMap::LongUnitsAt(double t_s) const {
  return std::exp2((t_s - t_ref_long_s_) / options_.half_life_s);
}
double CognitiveMap::RecentUnitsAt(double t_s) const {
  return std::exp2((t_s - t_ref_recent_s_) / options_.recent_half_life_s);
}
double CognitiveMap::LongScale() const {
  if (!std::isfinite(t_now_s_)) return 1.0;
  return std::exp2(-(t_now_s_ - t_ref_long_s_) / options_.half_life_s);
}
double CognitiveMap::RecentScale() const {
  if (!std::isfinite(t_now_s_)) return 1.0;
  return std::exp2(-(t_now_s_ - t_ref_recent_s_) / options_.recent_half_life_s);
}

void CognitiveMap::Rebase(double t_s) {
  if (!std::isfinite(t_now_s_)) {  // the first evidence fixes the reference times
    t_ref_long_s_ = t_s;
    t_ref_recent_s_ = t_s;
    return;
  }
  if ((t_s - t_ref_long_s_) / options_.half_life_s > kMaxExponent) {
    const double f = std::exp2(-(t_s - t_ref_long_s_) / options_.half_life_s);
    for (Cell& c : cells_) {
      for (double& m : c.mass) m *= f;
      c.empty *= f;
    }
    for (auto& [index, layers] : prototypes_) {
      for (auto& layer : layers) {
        for (Prototype& p : layer) {
          p.weight *= f;
          for (double& w : p.feature_weight) w *= f;
        }
      }
    }
    t_ref_long_s_ = t_s;
  }
  if ((t_s - t_ref_recent_s_) / options_.recent_half_life_s > kMaxExponent) {
    const double f = std::exp2(-(t_s - t_ref_recent_s_) / options_.recent_half_life_s);
    for (Cell& c : cells_) {
      for (double& m : c.recent_mass) m *= f;
      c.recent_empty *= f;
    }
    t_ref_recent_s_ = t_s;
  }
}

void CognitiveMap::CheckTime(double t_s, std::string_view where_name, long index) const {
  // The message prefix is built only on failure: no allocation per call.
  auto where = [&] { return Where(where_name, index); };
  if (!std::isfinite(t_s)) throw InputError(where() + ": t_s = " + Str(t_s) + " must be finite");
  if (t_s < t_now_s_) {
    throw InputError(where() + ": t_s = " + Str(t_s) + " is before the map's newest time " +
                     Str(t_now_s_) + " (time going backwards)");
  }
}

void CognitiveMap::AdvanceTo(double t_s) {
  CheckTime(t_s, "CognitiveMap::AdvanceTo");
  Rebase(t_s);
  t_now_s_ = t_s;
}

// ---------------------------------------------------------------- validation

void CognitiveMap::ValidateInterval(const PersonInterval& in,
                                    std::string_view where_name,
                                    long index) const {
  auto where = [&] { return Where(where_name, index); };
  if (!std::isfinite(in.t_s))
    throw InputError(where() + ": t_s = " + Str(in.t_s) + " must be finite");
  if (!in.p_map_person.allFinite()) {
    throw InputError(where() + ": p_map_person = (" + Str(in.p_map_person.x()) + ", " +
                     Str(in.p_map_person.y()) + ") must be finite");
  }
  const Eigen::Matrix2d& S = in.covariance_map;
  if (!S.allFinite()) throw InputError(where() + ": covariance_map must be finite");
  const double asym = std::fabs(S(0, 1) - S(1, 0));
  if (asym > 1e-9 * std::max({std::fabs(S(0, 0)), std::fabs(S(1, 1)), 1e-300})) {
    throw InputError(where() + ": covariance_map off-diagonals " + Str(S(0, 1)) + " and " +
                     Str(S(1, 0)) + " differ: must be symmetric");
  }
  const double det = S(0, 0) * S(1, 1) - S(0, 1) * S(0, 1);
  if (!(S(0, 0) > 0 && S(1, 1) > 0 && det > 0)) {
    throw InputError(where() + ": covariance_map [" + Str(S(0, 0)) + ", " + Str(S(0, 1)) + "; " +
                     Str(S(1, 0)) + ", " + Str(S(1, 1)) + "] must be positive definite");
  }
  double sum = 0.0;
  for (int b = 0; b < kNumBodyBehaviors; ++b) {
    const double p = in.body_probabilities[b];
    if (!(p >= 0.0 && p <= 1.0)) {
      throw InputError(where() + ": body_probabilities[" +
                       std::string(ToString(static_cast<perception::BodyBehavior>(b))) +
                       "] = " + Str(p) + " must be in [0, 1]");
    }
    sum += p;
  }
  if (!(std::fabs(sum - 1.0) <= options_.probability_tolerance)) {
    throw InputError(where() + ": body_probabilities sum to " + Str(sum) +
                     ", must be 1 within probability_tolerance " +
                     Str(options_.probability_tolerance));
  }
  if (!(std::isfinite(in.speed_mps) && in.speed_mps >= 0)) {
    throw InputError(where() + ": speed_mps = " + Str(in.speed_mps) + " must be finite and >= 0");
  }
  if (!(std::isfinite(in.weight) && in.weight > 0)) {
    throw InputError(where() + ": weight = " + Str(in.weight) + " must be finite and > 0");
  }
  if (in.hand_features) {
    int present = 0;
    for (int f = 0; f < kNumLmaFeatures; ++f) {
      const auto& v = in.hand_features->values[f];
      if (!v) continue;
      ++present;
      const std::string name(ToString(static_cast<perception::LmaFeature>(f)));
      if (v->size() != options_.num_samples) {
        throw InputError(
            where() + ": hand feature '" + name + "' has " + std::to_string(v->size()) +
            " samples, must have num_samples = " + std::to_string(options_.num_samples));
      }
      if (!v->allFinite()) {
        throw InputError(where() + ": hand feature '" + name + "' holds a non-finite value");
      }
    }
    if (present == 0) {
      throw InputError(where() + ": hand_features is set but holds no feature (leave it empty)");
    }
  }
}

// ---------------------------------------------------------------- spreading

void CognitiveMap::SpreadOf(const PersonInterval& in, Spread* spread_out) const {
  Spread& spread = *spread_out;
  spread.inside.clear();
  spread.outside = 0.0;
  spread.truncated = 0.0;
  spread.too_uncertain = false;
  const double k = options_.truncation_sigma;
  const double c = options_.cell_size_m;
  const Eigen::Matrix2d& S = in.covariance_map;
  const double mx = in.p_map_person.x(), my = in.p_map_person.y();
  const double sx = std::sqrt(S(0, 0)), sy = std::sqrt(S(1, 1));
  const double X0 = mx - k * sx, X1 = mx + k * sx, Y0 = my - k * sy, Y1 = my + k * sy;
  const double fx0 = std::floor((X0 - options_.origin_x_m) / c);
  const double fx1 = std::floor((X1 - options_.origin_x_m) / c);
  const double fy0 = std::floor((Y0 - options_.origin_y_m) / c);
  const double fy1 = std::floor((Y1 - options_.origin_y_m) / c);
  const double candidates = (fx1 - fx0 + 1) * (fy1 - fy0 + 1);
  if (!(candidates <= options_.max_cells_per_interval)) {
    spread.too_uncertain = true;
    return;
  }
  const long long ix0 = static_cast<long long>(fx0), ix1 = static_cast<long long>(fx1);
  const long long iy0 = static_cast<long long>(fy0), iy1 = static_cast<long long>(fy1);
  const int ncols = static_cast<int>(ix1 - ix0 + 1), nrows = static_cast<int>(iy1 - iy0 + 1);
  // Scratch buffers reused across calls (per thread): no allocation once
  // they have grown to the largest spread seen.
  thread_local std::vector<double> row_bounds, mass, cdf, col_mass;
  row_bounds.resize(nrows + 1);
  for (int r = 0; r <= nrows; ++r) {
    row_bounds[r] = std::clamp(options_.origin_y_m + (iy0 + r) * c, Y0, Y1);
  }
  mass.assign(static_cast<std::size_t>(ncols) * nrows, 0.0);
  cdf.resize(nrows + 1);
  double z_box = -1.0;  // the correlated path's mass over the box
  if (S(0, 1) == 0.0) {
    // Axis-aligned: the Gaussian factorises, each cell's mass is the product
    // of the exact marginal masses (differences of erf) of its column and row.
    auto interval_mass = [](double za, double zb) {  // P(za < Z < zb), Z ~ N(0, 1)
      // On the upper side by the upper tail, so neither side loses digits.
      if (za > 0) return 0.5 * (std::erfc(za / std::sqrt(2.0)) - std::erfc(zb / std::sqrt(2.0)));
      return NormalCdf(zb) - NormalCdf(za);
    };
    col_mass.resize(ncols);
    for (int col = 0; col < ncols; ++col) {
      const double xa = std::max(options_.origin_x_m + (ix0 + col) * c, X0);
      const double xb = std::min(options_.origin_x_m + (ix0 + col + 1) * c, X1);
      col_mass[col] = xb > xa ? interval_mass((xa - mx) / sx, (xb - mx) / sx) : 0.0;
    }
    for (int r = 0; r < nrows; ++r) {
      cdf[r] = row_bounds[r + 1] > row_bounds[r]
                   ? interval_mass((row_bounds[r] - my) / sy, (row_bounds[r + 1] - my) / sy)
                   : 0.0;
    }
    for (int col = 0; col < ncols; ++col) {
      for (int r = 0; r < nrows; ++r) {
        mass[static_cast<std::size_t>(col) * nrows + r] = col_mass[col] * cdf[r];
      }
    }
  } else {
    // Correlated: x by Gauss-Legendre, y | x ~ N(my + beta (x - mx), s^2)
    // by erf.
    const double beta = S(0, 1) / S(0, 0);
    const double s = std::sqrt(std::max(S(1, 1) - S(0, 1) * beta, 1e-300));
    // Sub-interval width: twice the scale of the marginal (sx) or of the
    // conditional mean sweeping across a row boundary (s / |beta|),
    // whichever is smaller; 8 nodes per piece then agree with a fine 2D
    // reference to 1e-13 per cell (FastSpreadEqualsReferenceIntegration;
    // 4 x is off by 1e-11).
    const double scale = std::min(sx, s / std::fabs(beta));
    double piece = 2.0 * scale;
    piece = std::max(piece, (X1 - X0) / 512.0);
    const double norm_x = 1.0 / (std::sqrt(2.0 * M_PI) * sx);
    const NormalCdfTable& cdf_of = FastNormalCdf();
    const double inv_s = 1.0 / s;
    z_box = 0.0;
    for (int col = 0; col < ncols; ++col) {
      const double xa = std::max(options_.origin_x_m + (ix0 + col) * c, X0);
      const double xb = std::min(options_.origin_x_m + (ix0 + col + 1) * c, X1);
      if (!(xb > xa)) continue;
      const int pieces = std::max(1, static_cast<int>(std::ceil((xb - xa) / piece)));
      const double h = (xb - xa) / pieces;
      // The fewest nodes for the piece's width against the scale: 6 up to
      // 0.8 x, 7 up to 1.15 x (each off by < 5e-14 for a Gaussian factor of
      // that scale), else 8 (the bound above).
      const double* nodes = kGlNodes.data();
      const double* weights = kGlWeights.data();
      int num_nodes = 8;
      if (h <= 0.8 * scale) {
        nodes = kGl6Nodes.data(), weights = kGl6Weights.data(), num_nodes = 6;
      } else if (h <= 1.15 * scale) {
        nodes = kGl7Nodes.data(), weights = kGl7Weights.data(), num_nodes = 7;
      }
      double* column = mass.data() + static_cast<std::size_t>(col) * nrows;
      // Cells outside the grid need only their column's total (for Z): the
      // in-grid rows [r_lo, r_hi) of an in-grid column get their masses.
      const long long ix = ix0 + col;
      const int r_lo = static_cast<int>(std::clamp<long long>(-iy0, 0, nrows));
      const int r_hi = static_cast<int>(std::clamp<long long>(cells_y_ - iy0, 0, nrows));
      const bool rows = ix >= 0 && ix < cells_x_ && r_lo < r_hi;
      for (int q = 0; q < pieces; ++q) {
        const double mid = xa + (q + 0.5) * h;
        for (int j = 0; j < num_nodes; ++j) {
          const double x = mid + 0.5 * h * nodes[j];
          const double dx = (x - mx) / sx;
          const double wx = 0.5 * h * weights[j] * norm_x * std::exp(-0.5 * dx * dx);
          const double m = my + beta * (x - mx);
          double bottom, top;
          if (rows) {
            double below = cdf_of((row_bounds[r_lo] - m) * inv_s);
            bottom = r_lo == 0 ? below : cdf_of((row_bounds[0] - m) * inv_s);
            for (int r = r_lo; r < r_hi; ++r) {
              const double up_to = cdf_of((row_bounds[r + 1] - m) * inv_s);
              column[r] += wx * (up_to - below);
              below = up_to;
            }
            top = r_hi == nrows ? below : cdf_of((row_bounds[nrows] - m) * inv_s);
          } else {
            bottom = cdf_of((row_bounds[0] - m) * inv_s);
            top = cdf_of((row_bounds[nrows] - m) * inv_s);
          }
          z_box += wx * (top - bottom);
        }
      }
    }
  }
  double z = z_box;
  if (z_box < 0) {  // the separable path: the sum of all candidate cells
    z = 0.0;
    for (double m : mass) z += m;
  }
  BCM_CHECK(z > 0.0 && std::isfinite(z), "Gaussian mass over the truncation box is " << z);
  spread.truncated = std::max(0.0, 1.0 - z);
  double inside = 0.0;
  for (int col = 0; col < ncols; ++col) {
    const long long ix = ix0 + col;
    if (ix < 0 || ix >= cells_x_) continue;
    for (int r = 0; r < nrows; ++r) {
      const long long iy = iy0 + r;
      if (iy < 0 || iy >= cells_y_) continue;
      const double share = mass[static_cast<std::size_t>(col) * nrows + r] / z;
      if (share > 0) {
        spread.inside.emplace_back(static_cast<int>(iy * cells_x_ + ix), share);
        inside += share;
      }
    }
  }
  spread.outside = std::max(0.0, 1.0 - inside);
}

void CognitiveMap::Observe(Cell& cell, double t_s) {
  if (cell.observations == 0) {
    cell.first_observed_s = t_s;
    cell.last_observed_s = t_s;
  } else {
    cell.first_observed_s = std::min(cell.first_observed_s, t_s);
    cell.last_observed_s = std::max(cell.last_observed_s, t_s);
  }
  ++cell.observations;
}

double CognitiveMap::PlaceCells(const Eigen::Matrix2d& covariance_map) const {
  const double det =
      covariance_map(0, 0) * covariance_map(1, 1) - covariance_map(0, 1) * covariance_map(1, 0);
  return std::max(1.0, 2.0 * M_PI * std::sqrt(det) / (options_.cell_size_m * options_.cell_size_m));
}

std::int64_t CognitiveMap::VisitBin(double t_s) const {
  return static_cast<std::int64_t>(std::floor(t_s * 64.0 / options_.change_window_s));
}

void CognitiveMap::MarkVisit(Cell& cell, std::int64_t bin) {
  if (cell.visit_bins == 0 || bin >= cell.visit_bin) {
    cell.visit_bins = VisitBinsAt(cell, bin) | 1u;
    cell.visit_bin = bin;
  } else if (cell.visit_bin - bin < 64) {
    cell.visit_bins |= std::uint64_t{1} << (cell.visit_bin - bin);
  }
}

std::uint64_t CognitiveMap::VisitBinsAt(const Cell& cell, std::int64_t bin) {
  if (bin <= cell.visit_bin) return cell.visit_bins;
  const std::int64_t shift = bin - cell.visit_bin;
  return shift >= 64 ? 0 : cell.visit_bins << shift;
}

// ---------------------------------------------------------------- prototypes

double CognitiveMap::PrototypeSimilarity(const Prototype& p, const LmaInterval& x) const {
  const perception::HandSimilarity similarity(options_.similarity);
  const perception::FeatureSimilarities h = similarity.Compare(p.mean, x);
  const std::vector<std::optional<double>> hv(h.begin(), h.end());
  const std::vector<double> g(options_.hand_densities.begin(), options_.hand_densities.end());
  const std::optional<double> fused = perception::FuseWithMissing(hv, g);
  return fused.value_or(0.0);
}

bool CognitiveMap::AddToPrototypes(std::vector<Prototype>& layer,
                                   const LmaInterval& x,
                                   const std::array<double, kNumLmaFeatures>& feature_weight,
                                   double weight) {
  int best = -1;
  double best_similarity = -1.0;
  for (std::size_t i = 0; i < layer.size(); ++i) {
    const double sim = PrototypeSimilarity(layer[i], x);
    if (sim > best_similarity) {
      best_similarity = sim;
      best = static_cast<int>(i);
    }
  }
  const bool merge = best >= 0 && (best_similarity >= options_.prototype_merge_similarity ||
                                   static_cast<int>(layer.size()) >= options_.max_prototypes);
  if (!merge) {
    Prototype p;
    p.mean = x;
    p.feature_weight = feature_weight;
    p.weight = weight;
    layer.push_back(std::move(p));
    return false;
  }
  Prototype& p = layer[best];
  for (int f = 0; f < kNumLmaFeatures; ++f) {
    if (!x.values[f] || feature_weight[f] <= 0) continue;
    if (!p.mean.values[f] || p.feature_weight[f] <= 0) {
      p.mean.values[f] = x.values[f];
      p.feature_weight[f] = feature_weight[f];
    } else {
      const double w0 = p.feature_weight[f], w1 = feature_weight[f];
      *p.mean.values[f] = (w0 * *p.mean.values[f] + w1 * *x.values[f]) / (w0 + w1);
      p.feature_weight[f] = w0 + w1;
    }
  }
  p.mean.t_end_s = std::max(p.mean.t_end_s, x.t_end_s);
  p.weight += weight;
  return true;
}

// ---------------------------------------------------------------- recording

CognitiveMap::RecordSummary CognitiveMap::Record(const std::vector<PersonInterval>& batch) {
  RecordSummary summary;
  summary.intervals = batch.size();
  if (batch.empty()) return summary;
  double t_max = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < batch.size(); ++i) {
    ValidateInterval(batch[i], "CognitiveMap::Record", static_cast<long>(i));
    CheckTime(batch[i].t_s, "CognitiveMap::Record", static_cast<long>(i));
    t_max = std::max(t_max, batch[i].t_s);
  }
  // Canonical order: sorted by content, so the order within a batch cannot
  // change any floating-point sum or the prototype clustering.
  // The key: the fixed fields below, then (only on a tie, which needs equal
  // fields and hand features on both) the hand series, lexicographically.
  auto fixed_key = [](const PersonInterval& in) {
    return std::array<double, 14>{in.t_s,
                                  in.p_map_person.x(),
                                  in.p_map_person.y(),
                                  in.covariance_map(0, 0),
                                  in.covariance_map(0, 1),
                                  in.covariance_map(1, 0),
                                  in.covariance_map(1, 1),
                                  in.body_probabilities[0],
                                  in.body_probabilities[1],
                                  in.body_probabilities[2],
                                  in.speed_mps,
                                  in.weight,
                                  in.hand_features ? 1.0 : 0.0,
                                  in.provisional ? 1.0 : 0.0};
  };
  auto hand_key = [](const PersonInterval& in, std::vector<double>* key) {
    key->clear();
    if (!in.hand_features) return;
    key->push_back(in.hand_features->t_end_s);
    for (const auto& v : in.hand_features->values) {
      key->push_back(v ? 1.0 : 0.0);
      if (v) key->insert(key->end(), v->data(), v->data() + v->size());
    }
  };
  thread_local std::vector<std::array<double, 14>> keys;
  keys.resize(batch.size());
  for (std::size_t i = 0; i < batch.size(); ++i) keys[i] = fixed_key(batch[i]);
  thread_local std::vector<std::size_t> order;
  order.resize(batch.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (keys[a] != keys[b]) return keys[a] < keys[b];
    thread_local std::vector<double> ka, kb;
    hand_key(batch[a], &ka);
    hand_key(batch[b], &kb);
    return ka < kb;
  });
  // Reused across calls (per thread), so the share lists keep their capacity.
  thread_local std::vector<Spread> spreads;
  if (spreads.size() < batch.size()) spreads.resize(batch.size());
  for (std::size_t i : order) {
    if (batch[i].speed_mps > options_.pedestrian_speed_mps) continue;
    SpreadOf(batch[i], &spreads[i]);
  }
  Rebase(t_max);
  t_now_s_ = std::max(t_now_s_, t_max);
  for (std::size_t i : order) {
    const PersonInterval& in = batch[i];
    if (in.speed_mps > options_.pedestrian_speed_mps) {
      ++summary.pedestrians;
      continue;
    }
    const Spread& spread = spreads[i];
    if (spread.too_uncertain) {
      ++summary.too_uncertain;
      continue;
    }
    summary.weight += in.weight;
    summary.truncated_mass += in.weight * spread.truncated;
    if (spread.inside.empty()) {
      ++summary.outside_grid;
      summary.mass_outside_grid += in.weight;
      continue;
    }
    ++summary.recorded;
    if (in.provisional) ++summary.provisional;
    const double psum =
        in.body_probabilities[0] + in.body_probabilities[1] + in.body_probabilities[2];
    // Provisional evidence: recent copy only (long-term units 0).
    const double long_units = in.provisional ? 0.0 : LongUnitsAt(in.t_s);
    const double recent_units = RecentUnitsAt(in.t_s);
    const std::int64_t bin = VisitBin(in.t_s);
    double inside = 0.0;
    for (const auto& [index, share] : spread.inside) {
      Cell& cell = cells_[index];
      for (int b = 0; b < kNumBodyBehaviors; ++b) {
        const double m = in.weight * share * in.body_probabilities[b] / psum;
        cell.mass[b] += m * long_units;
        cell.recent_mass[b] += m * recent_units;
      }
      if (share >= kVisitMinShare) MarkVisit(cell, bin);
      Observe(cell, in.t_s);
      inside += in.weight * share;
    }
    summary.mass_recorded += inside;
    summary.mass_outside_grid += in.weight - inside;
    if (in.hand_features && !in.provisional) {
      const std::optional<CellIndex> at = CellAt(in.p_map_person);
      if (at) {
        Layers& layers = prototypes_[Index(*at)];
        for (int b = 0; b < kNumBodyBehaviors; ++b) {
          const double p = in.body_probabilities[b] / psum;
          if (p < options_.prototype_min_probability) continue;
          const double w = in.weight * p * long_units;
          std::array<double, kNumLmaFeatures> fw{};
          for (int f = 0; f < kNumLmaFeatures; ++f) fw[f] = in.hand_features->values[f] ? w : 0.0;
          if (AddToPrototypes(layers[b], *in.hand_features, fw, w)) {
            ++summary.prototypes_merged;
          } else {
            ++summary.prototypes_created;
          }
        }
      }
    }
  }
  return summary;
}

CognitiveMap::EmptySummary CognitiveMap::RecordEmpty(const std::vector<CellIndex>& cells,
                                                     double t_s,
                                                     double duration_s) {
  CheckTime(t_s, "CognitiveMap::RecordEmpty");
  if (!(std::isfinite(duration_s) && duration_s > 0)) {
    throw InputError("CognitiveMap::RecordEmpty: duration_s = " + Str(duration_s) +
                     " must be finite and > 0");
  }
  EmptySummary summary;
  std::vector<int> indices;
  indices.reserve(cells.size());
  for (const CellIndex& c : cells) {
    if (!Contains(c)) {
      ++summary.outside_grid;
      continue;
    }
    indices.push_back(Index(c));
  }
  std::sort(indices.begin(), indices.end());
  const std::size_t before = indices.size();
  indices.erase(std::unique(indices.begin(), indices.end()), indices.end());
  summary.duplicates = before - indices.size();
  Rebase(t_s);
  t_now_s_ = t_s;
  const double long_units = LongUnitsAt(t_s), recent_units = RecentUnitsAt(t_s);
  for (int index : indices) {
    Cell& cell = cells_[index];
    cell.empty += duration_s * long_units;
    cell.recent_empty += duration_s * recent_units;
    Observe(cell, t_s);
  }
  summary.cells = indices.size();
  return summary;
}

CognitiveMap::EmptySummary CognitiveMap::RecordEmptyPolygon(
    const std::vector<Eigen::Vector2d>& polygon, double t_s, double duration_s) {
  if (polygon.size() < 3) {
    throw InputError("CognitiveMap::RecordEmptyPolygon: polygon has " +
                     std::to_string(polygon.size()) + " vertices, needs at least 3");
  }
  Eigen::Vector2d lo = polygon[0], hi = polygon[0];
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    if (!polygon[i].allFinite()) {
      throw InputError("CognitiveMap::RecordEmptyPolygon: vertex " + std::to_string(i) +
                       " is not finite");
    }
    lo = lo.cwiseMin(polygon[i]);
    hi = hi.cwiseMax(polygon[i]);
  }
  std::vector<CellIndex> inside;
  const double c = options_.cell_size_m;
  const int x0 = std::max(0.0, std::floor((lo.x() - options_.origin_x_m) / c));
  const int y0 = std::max(0.0, std::floor((lo.y() - options_.origin_y_m) / c));
  const int x1 = std::min<double>(cells_x_ - 1, std::floor((hi.x() - options_.origin_x_m) / c));
  const int y1 = std::min<double>(cells_y_ - 1, std::floor((hi.y() - options_.origin_y_m) / c));
  for (int iy = y0; iy <= y1; ++iy) {
    for (int ix = x0; ix <= x1; ++ix) {
      if (PointInPolygon(CellCenter({ix, iy}), polygon)) inside.push_back({ix, iy});
    }
  }
  return RecordEmpty(inside, t_s, duration_s);
}

// ---------------------------------------------------------------- queries

double CognitiveMap::BodyScore(const Cell& cell, const perception::BodyProbabilities& q) const {
  const double ls = LongScale();
  std::array<double, kNumBodyBehaviors> alpha;
  double a0 = 0.0;
  for (int b = 0; b < kNumBodyBehaviors; ++b) {
    alpha[b] = options_.dirichlet_prior + cell.mass[b] * ls;
    a0 += alpha[b];
  }
  double score = 0.0;
  for (int b = 0; b < kNumBodyBehaviors; ++b) {
    if (q[b] <= 0) continue;
    score += q[b] * (1.0 - RegularizedIncompleteBeta(
                               alpha[b], a0 - alpha[b], options_.frequency_threshold));
  }
  return std::clamp(score, 0.0, 1.0);
}

double CognitiveMap::OccupancyScore(const Cell& cell) const {
  const double ls = LongScale();
  const double person = cell.mass[0] + cell.mass[1] + cell.mass[2];
  const double a = options_.occupancy_prior + person * ls;
  const double b = options_.occupancy_prior + cell.empty * ls;
  return 1.0 - RegularizedIncompleteBeta(a, b, options_.occupancy_threshold);
}

double CognitiveMap::PooledOccupancyScore(const Spread& spread, double place_cells) const {
  // The place is the Gaussian's effective area (place_cells cells): its
  // person evidence is the share-weighted mean of the cells' times that
  // area, its seen-empty evidence the share-weighted mean of the cells'.
  double person = 0.0, empty = 0.0, inside = 0.0;
  for (const auto& [index, share] : spread.inside) {
    const Cell& cell = cells_[index];
    person += share * (cell.mass[0] + cell.mass[1] + cell.mass[2]);
    empty += share * cell.empty;
    inside += share;
  }
  if (!(inside > 0)) return 1.0;
  const double ls = LongScale() / inside;
  const double a = options_.occupancy_prior + person * ls * place_cells;
  const double b = options_.occupancy_prior + empty * ls;
  return std::clamp(1.0 - RegularizedIncompleteBeta(a, b, options_.occupancy_threshold), 0.0, 1.0);
}

CognitiveMap::CellQuery CognitiveMap::Query(const CellIndex& c) const {
  if (!Contains(c)) {
    throw InputError("CognitiveMap::Query: cell (" + std::to_string(c.ix) + ", " +
                     std::to_string(c.iy) + ") is outside the " + std::to_string(cells_x_) + " x " +
                     std::to_string(cells_y_) + " grid");
  }
  const Cell& cell = cells_[Index(c)];
  CellQuery q;
  q.cell = c;
  q.center_m = CellCenter(c);
  q.seen = cell.observations > 0;
  q.observations = cell.observations;
  q.first_observed_s = cell.first_observed_s;
  q.last_observed_s = cell.last_observed_s;
  const double ls = LongScale();
  double a0 = 0.0, person = 0.0;
  for (int b = 0; b < kNumBodyBehaviors; ++b) {
    q.mass[b] = cell.mass[b] * ls;
    person += q.mass[b];
    a0 += options_.dirichlet_prior + q.mass[b];
  }
  int best = 0;
  for (int b = 0; b < kNumBodyBehaviors; ++b) {
    const double a = options_.dirichlet_prior + q.mass[b];
    const BetaInterval ci = BetaCentralInterval(a, a0 - a, options_.credible_level);
    q.behavior[b] = {a / a0, ci.lower, ci.upper};
    if (q.behavior[b].mean > q.behavior[best].mean) best = b;
  }
  q.most_likely = static_cast<perception::BodyBehavior>(best);
  if (person > 0) {
    perception::BodyProbabilities ratio;
    for (int b = 0; b < kNumBodyBehaviors; ++b) ratio[b] = q.mass[b] / person;
    q.frequency_ratio = ratio;
  }
  q.empty_evidence = cell.empty * ls;
  const double oa = options_.occupancy_prior + person;
  const double ob = options_.occupancy_prior + q.empty_evidence;
  const BetaInterval oci = BetaCentralInterval(oa, ob, options_.credible_level);
  q.occupancy = {oa / (oa + ob), oci.lower, oci.upper};
  auto it = prototypes_.find(Index(c));
  if (it != prototypes_.end()) {
    for (int b = 0; b < kNumBodyBehaviors; ++b) {
      q.prototypes[b] = static_cast<int>(it->second[b].size());
    }
  }
  return q;
}

double CognitiveMap::Probability(const CellIndex& c, perception::BodyBehavior behavior) const {
  if (!Contains(c)) {
    throw InputError("CognitiveMap::Probability: cell (" + std::to_string(c.ix) + ", " +
                     std::to_string(c.iy) + ") is outside the " + std::to_string(cells_x_) + " x " +
                     std::to_string(cells_y_) + " grid");
  }
  const Cell& cell = cells_[Index(c)];
  const double ls = LongScale();
  const double person = (cell.mass[0] + cell.mass[1] + cell.mass[2]) * ls;
  return (options_.dirichlet_prior + cell.mass[static_cast<int>(behavior)] * ls) /
         (kNumBodyBehaviors * options_.dirichlet_prior + person);
}

CognitiveMap::Normality CognitiveMap::Judge(const PersonInterval& observed) const {
  ValidateInterval(observed, "CognitiveMap::Judge");
  Normality n;
  thread_local Spread spread;
  SpreadOf(observed, &spread);
  if (spread.too_uncertain || spread.inside.empty()) {
    n.decision = Decision::kUnseen;
    return n;
  }
  const double psum = observed.body_probabilities[0] + observed.body_probabilities[1] +
                      observed.body_probabilities[2];
  perception::BodyProbabilities q;
  for (int b = 0; b < kNumBodyBehaviors; ++b) q[b] = observed.body_probabilities[b] / psum;
  double inside = 0.0, seen = 0.0, body = 0.0;
  for (const auto& [index, share] : spread.inside) {
    const Cell& cell = cells_[index];
    inside += share;
    if (cell.observations > 0) seen += share;
    body += share * BodyScore(cell, q);
  }
  n.inside_fraction = inside;
  n.seen_fraction = seen / inside;
  n.body = std::clamp(body / inside, 0.0, 1.0);
  if (options_.occupancy_smoothing_m > 0) {
    thread_local Spread wide;
    PersonInterval widened = observed;
    const double s2 = options_.occupancy_smoothing_m * options_.occupancy_smoothing_m;
    widened.covariance_map(0, 0) += s2;
    widened.covariance_map(1, 1) += s2;
    SpreadOf(widened, &wide);
    n.occupancy = wide.too_uncertain || wide.inside.empty()
                      ? PooledOccupancyScore(spread, 1.0)
                      : PooledOccupancyScore(wide, PlaceCells(widened.covariance_map));
  } else {
    n.occupancy = PooledOccupancyScore(spread, 1.0);
  }
  n.score = std::min(n.body, n.occupancy);
  if (observed.hand_features) {
    const std::optional<CellIndex> at = CellAt(observed.p_map_person);
    if (at) {
      const int b_star = static_cast<int>(std::max_element(q.begin(), q.end()) - q.begin());
      const int r = options_.hand_search_radius_cells;
      std::optional<double> best;
      for (int iy = at->iy - r; iy <= at->iy + r; ++iy) {
        for (int ix = at->ix - r; ix <= at->ix + r; ++ix) {
          if (!Contains({ix, iy})) continue;
          auto it = prototypes_.find(Index({ix, iy}));
          if (it == prototypes_.end()) continue;
          for (const Prototype& p : it->second[b_star]) {
            const double sim = PrototypeSimilarity(p, *observed.hand_features);
            if (!best || sim > *best) best = sim;
          }
        }
      }
      n.hand = best;
      if (best) n.score = std::min(n.score, *best);
    }
  }
  if (n.seen_fraction < 0.5) {
    n.decision = Decision::kUnseen;
  } else {
    n.decision = n.score >= options_.normality_threshold ? Decision::kNormal : Decision::kAbnormal;
  }
  return n;
}

std::vector<CognitiveMap::Nearby> CognitiveMap::MostLikelyNear(const Eigen::Vector2d& p,
                                                               double radius_m,
                                                               std::size_t max_results) const {
  if (!p.allFinite()) throw InputError("CognitiveMap::MostLikelyNear: point is not finite");
  if (!(std::isfinite(radius_m) && radius_m >= 0)) {
    throw InputError("CognitiveMap::MostLikelyNear: radius_m = " + Str(radius_m) +
                     " must be finite and >= 0");
  }
  const double c = options_.cell_size_m;
  const double ls = LongScale();
  const int x0 = std::max(0.0, std::floor((p.x() - radius_m - options_.origin_x_m) / c));
  const int y0 = std::max(0.0, std::floor((p.y() - radius_m - options_.origin_y_m) / c));
  const int x1 =
      std::min<double>(cells_x_ - 1, std::floor((p.x() + radius_m - options_.origin_x_m) / c));
  const int y1 =
      std::min<double>(cells_y_ - 1, std::floor((p.y() + radius_m - options_.origin_y_m) / c));
  std::vector<Nearby> out;
  for (int iy = y0; iy <= y1; ++iy) {
    for (int ix = x0; ix <= x1; ++ix) {
      const Eigen::Vector2d center = CellCenter({ix, iy});
      if ((center - p).norm() > radius_m) continue;
      const Cell& cell = cells_[Index({ix, iy})];
      const double person = (cell.mass[0] + cell.mass[1] + cell.mass[2]) * ls;
      if (!(person > 0)) continue;
      const double a0 = 3 * options_.dirichlet_prior + person;
      int best = 0;
      for (int b = 1; b < kNumBodyBehaviors; ++b) {
        if (cell.mass[b] > cell.mass[best]) best = b;
      }
      out.push_back({CellIndex{ix, iy},
                     center,
                     static_cast<perception::BodyBehavior>(best),
                     (options_.dirichlet_prior + cell.mass[best] * ls) / a0,
                     person});
    }
  }
  std::sort(out.begin(), out.end(), [](const Nearby& a, const Nearby& b) {
    const double ka = a.mass * a.probability, kb = b.mass * b.probability;
    if (ka != kb) return ka > kb;
    return a.cell < b.cell;
  });
  if (out.size() > max_results) out.resize(max_results);
  return out;
}

// ---------------------------------------------------------------- adaptation

CognitiveMap::ChangeSummary CognitiveMap::DetectChanges(double t_s) {
  CheckTime(t_s, "CognitiveMap::DetectChanges");
  Rebase(t_s);
  t_now_s_ = t_s;
  ChangeSummary summary;
  const double rs = RecentScale(), ls = LongScale();
  // Per cell: recent person evidence per behavior and the long-term map's
  // abnormality of each behavior there.
  const std::size_t n = cells_.size();
  const std::int64_t bin = VisitBin(t_s);
  const int gap_bins = std::min(
      63,
      static_cast<int>(std::ceil(options_.change_visit_gap_s * 64.0 / options_.change_window_s)));
  std::vector<double> recent(n, 0.0), contradiction(n, 0.0);
  std::vector<std::uint64_t> visits(n, 0);
  Spread around;
  PersonInterval place;
  const double s2 = options_.occupancy_smoothing_m * options_.occupancy_smoothing_m;
  place.covariance_map = s2 * Eigen::Matrix2d::Identity();
  for (std::size_t i = 0; i < n; ++i) {
    const Cell& cell = cells_[i];
    visits[i] = VisitBinsAt(cell, bin);
    double r = 0.0;
    for (double m : cell.recent_mass) r += m * rs;
    if (!(r > 0)) continue;
    recent[i] = r;
    // The occupancy as Judge sees it at the cell's centre.
    double occ = OccupancyScore(cell);
    if (s2 > 0) {
      place.p_map_person =
          CellCenter({static_cast<int>(i % cells_x_), static_cast<int>(i / cells_x_)});
      SpreadOf(place, &around);
      if (!around.too_uncertain && !around.inside.empty())
        occ = PooledOccupancyScore(around, PlaceCells(place.covariance_map));
    }
    for (int b = 0; b < kNumBodyBehaviors; ++b) {
      const double rb = cell.recent_mass[b] * rs;
      if (!(rb > 0)) continue;
      perception::BodyProbabilities q{};
      q[b] = 1.0;
      contradiction[i] += rb * (1.0 - std::min(BodyScore(cell, q), occ));
    }
  }
  const int rad = options_.change_radius_cells;
  std::vector<bool> relearn(n, false);
  for (int cy = 0; cy < cells_y_; ++cy) {
    for (int cx = 0; cx < cells_x_; ++cx) {
      double total = 0.0, against = 0.0;
      std::uint64_t bins = 0;
      for (int iy = std::max(0, cy - rad); iy <= std::min(cells_y_ - 1, cy + rad); ++iy) {
        for (int ix = std::max(0, cx - rad); ix <= std::min(cells_x_ - 1, cx + rad); ++ix) {
          total += recent[Index({ix, iy})];
          against += contradiction[Index({ix, iy})];
          bins |= visits[Index({ix, iy})];
        }
      }
      if (total < options_.change_min_recent_s) continue;
      // Separate visits: runs of bins with evidence, gaps of up to
      // gap_bins bins closed (a person at the edge of the block comes and
      // goes); a bin whose older neighbour is empty starts one.
      std::uint64_t closed = bins;
      for (int k = 1; k <= gap_bins; ++k) closed |= bins >> k;
      const int num_visits = __builtin_popcountll(closed & ~(closed >> 1));
      if (num_visits < options_.change_min_visits) continue;
      ++summary.blocks_tested;
      if (against / total <= options_.change_contradiction) continue;
      ++summary.blocks_changed;
      for (int iy = std::max(0, cy - rad); iy <= std::min(cells_y_ - 1, cy + rad); ++iy) {
        for (int ix = std::max(0, cx - rad); ix <= std::min(cells_x_ - 1, cx + rad); ++ix) {
          relearn[Index({ix, iy})] = true;
        }
      }
    }
  }
  const double to_long = rs / ls;
  for (std::size_t i = 0; i < n; ++i) {
    if (!relearn[i]) continue;
    Cell& cell = cells_[i];
    for (int b = 0; b < kNumBodyBehaviors; ++b) cell.mass[b] = cell.recent_mass[b] * to_long;
    cell.empty = cell.recent_empty * to_long;
    ++summary.cells_relearnt;
    auto it = prototypes_.find(static_cast<int>(i));
    if (it != prototypes_.end()) {
      for (const auto& layer : it->second) summary.prototypes_dropped += layer.size();
      prototypes_.erase(it);
    }
  }
  return summary;
}

void CognitiveMap::Merge(const CognitiveMap& other) {
  if (options_ != other.options_) {
    throw InputError(
        "CognitiveMap::Merge: the maps' options differ (grid, priors or half-lives): only maps "
        "of the same area built with the same options can be merged");
  }
  if (!std::isfinite(other.t_now_s_)) return;  // nothing recorded there
  CognitiveMap merged = *this;
  const double t = std::max(t_now_s_, other.t_now_s_);
  merged.AdvanceTo(t);
  const double my_ls = merged.LongScale(), my_rs = merged.RecentScale();
  // Other's stored value * factor = its evidence at t in merged's units.
  const double other_long = std::exp2(-(t - other.t_ref_long_s_) / options_.half_life_s) / my_ls;
  const double other_recent =
      std::exp2(-(t - other.t_ref_recent_s_) / options_.recent_half_life_s) / my_rs;
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    Cell& a = merged.cells_[i];
    const Cell& b = other.cells_[i];
    if (b.observations == 0) continue;
    for (int k = 0; k < kNumBodyBehaviors; ++k) {
      a.mass[k] += b.mass[k] * other_long;
      a.recent_mass[k] += b.recent_mass[k] * other_recent;
    }
    a.empty += b.empty * other_long;
    a.recent_empty += b.recent_empty * other_recent;
    if (a.observations == 0) {
      a.first_observed_s = b.first_observed_s;
      a.last_observed_s = b.last_observed_s;
    } else {
      a.first_observed_s = std::min(a.first_observed_s, b.first_observed_s);
      a.last_observed_s = std::max(a.last_observed_s, b.last_observed_s);
    }
    a.observations += b.observations;
    if (b.visit_bins != 0) {
      const std::int64_t bin = std::max(a.visit_bin, b.visit_bin);
      const std::uint64_t bits = VisitBinsAt(a, bin) | VisitBinsAt(b, bin);
      a.visit_bins = bits;
      a.visit_bin = bin;
    }
  }
  for (const auto& [index, layers] : other.prototypes_) {
    Layers& mine = merged.prototypes_[index];
    for (int k = 0; k < kNumBodyBehaviors; ++k) {
      for (const Prototype& p : layers[k]) {
        std::array<double, kNumLmaFeatures> fw = p.feature_weight;
        for (double& w : fw) w *= other_long;
        merged.AddToPrototypes(mine[k], p.mean, fw, p.weight * other_long);
      }
    }
  }
  *this = std::move(merged);
}

bool CognitiveMap::operator==(const CognitiveMap& o) const {
  return options_ == o.options_ && cells_x_ == o.cells_x_ && cells_y_ == o.cells_y_ &&
         t_now_s_ == o.t_now_s_ && t_ref_long_s_ == o.t_ref_long_s_ &&
         t_ref_recent_s_ == o.t_ref_recent_s_ && cells_ == o.cells_ && prototypes_ == o.prototypes_;
}

}  // namespace bcm::cognition
