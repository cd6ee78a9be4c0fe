// Figures for docs/slammot.md ("Speed and memory"): the online static map of
// SLAMMOT (OnlineMapper) per laser scan on the crowd benchmark's densest
// log: zara01 replayed 20 times at once (--density 20, about 18 people in
// view per scan), 60 s simulated in-process, the map built at the true
// poses from the first 30 s.
//  - BM_OnlineMapperLocalize: Localize from a prediction 5 cm / 0.02 rad off
//    the truth (matching against the static points near the scan, then the
//    static / dynamic split of every beam), cycling over the last 30 s.
//  - BM_ScanMatcherWholeMap: the same match given the whole static map as
//    the reference (what Localize did before it selected the points near
//    the scan), for comparison.
//  - BM_OnlineMapperInsert: Insert (free-space clearing of every beam, then
//    the returns) at the true pose, cycling over the last 30 s.
// Counters: reference points per match, static voxels, tiles.
//
//   build/tests/benchmarks/online_mapper_benchmark --benchmark_min_time=2
#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include <benchmark/benchmark.h>

#include "bcm/estimation/log/log.h"
#include "bcm/estimation/slam/online_mapper.h"
#include "bcm/estimation/slam/scan_matcher.h"
#include "bcm/simulation/crowd_scenario.h"
#include "bcm/simulation/simulator.h"

#include "testing/test_data.h"

namespace bcm::estimation {
namespace {

struct CrowdScans {
  std::vector<LaserScan> scans;
  std::vector<Pose2> T_map_base;  // the truth at each scan
  Pose2 T_base_laser;
};

// The scans of 60 s of the dense crowd with the true pose of each.
const CrowdScans& Crowd() {
  static const CrowdScans crowd = [] {
    simulation::CrowdOptions options;
    options.density = 20;
    simulation::Scenario scenario = simulation::BuiltinCrowdScenario(
        testing::SharedData("people/eth_ucy/UCY/zara01/obsmat.txt"), options);
    scenario.duration_s = 60.0;
    simulation::Simulator sim({}, scenario, 1);
    CrowdScans out;
    out.T_base_laser = scenario.laser->setup.T_base_laser;
    std::vector<LaserScan> scans;
    std::vector<double> truth_t;
    std::vector<Pose2> truth;
    sim.Run([&](const LogRecord& r) {
      if (const auto* s = std::get_if<ScanRecord>(&r)) scans.push_back(s->scan);
      if (const auto* g = std::get_if<GroundTruthRecord>(&r)) {
        truth_t.push_back(g->t);
        truth.push_back(g->T_map_base);
      }
    });
    // Ground truth and scans are both at 10 Hz on the same clock.
    std::size_t g = 0;
    for (const LaserScan& scan : scans) {
      while (g < truth_t.size() && truth_t[g] < scan.t - 1e-6) ++g;
      if (g == truth_t.size() || truth_t[g] > scan.t + 1e-6) continue;
      out.scans.push_back(scan);
      out.T_map_base.push_back(truth[g]);
    }
    if (out.scans.size() < 500) throw std::runtime_error("crowd: too few scans with truth");
    return out;
  }();
  return crowd;
}

// The map of the first half of the scans, inserted at the truth.
std::unique_ptr<OnlineMapper> MappedFirstHalf(std::size_t* first_unused) {
  const CrowdScans& c = Crowd();
  auto mapper = std::make_unique<OnlineMapper>();
  const std::size_t half = c.scans.size() / 2;
  for (std::size_t i = 0; i < half; ++i)
    mapper->Insert(c.scans[i], c.T_base_laser, c.T_map_base[i]);
  *first_unused = half;
  return mapper;
}

Pose2 Perturbed(const Pose2& T) { return Pose2(T.x() + 0.05, T.y() - 0.04, T.theta() + 0.02); }

void BM_OnlineMapperLocalize(benchmark::State& state) {
  const CrowdScans& c = Crowd();
  std::size_t start = 0;
  const auto mapper = MappedFirstHalf(&start);
  std::size_t i = start, matched = 0, calls = 0;
  double reference = 0.0;
  for (auto _ : state) {
    const auto loc = mapper->Localize(c.scans[i], c.T_base_laser, Perturbed(c.T_map_base[i]));
    benchmark::DoNotOptimize(loc.T_map_base);
    matched += loc.matched ? 1 : 0;
    reference += static_cast<double>(loc.reference_points);
    ++calls;
    if (++i == c.scans.size()) i = start;
  }
  state.counters["matched_fraction"] = static_cast<double>(matched) / static_cast<double>(calls);
  state.counters["reference_points"] = reference / static_cast<double>(calls);
  state.counters["static_voxels"] = static_cast<double>(mapper->summary().static_voxels);
}
BENCHMARK(BM_OnlineMapperLocalize)->Unit(benchmark::kMillisecond);

void BM_ScanMatcherWholeMap(benchmark::State& state) {
  const CrowdScans& c = Crowd();
  std::size_t start = 0;
  const auto mapper = MappedFirstHalf(&start);
  const std::vector<Eigen::Vector2d> whole = mapper->StaticPoints();
  const ScanMatcher matcher(mapper->options().matcher);
  std::vector<std::vector<Eigen::Vector2d>> points;
  for (std::size_t k = start; k < c.scans.size(); ++k) {
    points.push_back(PreprocessScan(c.scans[k], mapper->options().filter).points);
  }
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = start + i;
    const ScanMatchSummary m =
        matcher.Match(whole, points[i], Perturbed(c.T_map_base[k]) * c.T_base_laser);
    benchmark::DoNotOptimize(m.T_ref_scan);
    if (++i == points.size()) i = 0;
  }
  state.counters["reference_points"] = static_cast<double>(whole.size());
}
BENCHMARK(BM_ScanMatcherWholeMap)->Unit(benchmark::kMillisecond);

void BM_OnlineMapperInsert(benchmark::State& state) {
  const CrowdScans& c = Crowd();
  std::size_t start = 0;
  const auto mapper = MappedFirstHalf(&start);
  std::size_t i = start;
  for (auto _ : state) {
    mapper->Insert(c.scans[i], c.T_base_laser, c.T_map_base[i]);
    if (++i == c.scans.size()) i = start;
  }
  state.counters["static_voxels"] = static_cast<double>(mapper->summary().static_voxels);
  state.counters["tiles"] = static_cast<double>(mapper->summary().tiles);
}
BENCHMARK(BM_OnlineMapperInsert)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bcm::estimation
