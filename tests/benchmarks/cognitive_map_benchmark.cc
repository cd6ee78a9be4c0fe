// Figures for cognition/README.md and docs: the cognitive map on
// one core, default options (7 m x 7 m, 30 cm cells, 3-sigma truncation).
//  - BM_RecordIntervals: intervals recorded per second with covariance
//    spreading (batches of 8 people per 1 s step, axis-aligned (correlated:0,
//    the separable erf path) or correlated (|rho| < 0.6, the conditional
//    quadrature) covariances of per-axis sigma 0.7..1.3 x sigma_cm, no hand
//    features); items/s = intervals/s.
//  - BM_Query: one cell's full query (posterior means, 95 % credible
//    intervals of the 3 behaviors and of occupancy, frequency ratio) on a
//    map filled by 10 000 intervals.
//  - BM_Probability: a posterior mean alone.
//  - BM_Judge: the normality of an observed interval (no hand features).
//
//   build/tests/benchmarks/cognitive_map_benchmark --benchmark_min_time=1
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "bcm/cognition/cognitive_map.h"

namespace bcm::cognition {
namespace {

std::vector<PersonInterval> RandomIntervals(
    int n, double sigma_m, double t0_s, unsigned seed, bool correlated = true) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(0.5, 6.5), unit(0.0, 1.0), rho(-0.6, 0.6);
  std::vector<PersonInterval> out(n);
  for (int i = 0; i < n; ++i) {
    PersonInterval& in = out[i];
    in.t_s = t0_s + i / 8;
    in.p_map_person = {pos(rng), pos(rng)};
    const double sx = sigma_m * (0.7 + 0.6 * unit(rng)), sy = sigma_m * (0.7 + 0.6 * unit(rng));
    const double r = correlated ? rho(rng) : 0.0;
    in.covariance_map << sx * sx, r * sx * sy, r * sx * sy, sy * sy;
    const double a = unit(rng), b = unit(rng) * (1.0 - a);
    in.body_probabilities = {a, b, 1.0 - a - b};
  }
  return out;
}

void BM_RecordIntervals(benchmark::State& state) {
  const double sigma_m = state.range(0) / 100.0;
  constexpr int kBatch = 8;
  const std::vector<PersonInterval> pool =
      RandomIntervals(4096, sigma_m, 0.0, 7, state.range(1) != 0);
  CognitiveMap map;
  double t = 0.0;
  std::size_t next = 0;
  std::vector<PersonInterval> batch(kBatch);
  for (auto _ : state) {
    t += 1.0;
    for (int i = 0; i < kBatch; ++i) {
      batch[i] = pool[next];
      batch[i].t_s = t;
      next = (next + 1) % pool.size();
    }
    auto summary = map.Record(batch);
    benchmark::DoNotOptimize(summary);
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
}
BENCHMARK(BM_RecordIntervals)
    ->ArgNames({"sigma_cm", "correlated"})
    ->ArgsProduct({{5, 10, 20, 40}, {0, 1}});

const CognitiveMap& FilledMap() {
  static const CognitiveMap map = [] {
    CognitiveMap m;
    const std::vector<PersonInterval> all = RandomIntervals(10000, 0.1, 1.0, 11);
    for (std::size_t i = 0; i < all.size(); i += 8) {
      std::vector<PersonInterval> batch(all.begin() + i, all.begin() + std::min(all.size(), i + 8));
      (void)m.Record(batch);
    }
    return m;
  }();
  return map;
}

void BM_Query(benchmark::State& state) {
  const CognitiveMap& map = FilledMap();
  int k = 0;
  for (auto _ : state) {
    const CellIndex c{k % map.cells_x(), (k / map.cells_x()) % map.cells_y()};
    ++k;
    auto q = map.Query(c);
    benchmark::DoNotOptimize(q);
  }
}
BENCHMARK(BM_Query);

void BM_Probability(benchmark::State& state) {
  const CognitiveMap& map = FilledMap();
  int k = 0;
  for (auto _ : state) {
    const CellIndex c{k % map.cells_x(), (k / map.cells_x()) % map.cells_y()};
    ++k;
    benchmark::DoNotOptimize(map.Probability(c, perception::BodyBehavior::kSit));
  }
}
BENCHMARK(BM_Probability);

void BM_Judge(benchmark::State& state) {
  const CognitiveMap& map = FilledMap();
  const std::vector<PersonInterval> observed = RandomIntervals(256, 0.1, 1e6, 3);
  std::size_t k = 0;
  for (auto _ : state) {
    auto n = map.Judge(observed[k++ % observed.size()]);
    benchmark::DoNotOptimize(n);
  }
}
BENCHMARK(BM_Judge);

}  // namespace
}  // namespace bcm::cognition
