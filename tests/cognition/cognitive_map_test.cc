#include "bcm/cognition/cognitive_map.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <random>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "bcm/core/error.h"

namespace bcm::cognition {
namespace {

using perception::BodyBehavior;

PersonInterval At(double t, double x, double y, double sigma, perception::BodyProbabilities p) {
  PersonInterval in;
  in.t_s = t;
  in.p_map_person = {x, y};
  in.covariance_map = sigma * sigma * Eigen::Matrix2d::Identity();
  in.body_probabilities = p;
  return in;
}

constexpr perception::BodyProbabilities kStand{1.0, 0.0, 0.0};
constexpr perception::BodyProbabilities kSit{0.0, 1.0, 0.0};
constexpr perception::BodyProbabilities kPickUp{0.0, 0.0, 1.0};

double TotalMass(const CognitiveMap& map) {
  double total = 0.0;
  for (int iy = 0; iy < map.cells_y(); ++iy) {
    for (int ix = 0; ix < map.cells_x(); ++ix) {
      const auto q = map.Query({ix, iy});
      total += q.mass[0] + q.mass[1] + q.mass[2];
    }
  }
  return total;
}

// Hand features: every feature a constant series of `level`.
perception::LmaInterval Hands(double level) {
  perception::LmaInterval x;
  for (auto& v : x.values) v = Eigen::VectorXd::Constant(5, level);
  return x;
}

std::vector<PersonInterval> RandomBatch(std::mt19937& rng, int n, double t) {
  std::uniform_real_distribution<double> pos(-0.5, 7.5), sig(0.02, 0.4), u(0.0, 1.0);
  std::vector<PersonInterval> batch;
  for (int i = 0; i < n; ++i) {
    const double a = u(rng), b = u(rng) * (1 - a);
    PersonInterval in = At(t, pos(rng), pos(rng), sig(rng), {a, b, 1.0 - a - b});
    in.covariance_map(0, 1) = in.covariance_map(1, 0) =
        0.3 * in.covariance_map(0, 0) * (u(rng) - 0.5);
    in.weight = 0.5 + u(rng);
    if (i % 3 == 0) in.hand_features = Hands(u(rng));
    batch.push_back(in);
  }
  return batch;
}

TEST(CognitiveMap, OptionsDefaultsValidAndBadFieldsRejected) {
  CognitiveMap::Options o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  auto rejects = [](CognitiveMap::Options bad, const std::string& field) {
    std::string why;
    EXPECT_FALSE(bad.IsValid(&why)) << field;
    EXPECT_NE(why.find(field), std::string::npos) << why;
    EXPECT_THROW(CognitiveMap{bad}, std::invalid_argument);
  };
  o.cell_size_m = 0;
  rejects(o, "cell_size_m");
  o = {};
  o.width_m = -1;
  rejects(o, "width_m");
  o = {};
  o.truncation_sigma = 0.5;
  rejects(o, "truncation_sigma");
  o = {};
  o.half_life_s = 0;
  rejects(o, "half_life_s");
  o = {};
  o.dirichlet_prior = 0;
  rejects(o, "dirichlet_prior");
  o = {};
  o.hand_densities[3] = 1.5;
  rejects(o, "hand_densities[3]");
  o = {};
  o.frequency_threshold = 1.0;
  rejects(o, "frequency_threshold");
  o = {};
  o.max_prototypes = 0;
  rejects(o, "max_prototypes");
  o = {};
  o.change_window_s = 10;
  rejects(o, "change_window_s");
  o = {};
  o.change_min_visits = 0;
  rejects(o, "change_min_visits");
  o = {};
  o.change_visit_gap_s = 200;  // > change_window_s / 4
  rejects(o, "change_visit_gap_s");
  o = {};
  o.occupancy_smoothing_m = -0.1;
  rejects(o, "occupancy_smoothing_m");
  // Finite but extreme (a map file with an origin of 1e17 m or cells of
  // 1e12 m hung bcm map render's tick loop).
  o = {};
  o.origin_x_m = 1e17;
  rejects(o, "origin_x_m");
  o = {};
  o.origin_y_m = -2e6;
  rejects(o, "origin_y_m");
  o = {};
  o.cell_size_m = 1e12;
  rejects(o, "cell_size_m");
  o = {};
  o.width_m = 2e6;
  o.cell_size_m = 1000.0;
  rejects(o, "width_m");
  o = {};
  o.origin_x_m = -1e6;
  o.cell_size_m = 1000.0;
  o.width_m = 1e6;
  EXPECT_TRUE(o.IsValid(&why)) << why;  // the limits themselves are allowed
  CognitiveMap map;
  EXPECT_EQ(map.cells_x(), 24);  // ceil(7 / 0.3)
  EXPECT_EQ(map.cells_y(), 24);
}

TEST(CognitiveMap, GeometryMapsPointsToCellsWithoutWrapping) {
  CognitiveMap map;
  EXPECT_EQ(*map.CellAt({0.01, 0.01}), (CellIndex{0, 0}));
  EXPECT_EQ(*map.CellAt({0.31, 0.61}), (CellIndex{1, 2}));
  EXPECT_FALSE(map.CellAt({-0.01, 1.0}));
  EXPECT_FALSE(map.CellAt({7.25, 1.0}));
  EXPECT_TRUE(map.Query({3, 4}).center_m.isApprox(Eigen::Vector2d(1.05, 1.35)));
  EXPECT_THROW(map.Query({24, 0}), InputError);
}

TEST(CognitiveMap, TotalMassEqualsIntervalWeightsInsideTheGrid) {
  std::mt19937 rng(7);
  CognitiveMap map;
  double recorded = 0.0, weight = 0.0;
  for (int step = 0; step < 20; ++step) {
    const auto batch = RandomBatch(rng, 30, step);
    const auto s = map.Record(batch);
    EXPECT_EQ(s.recorded + s.outside_grid + s.pedestrians + s.too_uncertain, s.intervals);
    EXPECT_NEAR(s.mass_recorded + s.mass_outside_grid, s.weight, 1e-12 * s.weight);
    recorded += s.mass_recorded;
    weight += s.weight;
  }
  EXPECT_NEAR(TotalMass(map), recorded, 1e-10 * recorded);
  EXPECT_LT(recorded, weight);  // some intervals straddle the border

  // Fully inside: the whole weight is recorded, whatever the truncation.
  CognitiveMap inside;
  const auto s = inside.Record({At(0, 3.5, 3.5, 0.25, kStand), At(0, 1.0, 2.0, 0.05, kSit)});
  EXPECT_NEAR(TotalMass(inside), 2.0, 1e-12);
  EXPECT_GT(s.truncated_mass, 0.0);  // 3-sigma box: about 0.5 % renormalised away
  EXPECT_LT(s.truncated_mass, 0.02);

  // On the left border: half of the mass is outside, and it is not wrapped.
  CognitiveMap border;
  const auto b = border.Record({At(0, 0.0, 3.5, 0.2, kStand)});
  EXPECT_NEAR(b.mass_recorded, 0.5, 1e-6);
  EXPECT_NEAR(b.mass_outside_grid, 0.5, 1e-6);
  EXPECT_DOUBLE_EQ(border.Query({23, 11}).mass[0], 0.0);
}

TEST(CognitiveMap, GaussianSpreadMatchesTheAnalyticCellMass) {
  // Axis-aligned Gaussian centred on a cell corner: each of the four cells
  // around the corner gets P(0 < X < 0.3)^2 / Z of it.
  CognitiveMap map;
  const double sigma = 0.2;
  ASSERT_EQ(map.Record({At(0, 3.0, 3.0, sigma, kStand)}).recorded, 1u);
  const double k = map.options().truncation_sigma;
  auto phi = [](double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); };
  const double z1 = phi(k) - phi(-k);  // per axis
  const double p = (phi(std::min(0.3 / sigma, k)) - phi(0.0)) / z1;
  EXPECT_NEAR(map.Query({10, 10}).mass[0], p * p, 1e-10);  // cell [3.0, 3.3]^2
  EXPECT_NEAR(map.Query({9, 9}).mass[0], p * p, 1e-10);    // cell [2.7, 3.0]^2
}

// Reference cell masses: each candidate cell's square (clipped to the
// truncation box) integrated on its own by a fine 2D Gauss-Legendre rule
// (8 x 8 sub-squares of 8 x 8 nodes) of the full bivariate density, then
// renormalised over the box: independent of the separable and conditional
// paths of the map.
// Cell (ix, iy) -> share of the interval's weight, for every candidate cell.
std::map<std::pair<int, int>, double> ReferenceCellMasses(const PersonInterval& in,
                                                          const CognitiveMap& map) {
  static const double kNodes[8] = {-0.9602898564975363,
                                   -0.7966664774136267,
                                   -0.5255324099163290,
                                   -0.1834346424956498,
                                   0.1834346424956498,
                                   0.5255324099163290,
                                   0.7966664774136267,
                                   0.9602898564975363};
  static const double kWeights[8] = {0.1012285362903763,
                                     0.2223810344533745,
                                     0.3137066458778873,
                                     0.3626837833783620,
                                     0.3626837833783620,
                                     0.3137066458778873,
                                     0.2223810344533745,
                                     0.1012285362903763};
  const double k = map.options().truncation_sigma, c = map.options().cell_size_m;
  const Eigen::Matrix2d& S = in.covariance_map;
  const Eigen::Matrix2d info = S.inverse();
  const double norm = 1.0 / (2.0 * M_PI * std::sqrt(S.determinant()));
  const Eigen::Vector2d mu = in.p_map_person;
  const double X0 = mu.x() - k * std::sqrt(S(0, 0)), X1 = mu.x() + k * std::sqrt(S(0, 0));
  const double Y0 = mu.y() - k * std::sqrt(S(1, 1)), Y1 = mu.y() + k * std::sqrt(S(1, 1));
  auto integrate = [&](double xa, double xb, double ya, double yb) {
    xa = std::max(xa, X0), xb = std::min(xb, X1), ya = std::max(ya, Y0), yb = std::min(yb, Y1);
    if (!(xb > xa && yb > ya)) return 0.0;
    constexpr int kSub = 8;
    const double hx = (xb - xa) / kSub, hy = (yb - ya) / kSub;
    double sum = 0.0;
    for (int i = 0; i < kSub; ++i) {
      for (int j = 0; j < kSub; ++j) {
        for (int a = 0; a < 8; ++a) {
          for (int b = 0; b < 8; ++b) {
            const Eigen::Vector2d d(xa + (i + 0.5 + 0.5 * kNodes[a]) * hx - mu.x(),
                                    ya + (j + 0.5 + 0.5 * kNodes[b]) * hy - mu.y());
            sum += 0.25 * hx * hy * kWeights[a] * kWeights[b] * norm *
                   std::exp(-0.5 * d.dot(info * d));
          }
        }
      }
    }
    return sum;
  };
  // Each cell meeting the box, by the same rule; Z is their sum.
  std::map<std::pair<int, int>, double> masses;
  double z = 0.0;
  for (int ix = static_cast<int>(std::floor(X0 / c)); ix * c < X1; ++ix) {
    for (int iy = static_cast<int>(std::floor(Y0 / c)); iy * c < Y1; ++iy) {
      const double m = integrate(ix * c, (ix + 1) * c, iy * c, (iy + 1) * c);
      masses[{ix, iy}] = m;
      z += m;
    }
  }
  for (auto& [cell, m] : masses) m /= z;
  return masses;
}

TEST(CognitiveMap, FastSpreadEqualsReferenceIntegration) {
  // Random means (some across the border), sizes and correlations (zero for
  // half of them: the separable path; the others: the conditional path).
  std::mt19937 rng(21);
  // Sizes up to 50 cm (the benchmark's 40 cm correlated case included).
  std::uniform_real_distribution<double> pos(-0.2, 7.2), sig(0.04, 0.5), rho(-0.8, 0.8);
  for (int i = 0; i < 16; ++i) {
    PersonInterval in = At(1.0, pos(rng), pos(rng), 0.1, kStand);
    const double sx = sig(rng), sy = sig(rng), r = i % 2 == 0 ? 0.0 : rho(rng);
    in.covariance_map << sx * sx, r * sx * sy, r * sx * sy, sy * sy;
    CognitiveMap map;
    ASSERT_EQ(map.Record({in}).intervals, 1u);
    const auto reference = ReferenceCellMasses(in, map);
    double inside = 0.0;
    for (const auto& [cell, m] : reference) {
      const CellIndex c{cell.first, cell.second};
      if (!map.Contains(c)) continue;
      inside += m;
      EXPECT_NEAR(map.Query(c).mass[0], m, 1e-12)
          << "interval " << i << " rho " << r << " cell " << c.ix << ", " << c.iy;
    }
    EXPECT_NEAR(TotalMass(map), inside, 1e-11);  // and nothing beyond the candidates
  }
}

TEST(CognitiveMap, PosteriorsAreProbabilitiesSummingToOne) {
  std::mt19937 rng(11);
  CognitiveMap map;
  for (int step = 0; step < 5; ++step) (void)map.Record(RandomBatch(rng, 40, step));
  for (int iy = 0; iy < map.cells_y(); ++iy) {
    for (int ix = 0; ix < map.cells_x(); ++ix) {
      const auto q = map.Query({ix, iy});
      double sum = 0.0;
      for (const auto& b : q.behavior) {
        EXPECT_GE(b.lower, 0.0);
        EXPECT_LE(b.lower, b.mean);
        EXPECT_LE(b.mean, b.upper);
        EXPECT_LE(b.upper, 1.0);
        sum += b.mean;
      }
      EXPECT_NEAR(sum, 1.0, 1e-12);
      for (int b = 0; b < 3; ++b) {
        EXPECT_NEAR(
            map.Probability({ix, iy}, static_cast<BodyBehavior>(b)), q.behavior[b].mean, 1e-15);
      }
      if (q.frequency_ratio) {
        EXPECT_NEAR((*q.frequency_ratio)[0] + (*q.frequency_ratio)[1] + (*q.frequency_ratio)[2],
                    1.0,
                    1e-12);
      }
      EXPECT_GE(q.occupancy.mean, 0.0);
      EXPECT_LE(q.occupancy.mean, 1.0);
    }
  }
}

TEST(CognitiveMap, RecordOrderWithinABatchDoesNotChangeTheMap) {
  std::mt19937 rng(3);
  auto batch = RandomBatch(rng, 60, 5.0);
  CognitiveMap a, b;
  const auto sa = a.Record(batch);
  std::shuffle(batch.begin(), batch.end(), rng);
  const auto sb = b.Record(batch);
  EXPECT_TRUE(a == b);
  EXPECT_EQ(sa.prototypes_created, sb.prototypes_created);
  EXPECT_GT(sa.prototypes_created, 0u);
}

TEST(CognitiveMap, InfiniteHalfLifeIsPlainCounting) {
  // A small Gaussian inside one cell: one candidate cell, share exactly 1.
  CognitiveMap map;  // half_life_s = inf
  const std::vector<double> weights = {1.0, 0.5, 2.0, 0.25, 1.0};
  const std::vector<double> times = {0.0, 10.0, 1e4, 3e5, 1e7};
  double stand = 0.0, sit = 0.0;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    PersonInterval in = At(times[i], 1.05, 1.05, 0.01, {0.5, 0.25, 0.25});
    in.weight = weights[i];
    ASSERT_EQ(map.Record({in}).recorded, 1u);
    stand += weights[i] * 0.5;
    sit += weights[i] * 0.25;
  }
  const auto q = map.Query({3, 3});
  EXPECT_EQ(q.mass[0], stand);  // exactly: no decay arithmetic at all
  EXPECT_EQ(q.mass[1], sit);
  EXPECT_EQ(q.observations, weights.size());
  EXPECT_EQ(q.first_observed_s, 0.0);
  EXPECT_EQ(q.last_observed_s, 1e7);

  // A finite half-life decays each record by 2^(-age / h).
  CognitiveMap::Options o;
  o.half_life_s = 100.0;
  CognitiveMap forgetting(o);
  double expected = 0.0;
  for (int i = 0; i < 50; ++i) {
    ASSERT_EQ(forgetting.Record({At(i * 40.0, 1.05, 1.05, 0.01, kStand)}).recorded, 1u);
  }
  for (int i = 0; i < 50; ++i) expected += std::exp2(-(49 * 40.0 - i * 40.0) / 100.0);
  EXPECT_NEAR(forgetting.Query({3, 3}).mass[0], expected, 1e-12 * expected);
  forgetting.AdvanceTo(49 * 40.0 + 100.0);
  EXPECT_NEAR(forgetting.Query({3, 3}).mass[0], expected / 2, 1e-12 * expected);
  // Long runs rebase the stored units without changing the evidence.
  forgetting.AdvanceTo(1e6);
  ASSERT_EQ(forgetting.Record({At(1e6, 1.05, 1.05, 0.01, kStand)}).recorded, 1u);
  EXPECT_NEAR(forgetting.Query({3, 3}).mass[0], 1.0, 1e-12);
}

TEST(CognitiveMap, PedestriansAreCountedNotRecorded) {
  CognitiveMap map;
  PersonInterval walker = At(0, 3.0, 3.0, 0.1, kStand);
  walker.speed_mps = 1.2;
  const auto s = map.Record({walker, At(0, 1.0, 1.0, 0.1, kStand)});
  EXPECT_EQ(s.pedestrians, 1u);
  EXPECT_EQ(s.recorded, 1u);
  EXPECT_NEAR(TotalMass(map), 1.0, 1e-12);
  EXPECT_FALSE(map.Query(*map.CellAt({3.0, 3.0})).seen);
}

TEST(CognitiveMap, BadInputThrowsAndLeavesTheMapUnchanged) {
  CognitiveMap map;
  ASSERT_EQ(map.Record({At(10, 2, 2, 0.1, kSit)}).recorded, 1u);
  const CognitiveMap before = map;
  auto expect_error = [&](PersonInterval bad, const std::string& text) {
    std::vector<PersonInterval> batch = {At(11, 3, 3, 0.1, kStand), bad};
    try {
      (void)map.Record(batch);
      ADD_FAILURE() << "no error for " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("interval 1"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(map == before) << text;
  };
  PersonInterval in = At(11, 2, 2, 0.1, kSit);
  in.covariance_map(0, 0) = NAN;
  expect_error(in, "covariance_map must be finite");
  in = At(11, 2, 2, 0.1, kSit);
  in.covariance_map << 1.0, 2.0, 2.0, 1.0;  // indefinite
  expect_error(in, "positive definite");
  in = At(11, 2, 2, 0.1, kSit);
  in.covariance_map(0, 1) = 0.001;  // asymmetric
  expect_error(in, "symmetric");
  in = At(11, 2, 2, 0.1, {0.5, 0.3, 0.1});
  expect_error(in, "sum to 0.9");
  in = At(11, 2, 2, 0.1, {1.2, -0.2, 0.0});
  expect_error(in, "body_probabilities[stand] = 1.2");
  in = At(11, NAN, 2, 0.1, kSit);
  expect_error(in, "p_map_person");
  in = At(11, 2, 2, 0.1, kSit);
  in.weight = 0;
  expect_error(in, "weight = 0");
  in = At(11, 2, 2, 0.1, kSit);
  in.speed_mps = -1;
  expect_error(in, "speed_mps = -1");
  in = At(11, 2, 2, 0.1, kSit);
  in.hand_features = Hands(0.2);
  in.hand_features->values[4] = Eigen::VectorXd::Zero(4);
  expect_error(in, "'hand_hand_distance' has 4 samples");
  in = At(9, 2, 2, 0.1, kSit);
  expect_error(in, "time going backwards");
  EXPECT_THROW((void)map.RecordEmpty({{1, 1}}, 5.0), InputError);
  EXPECT_THROW((void)map.RecordEmpty({{1, 1}}, 12.0, 0.0), InputError);
  EXPECT_THROW((void)map.RecordEmptyPolygon({{0, 0}, {1, 1}}, 12.0), InputError);
  EXPECT_THROW((void)map.DetectChanges(1.0), InputError);
  EXPECT_THROW(map.AdvanceTo(NAN), InputError);
  EXPECT_TRUE(map == before);

  // Far outside or too uncertain: counted, map unchanged.
  const auto s = map.Record({At(11, -50, -50, 0.1, kStand), At(11, 3, 3, 20.0, kStand)});
  EXPECT_EQ(s.outside_grid, 1u);
  EXPECT_EQ(s.too_uncertain, 1u);
  EXPECT_EQ(s.recorded, 0u);
  EXPECT_NEAR(TotalMass(map), TotalMass(before), 1e-15);
}

TEST(CognitiveMap, SeenButEmptyDiffersFromNeverSeen) {
  CognitiveMap map;
  const CellIndex path{10, 3};
  EXPECT_FALSE(map.Query(path).seen);
  for (int t = 0; t < 600; ++t) {
    const auto s = map.RecordEmpty({path, path, {30, 30}}, t);
    EXPECT_EQ(s.cells, 1u);
    EXPECT_EQ(s.duplicates, 1u);
    EXPECT_EQ(s.outside_grid, 1u);
  }
  const auto q = map.Query(path);
  EXPECT_TRUE(q.seen);
  EXPECT_DOUBLE_EQ(q.empty_evidence, 600.0);
  EXPECT_FALSE(q.frequency_ratio);
  EXPECT_LT(q.occupancy.upper, 0.01);
  // Standing there: seen, nobody does anything here -> abnormal. Elsewhere
  // (never seen): unseen.
  const Eigen::Vector2d p = map.Query(path).center_m;
  const auto judged = map.Judge(At(600, p.x(), p.y(), 0.05, kStand));
  EXPECT_EQ(judged.decision, Decision::kAbnormal);
  EXPECT_LT(judged.occupancy, 0.01);
  EXPECT_EQ(map.Judge(At(600, 5.5, 5.5, 0.05, kStand)).decision, Decision::kUnseen);

  // A polygon marks the cells whose centres are inside it.
  CognitiveMap poly;
  const auto s = poly.RecordEmptyPolygon({{0.0, 0.0}, {0.9, 0.0}, {0.9, 0.6}, {0.0, 0.6}}, 0.0);
  EXPECT_EQ(s.cells, 6u);  // 3 x 2 cells
  EXPECT_TRUE(poly.Query({2, 1}).seen);
  EXPECT_FALSE(poly.Query({3, 1}).seen);
}

// A small exhibition: a bench (sit) at (1.5, 5.5), posters viewed (stand) at
// (5.5, 5.0), a table (pick up) at (5.5, 1.5), a path along y = 3 observed
// empty (walkers are pedestrians).
CognitiveMap Exhibition(double minutes, CognitiveMap::Options o = {}) {
  CognitiveMap map(o);
  std::mt19937 rng(5);
  std::normal_distribution<double> jitter(0.0, 0.08);
  for (int t = 0; t < minutes * 60; ++t) {
    std::vector<PersonInterval> batch;
    if (t % 3 == 0)
      batch.push_back(At(t, 1.5 + jitter(rng), 5.5 + jitter(rng), 0.1, {0.05, 0.9, 0.05}));
    if (t % 2 == 0) {
      PersonInterval viewer = At(t, 5.5 + jitter(rng), 5.0 + jitter(rng), 0.1, {0.9, 0.05, 0.05});
      viewer.hand_features = Hands(0.4 + 0.02 * jitter(rng));
      batch.push_back(viewer);
    }
    if (t % 4 == 0)
      batch.push_back(At(t, 5.5 + jitter(rng), 1.5 + jitter(rng), 0.1, {0.1, 0.0, 0.9}));
    (void)map.Record(batch);
    std::vector<CellIndex> empty;
    for (int ix = 0; ix < map.cells_x(); ++ix) empty.push_back({ix, 10});  // y in [3.0, 3.3)
    if (t % 3 != 0) empty.push_back(*map.CellAt({1.5, 5.5}));
    (void)map.RecordEmpty(empty, t);
  }
  return map;
}

TEST(CognitiveMap, JudgesNormalAndAbnormalBehavior) {
  const CognitiveMap map = Exhibition(10);
  const double t = map.time_s();
  auto judge = [&](double x, double y, perception::BodyProbabilities p) {
    return map.Judge(At(t, x, y, 0.1, p));
  };
  EXPECT_EQ(judge(1.5, 5.5, kSit).decision, Decision::kNormal);
  EXPECT_EQ(judge(5.5, 5.0, kStand).decision, Decision::kNormal);
  EXPECT_EQ(judge(5.5, 1.5, kPickUp).decision, Decision::kNormal);
  const auto sitting_at_posters = judge(5.5, 5.0, kSit);
  EXPECT_EQ(sitting_at_posters.decision, Decision::kAbnormal);
  EXPECT_LT(sitting_at_posters.body, 0.1);
  EXPECT_EQ(judge(3.0, 3.15, kSit).decision, Decision::kAbnormal);    // floor of the path
  EXPECT_EQ(judge(3.0, 3.15, kStand).decision, Decision::kAbnormal);  // standing in the path
  EXPECT_GT(judge(5.5, 5.0, kStand).score, 0.9);

  // Hands: the recorded viewers' hands are normal, a punch-like interval is not.
  PersonInterval viewer = At(t, 5.5, 5.0, 0.1, kStand);
  viewer.hand_features = Hands(0.4);
  const auto calm = map.Judge(viewer);
  ASSERT_TRUE(calm.hand);
  EXPECT_GT(*calm.hand, 0.9);
  EXPECT_EQ(calm.decision, Decision::kNormal);
  viewer.hand_features = Hands(2.5);
  const auto punch = map.Judge(viewer);
  ASSERT_TRUE(punch.hand);
  EXPECT_LT(*punch.hand, 0.1);
  EXPECT_EQ(punch.decision, Decision::kAbnormal);
  EXPECT_GT(punch.body, 0.9);  // the body behavior alone was fine
}

TEST(CognitiveMap, CredibleIntervalsShrinkWithEvidence) {
  const CognitiveMap few = Exhibition(1), many = Exhibition(10);
  const CellIndex bench = *few.CellAt({1.5, 5.5});
  const auto a = few.Query(bench).behavior[1], b = many.Query(bench).behavior[1];
  EXPECT_LT(b.upper - b.lower, a.upper - a.lower);
  EXPECT_GT(b.mean, 0.8);
  EXPECT_LT(b.lower, b.mean);
}

TEST(CognitiveMap, MostLikelyBehaviorsNearAPoint) {
  const CognitiveMap map = Exhibition(5);
  auto best = [&](double x, double y) {
    const auto near = map.MostLikelyNear({x, y}, 0.5, 3);
    EXPECT_FALSE(near.empty());
    EXPECT_LE(near.size(), 3u);
    return near.empty() ? BodyBehavior::kStand : near.front().behavior;
  };
  EXPECT_EQ(best(1.5, 5.5), BodyBehavior::kSit);
  EXPECT_EQ(best(5.5, 5.0), BodyBehavior::kStand);
  EXPECT_EQ(best(5.5, 1.5), BodyBehavior::kPickUp);
  EXPECT_TRUE(map.MostLikelyNear({3.0, 3.1}, 0.3).empty());  // the path: nothing recorded
  EXPECT_THROW(map.MostLikelyNear({0, 0}, -1), InputError);
}

// The bench moves from A to B after two hours; B was seen empty all along.
// Sitters come for 40 s every 90 s (A, then B); each interval is judged
// before it is recorded and, if judged abnormal, recorded provisional (the
// tour guide's and the experiment's policy).
TEST(CognitiveMap, ChangeDetectionRelearnsAMovedExhibit) {
  const Eigen::Vector2d a(1.5, 1.5), b(5.5, 5.5);
  auto run = [&](bool detect, int* relearn_s, std::size_t* false_changes) {
    CognitiveMap map;
    const CellIndex cell_a = *map.CellAt(a), cell_b = *map.CellAt(b);
    *relearn_s = -1;
    *false_changes = 0;
    const int move_t = 7200;
    for (int t = 0; t < move_t + 900; ++t) {
      const bool moved = t >= move_t;
      const bool sitting = t % 90 < 40;
      const Eigen::Vector2d at = moved ? b : a;
      std::vector<CellIndex> empty = {moved ? cell_a : cell_b};
      if (sitting) {
        PersonInterval in = At(t, at.x(), at.y(), 0.05, kSit);
        const Decision d = map.Judge(in).decision;
        in.provisional = d == Decision::kAbnormal;
        if (moved && *relearn_s < 0 && d == Decision::kNormal) *relearn_s = t - move_t;
        (void)map.Record({in});
      } else {
        empty.push_back(moved ? cell_b : cell_a);
      }
      (void)map.RecordEmpty(empty, t);
      if (detect && t % 10 == 0) {
        const auto s = map.DetectChanges(t);
        if (!moved) *false_changes += s.blocks_changed;
      }
    }
    return map;
  };
  int with = 0, without = 0;
  std::size_t false_with = 0, false_without = 0;
  run(true, &with, &false_with);
  run(false, &without, &false_without);
  std::cout << "re-learnt the moved bench after " << with << " s with change detection, " << without
            << " s without (-1: not within 900 s)\n";
  EXPECT_EQ(false_with, 0u);  // no re-learning while nothing changed
  // Three visits (the third starts at 180 s) and 120 s of recent evidence
  // (change_min_recent_s) are needed; within the 600 s window.
  EXPECT_GE(with, 180);
  EXPECT_LT(with, 600);
  // Without change detection provisional evidence is never learnt.
  EXPECT_EQ(without, -1);
}

// One long abnormal episode (a person sitting 10 minutes on a path seen
// empty for an hour) is one visit: change detection does not learn it, so
// it stays abnormal to the end; its evidence is provisional, the long-term
// map unchanged. Three separate sittings of the same length are learnt.
TEST(CognitiveMap, OneLongEpisodeIsNotRelearntRepeatedVisitsAre) {
  auto run = [](int visits, int sit_s, int gap_s) {
    CognitiveMap map;
    const Eigen::Vector2d p(3.45, 3.45);
    const CellIndex cell = *map.CellAt(p);
    int t = 0;
    for (; t < 3600; ++t) (void)map.RecordEmpty({cell}, t);
    std::size_t abnormal_last_visit = 0, changed = 0;
    for (int v = 0; v < visits; ++v) {
      for (int k = 0; k < sit_s; ++k, ++t) {
        PersonInterval in = At(t, p.x(), p.y(), 0.05, kSit);
        const Decision d = map.Judge(in).decision;
        in.provisional = d == Decision::kAbnormal;
        if (v == visits - 1 && d == Decision::kAbnormal) ++abnormal_last_visit;
        const auto s = map.Record({in});
        EXPECT_EQ(s.provisional, in.provisional ? 1u : 0u);
        if (t % 10 == 0) changed += map.DetectChanges(t).cells_relearnt;
      }
      for (int k = 0; k < gap_s; ++k, ++t) {
        (void)map.RecordEmpty({cell}, t);
        if (t % 10 == 0) changed += map.DetectChanges(t).cells_relearnt;
      }
    }
    return std::make_pair(abnormal_last_visit, changed);
  };
  const auto [long_abnormal, long_changed] = run(1, 600, 0);
  EXPECT_EQ(long_abnormal, 600u);
  EXPECT_EQ(long_changed, 0u);
  const auto [repeated_abnormal, repeated_changed] = run(3, 60, 60);
  EXPECT_GT(repeated_changed, 0u);
  EXPECT_LT(repeated_abnormal, 60u);
}

TEST(CognitiveMap, ProvisionalEvidenceIsRecentOnly) {
  CognitiveMap map;
  PersonInterval in = At(10, 2.0, 2.0, 0.1, kStand);
  in.hand_features = Hands(0.5);
  in.provisional = true;
  const auto s = map.Record({in});
  EXPECT_EQ(s.recorded, 1u);
  EXPECT_EQ(s.provisional, 1u);
  EXPECT_EQ(s.prototypes_created, 0u);  // hands of a provisional interval are not learnt
  EXPECT_DOUBLE_EQ(s.mass_recorded, 1.0);
  EXPECT_EQ(TotalMass(map), 0.0);  // the long-term map has nothing
  const auto q = map.Query(*map.CellAt({2.0, 2.0}));
  EXPECT_TRUE(q.seen);
  EXPECT_EQ(q.prototypes[0], 0);
}

// A visitor standing at the edge of a used spot: the spot's evidence sits
// in the neighbouring cells. Pooled over the place (occupancy_smoothing_m)
// the occupancy is that of the spot; per cell (0) the sparse edge cell,
// seen empty an hour, looks unused.
TEST(CognitiveMap, OccupancyPoolsThePlaceAroundThePerson) {
  auto judge_edge = [](double smoothing_m) {
    CognitiveMap::Options o;
    o.occupancy_smoothing_m = smoothing_m;
    o.occupancy_threshold = 0.01;
    CognitiveMap map(o);
    const Eigen::Vector2d spot(3.15, 3.15), edge(3.55, 3.15);
    std::vector<CellIndex> around;
    for (int ix = 6; ix <= 15; ++ix) {
      for (int iy = 6; iy <= 15; ++iy) around.push_back({ix, iy});
    }
    for (int t = 0; t < 3600; ++t) {
      if (t % 60 < 3) (void)map.Record({At(t, spot.x(), spot.y(), 0.05, kStand)});
      (void)map.RecordEmpty(around, t);  // seen empty every second, as in a busy room
    }
    return map.Judge(At(3600, edge.x(), edge.y(), 0.05, kStand));
  };
  const auto pooled = judge_edge(0.3), per_cell = judge_edge(0.0);
  EXPECT_EQ(pooled.decision, Decision::kNormal) << pooled.occupancy;
  EXPECT_EQ(per_cell.decision, Decision::kAbnormal) << per_cell.occupancy;
  EXPECT_GT(pooled.occupancy, per_cell.occupancy);
}

TEST(CognitiveMap, MergeOfTwoHalvesEqualsTheWhole) {
  std::mt19937 rng(17);
  CognitiveMap whole, left, right;
  for (int step = 0; step < 10; ++step) {
    auto batch = RandomBatch(rng, 20, step);
    for (auto& in : batch) in.hand_features.reset();
    (void)whole.Record(batch);
    (void)(step % 2 ? left : right).Record(batch);
    (void)whole.RecordEmpty({{step, 2}}, step);
    (void)(step % 2 ? left : right).RecordEmpty({{step, 2}}, step);
  }
  CognitiveMap merged = left;
  merged.Merge(right);
  EXPECT_NEAR(TotalMass(merged), TotalMass(whole), 1e-10 * TotalMass(whole));
  for (int iy = 0; iy < whole.cells_y(); ++iy) {
    for (int ix = 0; ix < whole.cells_x(); ++ix) {
      const auto w = whole.Query({ix, iy}), m = merged.Query({ix, iy});
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(m.mass[k], w.mass[k], 1e-12);
      EXPECT_EQ(m.observations, w.observations);
      EXPECT_EQ(m.empty_evidence, w.empty_evidence);
      EXPECT_EQ(m.first_observed_s, w.first_observed_s);
      EXPECT_EQ(m.last_observed_s, w.last_observed_s);
    }
  }
  CognitiveMap::Options o;
  o.cell_size_m = 0.5;
  CognitiveMap other(o);
  const CognitiveMap before = merged;
  EXPECT_THROW(merged.Merge(other), InputError);
  EXPECT_TRUE(merged == before);
}

TEST(CognitiveMap, DecisionNamesRoundTrip) {
  for (Decision d : {Decision::kNormal, Decision::kAbnormal, Decision::kUnseen}) {
    EXPECT_EQ(DecisionFromString(ToString(d)), d);
  }
  EXPECT_THROW(DecisionFromString("odd"), InputError);
}

}  // namespace
}  // namespace bcm::cognition
